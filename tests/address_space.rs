//! faer's matrix-product backend reserves address space in each thread it runs in, infallibly
//! (`accpot::resources`). Under an address-space limit too small for it a run must stop with an
//! error naming the address space, not abort the process; with room it must run.
#![cfg(target_os = "linux")]

use std::process::Command;

fn run_under_limit(kib: usize) -> std::process::Output {
    let exe = env!("CARGO_BIN_EXE_accpot");
    Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v {kib} && exec \"{exe}\" simulate --section circle --radius 10 --dof heave --amplitude 0.1 --sigma 1.6 --fs-wavelengths 4 --fs-nodes-per-wavelength 10 --body-panels 40 --periods 1 --output /dev/null"
        ))
        .output()
        .expect("sh runs")
}

#[test]
fn too_little_address_space_is_an_error_not_an_abort() {
    let need = accpot::resources::required_address_space();
    let small = run_under_limit(need / 2 / 1024);
    let err = String::from_utf8_lossy(&small.stderr);
    println!("limit {} MiB: {:?}, {err}", (need / 2) >> 20, small.status);
    assert_eq!(
        small.status.code(),
        Some(2),
        "not a clean error exit: {err}"
    );
    assert!(err.contains("address space"), "{err}");
    let big = run_under_limit((need + need / 4 + (512 << 20)) / 1024);
    println!(
        "limit {} MiB: {:?}",
        (need + need / 4 + (512 << 20)) >> 20,
        big.status
    );
    assert!(
        big.status.success(),
        "{:?}: {}",
        big.status,
        String::from_utf8_lossy(&big.stderr)
    );
}
