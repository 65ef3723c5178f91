//! Soak run: the forced semicircle (the default case) for many steps; reports the drift of the
//! periodic steady state (force amplitude of the last period against period 5, and the amplitude
//! at periods 5, 10, 20, 50, ... to tell the start-up transient from a drift), the resident
//! memory and the step time at the start and the end.
//!
//!     cargo run --release --example soak [-- STEPS]     (default 100000, about 10 minutes)

use accpot::{Config, Simulation};
use std::time::Instant;

fn rss() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

fn main() {
    let steps: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(100_000);
    let mut c = Config::default();
    let per_period = 80;
    let period = 2.0 * std::f64::consts::PI / 1.6;
    c.solver.step = period / per_period as f64;
    let mut sim = Simulation::new(c).unwrap();
    let amp = |f: &[f64]| {
        let (lo, hi) = f
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                (l.min(*v), h.max(*v))
            });
        0.5 * (hi - lo)
    };
    let mut period_forces = Vec::new();
    let mut amp5 = 0.0;
    let mut history = Vec::new();
    let mut last_amp = 0.0;
    let rss0 = rss();
    let mut t_first = 0.0;
    let mut t_block = Instant::now();
    for k in 1..=steps {
        sim.step_to(k as f64 * period / per_period as f64).unwrap();
        period_forces.push(sim.outputs().force_total[1]);
        if k % per_period == 0 {
            let a = amp(&period_forces);
            let p = k / per_period;
            if p == 5 {
                amp5 = a;
            }
            if [5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000].contains(&p) {
                history.push((p, a));
            }
            last_amp = a;
            period_forces.clear();
        }
        if k == 1000 {
            t_first = t_block.elapsed().as_secs_f64() / 1000.0;
        }
        if k == steps - 1000 {
            t_block = Instant::now();
        }
    }
    let t_last = t_block.elapsed().as_secs_f64() / 1000.0;
    println!(
        "{steps} steps ({:.0} periods): heave force amplitude period 5 {amp5:.6e}, last period {last_amp:.6e}, relative change {:.2e}",
        steps as f64 / per_period as f64,
        last_amp / amp5 - 1.0
    );
    let n = steps / per_period;
    for (p, a) in &history {
        println!(
            "  period {p:5}: amplitude {a:.9e}, relative to the last period {:+.2e}",
            a / last_amp - 1.0
        );
    }
    println!("  period {n:5}: amplitude {last_amp:.9e}");
    println!(
        "resident memory {rss0} kB after start, {} kB at the end",
        rss()
    );
    println!(
        "step time {:.3} ms over the first 1000 steps, {:.3} ms over the last 1000",
        t_first * 1e3,
        t_last * 1e3
    );
}
