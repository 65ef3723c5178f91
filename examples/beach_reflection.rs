//! How much of the forced semicircle's steady heave force the beach reflects back.
//!
//! The default case (half-submerged circle R = 10 m, 0.1 m heave at 1.6 rad/s, T/20) is run to
//! a periodic steady state three times, the beach moved out by 0, 1/8 and 1/4 of a wavelength
//! (`mesh.fs_wavelengths` 8, 8.125, 8.25). A wave reflected by the beach returns to the body
//! with a phase that turns by pi/2 and pi between the three, so the first-harmonic amplitudes
//! of the last period, `a`, `c`, `b`, give the amplitude without the reflection,
//! `S = (a + b) / 2`, and the reflection's share of it,
//! `|((a - b) / 2, S - c)| / S`. Also printed: period 5 (before the radiated wave reaches the
//! beach) against `S` and against the last period.
//!
//!     cargo run --release --example beach_reflection [-- PERIODS]   (default 400; 3 runs, 2 at a time)
//!
//! Options after the period count: `--beach-wavelengths L`, `--beach-growth G`,
//! `--beach-strength S`, `--phase P` (rad, of the heave motion).

#[macro_use]
#[path = "support/out.rs"]
mod out;

#[path = "support/harmonic.rs"]
mod harmonic;

use accpot::{Config, Simulation};
use harmonic::amplitude;

/// Heave force amplitude of every period of a run of `periods` periods.
fn run(c: Config, periods: usize) -> Vec<f64> {
    let mut sim = Simulation::new(c).expect("a valid configuration");
    let period = 2.0 * std::f64::consts::PI / sim.config().motion[1].frequency;
    let per_period = (period / sim.step()).round() as usize;
    let dt = period / per_period as f64;
    let mut f = Vec::with_capacity(per_period);
    let mut amps = Vec::with_capacity(periods);
    for k in 1..=periods * per_period {
        sim.step_to(k as f64 * dt).expect("the forced run steps");
        f.push(sim.outputs().force_total[1]);
        if k % per_period == 0 {
            amps.push(amplitude(&f));
            f.clear();
        }
    }
    amps
}

fn main() {
    let mut args = std::env::args().skip(1);
    let mut periods = 400;
    let mut base = Config::default();
    while let Some(a) = args.next() {
        let mut value = || -> f64 {
            args.next()
                .and_then(|v| v.parse().ok())
                .unwrap_or_else(|| panic!("{a} needs a number"))
        };
        match a.as_str() {
            "--beach-wavelengths" => base.mesh.beach_wavelengths = value(),
            "--beach-growth" => base.mesh.beach_growth = value(),
            "--beach-strength" => base.mesh.beach_strength = value(),
            "--phase" => base.motion[1].phase = value(),
            n => periods = n.parse().unwrap_or_else(|_| panic!("unknown argument {n}")),
        }
    }
    assert!(periods >= 5, "at least 5 periods");
    let t0 = std::time::Instant::now();
    let shifted = |quarter: f64| {
        let mut c = base.clone();
        c.mesh.fs_wavelengths += quarter;
        c
    };
    let (a, b, c) = std::thread::scope(|s| {
        let ha = s.spawn(|| run(shifted(0.0), periods));
        let b = run(shifted(0.25), periods);
        let a = ha.join().expect("run a");
        let c = run(shifted(0.125), periods);
        (a, b, c)
    });
    let last = |v: &[f64]| *v.last().expect("one period");
    let s = 0.5 * (last(&a) + last(&b));
    let r = (0.5 * (last(&a) - last(&b))).hypot(s - last(&c)) / s;
    outln!(
        "beach {} wavelengths, growth {}, strength {}; {periods} periods, {:.0} s",
        base.mesh.beach_wavelengths,
        base.mesh.beach_growth,
        base.mesh.beach_strength,
        t0.elapsed().as_secs_f64()
    );
    outln!("  steady heave force amplitude without the reflection S = {s:.9e} N/m");
    outln!("  the beach's reflection in it: {r:.2e} of S");
    for (name, v) in [("8", &a), ("8.125", &c), ("8.25", &b)] {
        outln!(
            "  fs_wavelengths {name:>5}: last period {:+.2e} of S; period 5 {:+.2e} of S, {:+.2e} of the last",
            last(v) / s - 1.0,
            v[4] / s - 1.0,
            v[4] / last(v) - 1.0
        );
    }
}
