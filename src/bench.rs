//! Benchmarks that print (never timed tests): the cost of a time step by stage, its ratio to one
//! LU factorisation, how the cost grows with the problem size, the real-time factor and the
//! peak memory. `accpot bench [--json]` and `cargo run --release --example bench` run them.
//!
//! Every figure is from one run. Steps and LUs are timed in five batches and the fastest batch
//! is reported (other jobs on a shared machine only add time), in wall time and in the thread's
//! own time on the CPU. The step with the acceleration potential over the step without it is
//! `step / (step - a)`, `a` the time spent on what only the acceleration potential needs: the
//! psi_i and phi_t^M solves with their free-surface derivatives and M*, and the phi_t body
//! condition. The real-time factor is given at the configured step (`solver.step`, 0.05 s), and
//! with the same cost per step at T/50 and at 0.99 x the free-surface stability limit.

use crate::bvp::Bvp;
use crate::config::Config;
use crate::error::Result;
use crate::report::json_number;
use crate::sim::Simulation;
use std::time::{Duration, Instant};

/// Timings of one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct StepCost {
    /// Body panels on the whole contour (`mesh.body_panels`).
    pub body_panels: usize,
    /// Wetted panels.
    pub wetted: usize,
    /// Free-surface nodes.
    pub fs_nodes: usize,
    /// Per stage: assembly, factorisation, solves, derivatives, forces, free surface.
    pub stages: [Duration; 6],
    /// The part of the solves and derivatives spent on the acceleration potential: phi_t^M and
    /// psi solves, the phi_t body condition.
    pub acceleration: Duration,
    /// Whole step, wall time.
    pub step: Duration,
    /// One faer LU of the step's matrix (`partial_piv_lu`, the faster of faer's sequential and
    /// multi-threaded runs).
    pub lu: Duration,
    /// Simulated seconds per wall second.
    pub realtime_factor: f64,
    /// Whole step and one LU in this thread's time on the CPU (from /proc, Linux), which leaves
    /// out the time other jobs held the core: the fairer cost on a shared machine.
    pub cpu: Option<(Duration, Duration)>,
    /// The internal time step used \[s].
    pub dt: f64,
    /// The stability limit of the free-surface time stepping on this grid \[s].
    pub stable_step: f64,
}

/// Batches of timed steps; the batch with the least wall time is reported (the machine may be
/// shared: other jobs only ever add time).
const BATCHES: u32 = 5;

/// This thread's time on the CPU so far, from /proc/thread-self/schedstat (Linux), if available.
pub fn thread_cpu_time() -> Option<Duration> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = s.split_whitespace().next()?.parse().ok()?;
    Some(Duration::from_nanos(ns))
}

/// Measure `steps` steps of the paper's forced heave with `body_panels` panels and the free
/// surface scaled with them (25 nodes per wavelength at 150 panels).
pub fn step_cost(body_panels: usize, steps: u32) -> Result<StepCost> {
    let mut c = Config::default();
    let scale = body_panels as f64 / 150.0;
    c.mesh.body_panels = body_panels;
    c.mesh.fs_nodes_per_wavelength = (25.0 * scale).clamp(8.0, 400.0);
    let period = 2.0 * std::f64::consts::PI / 1.6;
    // The step is kept at T/50 unless the finer grid needs less.
    let mut sim = Simulation::new(c.clone()).or_else(|_| {
        c.solver.step = 0.02;
        Simulation::new(c.clone())
    })?;
    let dt = sim.stable_step().min(period / 50.0) * 0.99;
    let dt = if dt < c.solver.step {
        dt
    } else {
        c.solver.step.min(period / 50.0)
    };
    c.solver.step = dt;
    sim = Simulation::new(c)?;
    for k in 1..=5 {
        sim.step_to(k as f64 * dt)?;
    }
    let per_batch = steps.div_ceil(BATCHES).max(1);
    let mut k = 6;
    let mut best: Option<(Duration, crate::sim::StageTimes, crate::sim::StageTimes)> = None;
    let mut cpu_step: Option<Duration> = None;
    for _ in 0..BATCHES {
        let p0 = sim.profile();
        let c0 = thread_cpu_time();
        let t0 = Instant::now();
        for _ in 0..per_batch {
            sim.step_to(k as f64 * dt)?;
            k += 1;
        }
        let e = t0.elapsed();
        if let (Some(c0), Some(c1)) = (c0, thread_cpu_time()) {
            let c = (c1 - c0) / per_batch;
            cpu_step = Some(cpu_step.map_or(c, |b| b.min(c)));
        }
        if best.as_ref().is_none_or(|b| e < b.0) {
            best = Some((e, p0, sim.profile()));
        }
    }
    let (elapsed, p0, p1) = best.expect("at least one batch");
    let step = elapsed / per_batch;
    let per = |a: Duration, b: Duration| (a - b) / per_batch;
    let kin = sim.kinematics(sim.time());
    let geo = sim.build_geometry(kin)?;
    let asm = Bvp::assemble(&geo.wetted, &geo.fs, &geo.block)?;
    // About 0.1 s per batch (an LU of 348 unknowns takes about 1 ms): the thread's CPU time is
    // updated at scheduler ticks, so a batch must span many of them.
    let reps = (100_000_000_000 / (asm.matrix.nrows().pow(3) as u64 * 30 + 1)).clamp(3, 200) as u32;
    let global = faer::get_global_parallelism();
    let mut lu = Duration::MAX;
    let mut cpu_lu: Option<Duration> = None;
    for par in [faer::Par::Seq, global] {
        faer::set_global_parallelism(par);
        for _ in 0..BATCHES {
            let c0 = thread_cpu_time();
            let tl = Instant::now();
            for _ in 0..reps {
                std::hint::black_box(asm.matrix.partial_piv_lu());
            }
            lu = lu.min(tl.elapsed() / reps);
            // Threads other than this one are not counted: only the sequential run is comparable.
            if let (faer::Par::Seq, Some(c0), Some(c1)) = (par, c0, thread_cpu_time()) {
                let c = (c1 - c0) / reps;
                cpu_lu = Some(cpu_lu.map_or(c, |b| b.min(c)));
            }
        }
    }
    faer::set_global_parallelism(global);
    Ok(StepCost {
        body_panels,
        wetted: geo.wetted.len(),
        fs_nodes: geo.fs.len(),
        stages: [
            per(p1.assembly, p0.assembly),
            per(p1.factorisation, p0.factorisation),
            per(p1.solves, p0.solves),
            per(p1.derivatives, p0.derivatives),
            per(p1.forces, p0.forces),
            per(p1.free_surface, p0.free_surface),
        ],
        acceleration: per(p1.acceleration_solves, p0.acceleration_solves)
            + per(p1.acceleration_derivatives, p0.acceleration_derivatives),
        step,
        lu,
        realtime_factor: dt / step.as_secs_f64(),
        cpu: cpu_step.zip(cpu_lu),
        dt,
        stable_step: sim.stable_step(),
    })
}

/// Peak resident memory of this process \[bytes], from /proc (Linux), if available.
pub fn peak_memory() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Least-squares slope of log(cost) against log(unknowns).
fn exponent(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x.ln(), b + y.ln()));
    let (mx, my) = (sx / n, sy / n);
    let num: f64 = points
        .iter()
        .map(|(x, y)| (x.ln() - mx) * (y.ln() - my))
        .sum();
    let den: f64 = points.iter().map(|(x, _)| (x.ln() - mx).powi(2)).sum();
    num / den
}

/// Run the benchmark: the paper's resolution and a sweep of resolutions; a table, or one JSON
/// object.
pub fn run(json: bool, sweep: &[usize]) -> Result<String> {
    let paper = step_cost(150, 300)?;
    // Peak resident memory of the paper's case (before the sweep's larger matrices).
    let memory = peak_memory();
    let mut points = Vec::new();
    let mut rows = Vec::new();
    for &n in sweep {
        let c = step_cost(n, if n > 300 { 5 } else { 20 })?;
        points.push(((c.wetted + c.fs_nodes) as f64, c.step.as_secs_f64()));
        rows.push(c);
    }
    let slope = if points.len() >= 2 {
        exponent(&points)
    } else {
        f64::NAN
    };
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    let step = paper.step.as_secs_f64();
    let extra = paper.acceleration.as_secs_f64();
    let accel_over_velocity = step / (step - extra);
    // The same step cost at the communication step T/50 (the work of a step does not
    // depend on its length).
    let rtf_t50 = 2.0 * std::f64::consts::PI / 1.6 / 50.0 / step;
    // And at the coarsest stable step (99% of the free-surface stability limit).
    let rtf_stable = 0.99 * paper.stable_step / step;
    let cpu = paper.cpu.map(|(st, lu)| {
        (
            st.as_secs_f64(),
            lu.as_secs_f64(),
            st.as_secs_f64() / lu.as_secs_f64(),
            paper.dt / st.as_secs_f64(),
        )
    });
    let opt = |v: Option<f64>| v.map_or_else(|| "null".to_string(), json_number);
    if json {
        return Ok(format!(
            "{{\"step_over_lu\": {}, \"cost_exponent\": {}, \"accpot_over_velocity_only\": {}, \"equal_accuracy_speedup\": null, \"realtime_factor\": {}, \"fmu_over_library\": null, \"step_ms\": {}, \"lu_ms\": {}, \"dt_s\": {}, \"stable_step_s\": {}, \"realtime_factor_at_t_over_50\": {}, \"realtime_factor_at_stability_limit\": {}, \"step_cpu_ms\": {}, \"lu_cpu_ms\": {}, \"step_over_lu_cpu\": {}, \"realtime_factor_cpu\": {}, \"peak_memory_bytes\": {}, \"not_measured\": \"equal_accuracy_speedup and fmu_over_library are measured by examples/convergence.rs and tests/python, not here\"}}\n",
            json_number(step / paper.lu.as_secs_f64()),
            json_number(slope),
            json_number(accel_over_velocity),
            json_number(paper.realtime_factor),
            json_number(ms(paper.step)),
            json_number(ms(paper.lu)),
            json_number(paper.dt),
            json_number(paper.stable_step),
            json_number(rtf_t50),
            json_number(rtf_stable),
            opt(cpu.map(|c| c.0 * 1e3)),
            opt(cpu.map(|c| c.1 * 1e3)),
            opt(cpu.map(|c| c.2)),
            opt(cpu.map(|c| c.3)),
            memory
                .map(|m| m.to_string())
                .unwrap_or_else(|| "null".into()),
        ));
    }
    let names = [
        "assembly",
        "factorisation",
        "solves",
        "derivatives",
        "forces",
        "free surface",
    ];
    let mut s = format!(
        "paper's resolution: {} wetted panels, {} free-surface nodes\n",
        paper.wetted, paper.fs_nodes
    );
    for (n, t) in names.iter().zip(paper.stages) {
        s += &format!("  {n:<16}{:>9.3} ms\n", ms(t));
    }
    s += &format!(
        "  whole step      {:>9.3} ms; one LU {:.3} ms; step / LU = {:.2}\n  acceleration potential (phi_t^M, psi solves and the phi_t body condition): {:.3} ms, step / step without it = {:.3}\n  real-time factor {:.1} at the step {:.4} s ({:.1} at T/50, {:.1} at 0.99 x the free-surface stability limit {:.4} s); peak memory {}\n",
        ms(paper.step),
        ms(paper.lu),
        step / paper.lu.as_secs_f64(),
        extra * 1e3,
        accel_over_velocity,
        paper.realtime_factor,
        paper.dt,
        rtf_t50,
        rtf_stable,
        paper.stable_step,
        memory
            .map(|m| format!("{:.1} MiB", m as f64 / 1048576.0))
            .unwrap_or_else(|| "n/a".into())
    );
    if let Some((st, lu, ratio, rtf)) = cpu {
        s += &format!(
            "  on-CPU time of this thread (without the time other jobs held the core): step {:.3} ms, one sequential LU {:.3} ms, step / LU = {ratio:.2}, real-time factor {rtf:.1}\n",
            st * 1e3,
            lu * 1e3
        );
    }
    s += "\nsweep (body_panels,wetted,fs_nodes,unknowns,step_ms,lu_ms,assembly_ms,factorisation_ms,solves_ms)\n";
    for c in &rows {
        s += &format!(
            "{},{},{},{},{:.3},{:.3},{:.3},{:.3},{:.3}\n",
            c.body_panels,
            c.wetted,
            c.fs_nodes,
            c.wetted + c.fs_nodes,
            ms(c.step),
            ms(c.lu),
            ms(c.stages[0]),
            ms(c.stages[1]),
            ms(c.stages[2])
        );
    }
    s += &format!("fitted exponent of the step cost in the number of unknowns: {slope:.2}\n");
    Ok(s)
}
