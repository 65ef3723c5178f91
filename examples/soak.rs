//! Soak run: the forced semicircle (the default case, at the default step T/20) for many steps;
//! reports the drift of the periodic steady state (the first-harmonic amplitude of the heave
//! force in each period: period 5 and later ones against the last, to tell the start-up
//! transient from a drift), the live heap (counted by this program's allocator) and the resident
//! memory, and the step time at the start and the end.
//!
//!     cargo run --release --example soak [-- STEPS]     (default 100000, about 10 minutes)

#[macro_use]
#[path = "support/out.rs"]
mod out;

#[path = "support/harmonic.rs"]
mod harmonic;

use accpot::{Config, Simulation};
use harmonic::amplitude;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicIsize, AtomicUsize, Ordering};
use std::time::Instant;

/// The system allocator, counting the bytes live and the calls.
struct Counting;

static LIVE: AtomicIsize = AtomicIsize::new(0);
static CALLS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        LIVE.fetch_add(l.size() as isize, Ordering::Relaxed);
        CALLS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        LIVE.fetch_sub(l.size() as isize, Ordering::Relaxed);
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn rss_kb() -> u64 {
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
    let mut sim = Simulation::new(Config::default()).unwrap();
    let period = 2.0 * std::f64::consts::PI / 1.6;
    let per_period = (period / sim.step()).round() as usize;
    let dt = period / per_period as f64;
    let mut f = Vec::new();
    let mut amps = Vec::new();
    let mut heap = Vec::new();
    let mut t_first = 0.0;
    let mut t_block = Instant::now();
    // The step time per tenth of the run: the fastest mean over groups of 100 steps (other jobs
    // on a shared machine only add time).
    let tenth = (steps / 10).max(1);
    let mut fastest = Vec::new();
    let mut best = f64::INFINITY;
    let mut t_group = Instant::now();
    for k in 1..=steps {
        sim.step_to(k as f64 * dt).unwrap();
        if k % 100 == 0 {
            best = best.min(t_group.elapsed().as_secs_f64() / 100.0);
            t_group = Instant::now();
        }
        if k % tenth == 0 {
            fastest.push((k, best));
            best = f64::INFINITY;
        }
        f.push(sim.outputs().force_total[1]);
        if k % per_period == 0 {
            amps.push(amplitude(&f));
            f.clear();
        }
        if k == 1000 {
            t_first = t_block.elapsed().as_secs_f64() / 1000.0;
        }
        if k == steps - 1000 {
            t_block = Instant::now();
        }
        if k % (steps / 10).max(1) == 0 || k == 1000 {
            heap.push((k, LIVE.load(Ordering::Relaxed), rss_kb()));
        }
    }
    let t_last = t_block.elapsed().as_secs_f64() / 1000.0;
    let last = *amps.last().expect("at least one period");
    let n = amps.len();
    outln!(
        "{steps} steps of T/{per_period} ({n} periods): heave force amplitude period 5 {:.9e}, last period {last:.9e}, relative change {:+.2e}",
        amps[4],
        amps[4] / last - 1.0
    );
    for p in [5, 10, 20, 30, 50, 100, 200, 500, 1000, 2000, 5000] {
        if p <= n {
            outln!(
                "  period {p:5}: amplitude {:.9e}, relative to the last period {:+.2e}",
                amps[p - 1],
                amps[p - 1] / last - 1.0
            );
        }
    }
    for from in [50, 100, 200] {
        if from < n {
            let worst = amps[from - 1..]
                .iter()
                .map(|a| (a / last - 1.0).abs())
                .fold(0.0, f64::max);
            outln!("  largest |relative change| from period {from} to the last: {worst:.2e}");
        }
    }
    outln!("live heap and resident memory (after step: live bytes, resident kB):");
    for (k, live, rss) in &heap {
        outln!("  {k:7}: {live:10} B, {rss:7} kB");
    }
    outln!(
        "frozen free-surface Jacobians factorised: {}",
        sim.free_surface_jacobians()
    );
    outln!(
        "allocations per step {:.0}",
        CALLS.load(Ordering::Relaxed) as f64 / steps as f64
    );
    outln!(
        "step time {:.3} ms over the first 1000 steps, {:.3} ms over the last 1000",
        t_first * 1e3,
        t_last * 1e3
    );
    outln!("fastest mean step time of 100 steps, per tenth of the run (up to step: ms):");
    for (k, t) in &fastest {
        outln!("  {k:7}: {:.3}", t * 1e3);
    }
}
