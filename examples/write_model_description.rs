//! Write `modelDescription.xml` for FMI 2.0 or FMI 3.0 into a folder (used by `fmu/build.sh`).
//!
//! `cargo run --release --example write_model_description -- fmi2|fmi3 DIR`

use accpot::fmi::model_description::{FmiVersion, model_description};
use std::path::PathBuf;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (version, dir) = match args.as_slice() {
        [v, d] if v == "fmi2" => (FmiVersion::Fmi2, PathBuf::from(d)),
        [v, d] if v == "fmi3" => (FmiVersion::Fmi3, PathBuf::from(d)),
        _ => {
            eprintln!("usage: write_model_description fmi2|fmi3 DIR");
            std::process::exit(2);
        }
    };
    let path = dir.join("modelDescription.xml");
    if let Err(e) = std::fs::create_dir_all(&dir)
        .and_then(|_| std::fs::write(&path, model_description(version)))
    {
        eprintln!("cannot write {}: {e}", path.display());
        std::process::exit(1);
    }
}
