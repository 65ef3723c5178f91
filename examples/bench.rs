//! Cost of one time step by stage at the paper's resolution (semicircle in forced heave, about
//! 150 body panels, 25 free-surface nodes per wavelength over four wavelengths plus the beach),
//! and the ratio of a whole step to one faer LU factorisation of the same matrix, measured in
//! the same run.
//!
//!     cargo run --release --example bench [-- STEPS]

use accpot::bvp::Bvp;
use accpot::{Config, Simulation};
use std::time::{Duration, Instant};

fn main() {
    let steps: u32 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(200);
    let mut c = Config::default();
    let period = 2.0 * std::f64::consts::PI / 1.6;
    c.solver.step = period / 50.0;
    let mut sim = Simulation::new(c).unwrap();
    // Warm up past the first steps (allocations, caches).
    for k in 1..=20 {
        sim.step_to(k as f64 * period / 50.0).unwrap();
    }
    let p0 = sim.profile();
    let t0 = Instant::now();
    for k in 21..=(20 + steps) {
        sim.step_to(k as f64 * period / 50.0).unwrap();
    }
    let wall = t0.elapsed() / steps;
    let p1 = sim.profile();
    let per = |a: Duration, b: Duration| (a - b) / steps;
    // One fresh LU of the step's matrix, repeated for a stable figure.
    let kin = sim.kinematics(sim.time());
    let geo = sim.build_geometry(kin).unwrap();
    let asm = Bvp::assemble(&geo.wetted, &geo.fs, &geo.block).unwrap();
    let n = asm.matrix.nrows();
    let reps = 50;
    let tl = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(asm.matrix.partial_piv_lu());
    }
    let lu = tl.elapsed() / reps;
    let rows = [
        (
            "assembly (panels, influence coefficients)",
            per(p1.assembly, p0.assembly),
        ),
        (
            "factorisation (faer LU)",
            per(p1.factorisation, p0.factorisation),
        ),
        (
            "solves (phi, phi_t^M, psi_1..3, x3 per step)",
            per(p1.solves, p0.solves),
        ),
        (
            "derivatives on the body, phi_t body condition",
            per(p1.derivatives, p0.derivatives),
        ),
        ("forces, M*, F*", per(p1.forces, p0.forces)),
        (
            "free-surface predictor-corrector",
            per(p1.free_surface, p0.free_surface),
        ),
    ];
    println!(
        "semicircle forced heave, {} wetted panels, {} free-surface nodes, system size {n}; {steps} steps of T/50",
        geo.wetted.len(),
        geo.fs.len()
    );
    println!("{:<48}{:>12}{:>10}", "stage", "time/step", "share");
    let total: Duration = rows.iter().map(|r| r.1).sum();
    for (name, t) in rows {
        println!(
            "{name:<48}{:>10.3} ms{:>9.1}%",
            t.as_secs_f64() * 1e3,
            100.0 * t.as_secs_f64() / wall.as_secs_f64()
        );
    }
    println!(
        "{:<48}{:>10.3} ms",
        "sum of stages",
        total.as_secs_f64() * 1e3
    );
    println!(
        "{:<48}{:>10.3} ms",
        "whole step (wall)",
        wall.as_secs_f64() * 1e3
    );
    println!(
        "{:<48}{:>10.3} ms",
        "one faer LU of the same matrix",
        lu.as_secs_f64() * 1e3
    );
    println!(
        "whole step / one LU = {:.2}",
        wall.as_secs_f64() / lu.as_secs_f64()
    );
    println!(
        "real-time factor = {:.1} (simulated seconds per wall second)",
        (period / 50.0) / wall.as_secs_f64()
    );
}
