//! Cost of one time step by stage at the paper's resolution (semicircle in forced heave, 150
//! body panels, 25 free-surface nodes per wavelength over four wavelengths plus the beach), the
//! ratio of a whole step to one faer LU factorisation of the same matrix, and a sweep of
//! resolutions, the equal-accuracy cost of backward differencing and the FMU in fmpy over the
//! library, measured in the same run. The same as `accpot bench`.
//!
//!     cargo bench [-- --json]

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    // The library's side of the FMU-over-library benchmark, run by the benchmark itself.
    if let Some(r) = accpot::bench::library_run_from_args(&args) {
        match r {
            Ok(s) => print!("{s}"),
            Err(e) => {
                eprintln!("bench: {e}");
                std::process::exit(2);
            }
        }
        return;
    }
    let json = args.iter().any(|a| a == "--json");
    match accpot::bench::run(json, &[50, 100, 200, 400, 800]) {
        Ok(s) => print!("{s}"),
        Err(e) => {
            eprintln!("bench: {e}");
            std::process::exit(2);
        }
    }
}
