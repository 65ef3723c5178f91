//! Benchmarks that print (never timed tests): the cost of a time step by stage, its ratio to one
//! LU factorisation, how the cost grows with the problem size, the real-time factor, the peak
//! memory, the wall time of backward differencing over the acceleration potential at equal
//! accuracy, steps of changing length (an adaptive master, [`varying_steps`]) over equal ones,
//! and the FMU in fmpy over the library. `accpot bench [--json]` and `cargo bench` run them.
//!
//! Every figure is from one run. Steps and LUs are timed in five batches and the fastest batch
//! is reported (other jobs on a shared machine only add time), in wall time and in the thread's
//! own time on the CPU. The step with the acceleration potential over the step without it is
//! `step / (step - a)`, `a` the time spent on what only the acceleration potential needs: the
//! psi_i and phi_t^M solves with their free-surface derivatives and M*, and the phi_t body
//! condition. The real-time factor is given at the default step (`solver.step` = 0: T/20, beyond
//! the explicit free-surface limit; the free-surface step takes Newton corrections with the
//! frozen Jacobian of [`crate::implicit`]), and with the same cost per step at T/50.
//!
//! The equal-accuracy cost ([`equal_accuracy`]): the heave added mass and damping of the
//! semicircle R = 10 m half submerged in forced heave (0.1 m at 1.6 rad/s), at the paper's
//! resolution without refinement next to the body ([`equal_accuracy_config`]). The error of a
//! run is the larger relative error of a'33 and b'33 against the acceleration potential
//! (`Formulation::Bandyk`) at NT = [`EQUAL_ACCURACY_REFERENCE_NT`]; for the acceleration
//! potential and for backward differencing the smallest NT of [`EQUAL_ACCURACY_NT`] whose error
//! is at most [`EQUAL_ACCURACY_TARGET`] is found, and `equal_accuracy_speedup` is the ratio of
//! the wall times of those two runs (backward differencing over the acceleration potential).
//!
//! The FMU against the library ([`fmu_over_library`]): where the FMI 2.0 FMU
//! (`target/fmu/accpot.fmu`, `fmu/build.sh`; or `ACCPOT_BENCH_FMU`) and a Python with fmpy
//! (`.venv/bin/python`, `tests/python/run.sh`; or `ACCPOT_BENCH_PYTHON`) exist,
//! `examples/fmpy_timing.py` runs the paper's forced heave at the defaults (their free surface of
//! eight wavelengths, not the paper's four) in fmpy for
//! [`FMU_PERIODS`] periods at a communication step of T/50, and the same run is timed through
//! `Simulation::step_to` at the same communication points ([`library_run`], this program run
//! again with [`LIBRARY_RUN`]); each run is a process of its own with the same warm-up, the two
//! alternate [`FMU_REPEATS`] times and `fmu_over_library` is the ratio of the fastest of each
//! (`fmu_over_library_cpu` the same in CPU time of the computing thread, which leaves out the
//! time other jobs held the core).
//! Where either is missing the figure is `null` and `not_measured` says why.

use crate::analysis::forced_coefficients;
use crate::bvp::Bvp;
use crate::config::{Config, Dof, Formulation, MotionMode};
use crate::error::{Error, ErrorKind, Result};
use crate::report::json_number;
use crate::sim::Simulation;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::factor;
use std::path::PathBuf;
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
    /// One faer LU of the step's matrix (partial pivoting, in place on a copy of it with the
    /// workspace allocated once, the copy included; the faster of faer's sequential and
    /// multi-threaded runs).
    pub lu: Duration,
    /// Simulated seconds per wall second.
    pub realtime_factor: f64,
    /// Whole step and one LU in this thread's time on the CPU (from /proc, Linux), which leaves
    /// out the time other jobs held the core: the fairer cost on a shared machine.
    pub cpu: Option<(Duration, Duration)>,
    /// The internal time step used \[s].
    pub dt: f64,
    /// The stability limit of the explicit (fixed-point) free-surface step on this grid \[s].
    pub stable_step: f64,
}

/// Batches of timed steps; the batch with the least wall time is reported (the machine may be
/// shared: other jobs only ever add time).
const BATCHES: u32 = 5;

/// Free surface before the beach in the paper's resolution (Sect. 4.2: 100 nodes a side over
/// about four wavelengths), which the step-cost measurements keep; the default is longer.
pub const PAPER_FS_WAVELENGTHS: f64 = 4.0;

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
    c.mesh.fs_wavelengths = PAPER_FS_WAVELENGTHS;
    // The default step: T/20 (on grids of more than 1000 free-surface nodes, which step
    // explicitly, at most 0.95 x the stability limit).
    let mut sim = Simulation::new(c)?;
    let dt = sim.step();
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
    let matrix = Bvp::assemble(&geo.wetted, &geo.fs, &geo.block)?.matrix(&geo.block);
    // About 0.1 s per batch (an LU of 348 unknowns takes about 1 ms): the thread's CPU time is
    // updated at scheduler ticks, so a batch must span many of them.
    let reps = (100_000_000_000 / (matrix.nrows().pow(3) as u64 * 30 + 1)).clamp(3, 200) as u32;
    // The LU in place on a copy of the matrix, with its permutations and faer's workspace
    // allocated once: an allocation of the factors every time (`partial_piv_lu`) would add the
    // allocator's page faults, which depend on the state of the heap rather than on the LU.
    let global = faer::get_global_parallelism();
    let n = matrix.nrows();
    let mut lu = Duration::MAX;
    let mut cpu_lu: Option<Duration> = None;
    let mut work = matrix.clone();
    let (mut perm, mut perm_inv) = (vec![0usize; n], vec![0usize; n]);
    for par in [faer::Par::Seq, global] {
        let mut mem = MemBuffer::new(factor::lu_in_place_scratch::<usize, f64>(
            n,
            n,
            par,
            Default::default(),
        ));
        for _ in 0..BATCHES {
            let c0 = thread_cpu_time();
            let tl = Instant::now();
            for _ in 0..reps {
                work.copy_from(&matrix);
                factor::lu_in_place(
                    work.as_mut(),
                    &mut perm,
                    &mut perm_inv,
                    par,
                    MemStack::new(&mut mem),
                    Default::default(),
                );
                std::hint::black_box(&work);
            }
            lu = lu.min(tl.elapsed() / reps);
            // Threads other than this one are not counted: only the sequential run is comparable.
            if let (faer::Par::Seq, Some(c0), Some(c1)) = (par, c0, thread_cpu_time()) {
                let c = (c1 - c0) / reps;
                cpu_lu = Some(cpu_lu.map_or(c, |b| b.min(c)));
            }
        }
    }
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

/// Steps of changing length ([`varying_steps`]) against equal steps.
#[derive(Debug, Clone, PartialEq)]
pub struct VaryingSteps {
    /// Mean wall time of a step of equal length (T/50).
    pub equal: Duration,
    /// Mean wall time of a step whose length changes every step, the Jacobians it builds
    /// included.
    pub varying: Duration,
    /// Free-surface Jacobians built by the varying steps.
    pub jacobians: usize,
    /// Steps of each kind.
    pub steps: u32,
}

/// Relative amplitude of the change of the step length in [`varying_steps`].
pub const VARYING_STEP_CHANGE: f64 = 0.05;

/// The paper's forced heave stepped as an adaptive master steps it (every communication step
/// of another length, `T/50 (1 + 0.05 sin 0.7 k)`) against equal steps of T/50, in alternating
/// batches of 40 (five each) in one simulation: the mean of each kind, the Jacobians the varying
/// steps build counted in.
pub fn varying_steps() -> Result<VaryingSteps> {
    let mut c = Config::default();
    c.mesh.fs_wavelengths = PAPER_FS_WAVELENGTHS;
    let mut sim = Simulation::new(c)?;
    let h = 2.0 * std::f64::consts::PI / 1.6 / 50.0;
    let mut t = 0.0;
    for _ in 0..5 {
        t += h;
        sim.step_to(t)?;
    }
    let per_batch = 40;
    let (mut equal, mut varying) = (Duration::ZERO, Duration::ZERO);
    let mut jacobians = 0;
    let mut k = 0u32;
    for _ in 0..BATCHES {
        let t0 = Instant::now();
        for _ in 0..per_batch {
            t += h;
            sim.step_to(t)?;
        }
        equal += t0.elapsed();
        let built = sim.free_surface_jacobians();
        let t0 = Instant::now();
        for _ in 0..per_batch {
            t += h * (1.0 + VARYING_STEP_CHANGE * (0.7 * k as f64).sin());
            k += 1;
            sim.step_to(t)?;
        }
        varying += t0.elapsed();
        jacobians += sim.free_surface_jacobians() - built;
        // Back to the equal steps' own Jacobian (kept), which a length takes once it has lasted
        // SETTLED_STEPS steps: the timed equal steps are all settled ones.
        for _ in 0..crate::implicit::SETTLED_STEPS {
            t += h;
            sim.step_to(t)?;
        }
    }
    let steps = per_batch * BATCHES;
    Ok(VaryingSteps {
        equal: equal / steps,
        varying: varying / steps,
        jacobians,
        steps,
    })
}

/// Peak resident memory of this process \[bytes], from /proc (Linux), if available.
pub fn peak_memory() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Forcing frequency of the equal-accuracy and FMU runs \[rad/s] (the paper's forced heave).
const SIGMA: f64 = 1.6;

/// The NT (steps per period) the equal-accuracy study chooses from.
pub const EQUAL_ACCURACY_NT: [usize; 20] = [
    5, 6, 8, 10, 12, 15, 20, 25, 30, 40, 50, 75, 100, 150, 200, 300, 400, 600, 800, 1000,
];
/// The accuracy target: the larger relative error of a'33 and b'33 against the reference.
pub const EQUAL_ACCURACY_TARGET: f64 = 0.05;
/// NT of the reference run (the acceleration potential, `Formulation::Bandyk`).
pub const EQUAL_ACCURACY_REFERENCE_NT: usize = 200;
/// Periods per run: a ramp of two periods, then the analysed last three.
const EQUAL_ACCURACY_PERIODS: usize = 6;

/// One run of the equal-accuracy study.
#[derive(Debug, Clone, PartialEq)]
pub struct AccuracyRun {
    /// The formulation.
    pub formulation: Formulation,
    /// Steps per period.
    pub nt: usize,
    /// The larger relative error of a'33 and b'33 against the reference; `None` when the run
    /// failed (below the stable NT the free-surface instability check stops it).
    pub error: Option<f64>,
    /// Why the run failed.
    pub failure: Option<String>,
    /// Wall time of the run (`forced_coefficients`: the six periods and the analysis) \[s].
    pub seconds: f64,
}

/// The equal-accuracy cost of the heave added mass and damping.
#[derive(Debug, Clone, PartialEq)]
pub struct EqualAccuracy {
    /// a'33 and b'33 of the reference run.
    pub reference: [f64; 2],
    /// Wall time of the reference run \[s].
    pub reference_seconds: f64,
    /// Every run, in the order they were made.
    pub runs: Vec<AccuracyRun>,
    /// Per formulation (acceleration potential, backward differencing): the run at the smallest
    /// NT of [`EQUAL_ACCURACY_NT`] that reaches the target, if one does.
    pub reached: [Option<AccuracyRun>; 2],
    /// The run at the next smaller NT of the list (which misses the target), if there is one.
    pub below: [Option<AccuracyRun>; 2],
}

impl EqualAccuracy {
    /// Wall time of backward differencing over that of the acceleration potential, each at its
    /// smallest NT that reaches the target.
    pub fn speedup(&self) -> Option<f64> {
        match &self.reached {
            [Some(a), Some(b)] => Some(b.seconds / a.seconds),
            _ => None,
        }
    }
}

/// The configuration of the study: the semicircle R = 10 m half submerged, forced heave of
/// 0.1 m at 1.6 rad/s, 150 body panels and 25 free-surface nodes per wavelength (the paper's
/// resolution) without refinement next to the body (`mesh.fs_refinement = 1`, so that NT down
/// to about 10 is stable), a ramp of two periods.
pub fn equal_accuracy_config(formulation: Formulation) -> Config {
    let mut c = Config::default();
    c.fluid.free_surface = true;
    c.mesh.body_panels = 150;
    c.mesh.fs_nodes_per_wavelength = 25.0;
    c.mesh.fs_wavelengths = PAPER_FS_WAVELENGTHS;
    c.mesh.fs_refinement = 1.0;
    c.mesh.wave_frequency = SIGMA;
    c.solver.formulation = formulation;
    c.ramp_time = 2.0 * 2.0 * std::f64::consts::PI / SIGMA;
    for m in c.motion.iter_mut() {
        m.mode = MotionMode::Fixed;
        m.amplitude = 0.0;
    }
    let h = &mut c.motion[Dof::Heave.index()];
    h.mode = MotionMode::Harmonic;
    h.amplitude = 0.1;
    h.frequency = SIGMA;
    c
}

/// a'33 and b'33 at `nt` steps per period, and the wall time.
fn heave_coefficients(f: Formulation, nt: usize) -> (Result<[f64; 2]>, f64) {
    let t0 = Instant::now();
    let r = forced_coefficients(
        &equal_accuracy_config(f),
        Dof::Heave,
        EQUAL_ACCURACY_PERIODS,
        nt,
    )
    .map(|c| {
        let i = Dof::Heave.index();
        [c.added_mass_nd[i], c.damping_nd[i]]
    });
    (r, t0.elapsed().as_secs_f64())
}

/// Measure the equal-accuracy cost. For each formulation the smallest NT of
/// [`EQUAL_ACCURACY_NT`] whose error is at most [`EQUAL_ACCURACY_TARGET`] is found by bisection
/// of the list, which takes the error to fall as NT grows (runs below the stable NT fail and
/// count as missing the target); the run at the next smaller NT is always among those made and
/// shows the target missed there. The runs are made one at a time on this thread.
pub fn equal_accuracy() -> Result<EqualAccuracy> {
    let (reference, reference_seconds) =
        heave_coefficients(Formulation::Bandyk, EQUAL_ACCURACY_REFERENCE_NT);
    let reference = reference?;
    let mut runs = Vec::new();
    let mut reached = [None, None];
    let mut below = [None, None];
    for (k, f) in [Formulation::Bandyk, Formulation::BackwardDifference]
        .into_iter()
        .enumerate()
    {
        let mut made: Vec<Option<AccuracyRun>> = vec![None; EQUAL_ACCURACY_NT.len()];
        let (mut lo, mut hi) = (0, EQUAL_ACCURACY_NT.len());
        while lo < hi {
            let mid = (lo + hi) / 2;
            let nt = EQUAL_ACCURACY_NT[mid];
            let (r, seconds) = heave_coefficients(f, nt);
            let run = match r {
                Ok([a, b]) => AccuracyRun {
                    formulation: f,
                    nt,
                    error: Some(
                        (a / reference[0] - 1.0)
                            .abs()
                            .max((b / reference[1] - 1.0).abs()),
                    ),
                    failure: None,
                    seconds,
                },
                Err(e) => AccuracyRun {
                    formulation: f,
                    nt,
                    error: None,
                    failure: Some(e.to_string()),
                    seconds,
                },
            };
            let ok = run.error.is_some_and(|e| e <= EQUAL_ACCURACY_TARGET);
            runs.push(run.clone());
            made[mid] = Some(run);
            if ok {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        if hi < EQUAL_ACCURACY_NT.len() {
            reached[k] = made[hi].clone();
        }
        if hi > 0 {
            below[k] = made[hi - 1].clone();
        }
    }
    Ok(EqualAccuracy {
        reference,
        reference_seconds,
        runs,
        reached,
        below,
    })
}

/// The FMU driven by fmpy against the same run through the library.
#[derive(Debug, Clone, PartialEq)]
pub struct FmuTiming {
    /// Wall time of the FMU run in fmpy, from fmi2Instantiate to the last fmi2DoStep, the best
    /// of [`FMU_REPEATS`] \[s].
    pub fmu_seconds: f64,
    /// Wall time of the library run, from `Simulation::new` to the last `step_to`, the best of
    /// [`FMU_REPEATS`] \[s].
    pub library_seconds: f64,
    /// The same spans in CPU time of the thread that computes them (without the time other jobs
    /// held the core), the best of each, where the system reports it \[s].
    pub cpu_seconds: Option<[f64; 2]>,
    /// The parts of the fastest FMU run and of the fastest library run, where reported: setup
    /// (fmi2Instantiate to the first outputs after initialisation; `Simulation::new` and the
    /// first outputs), the steps (in fmpy's `doStep`; in `step_to`) and the outputs (in fmpy's
    /// `getReal` of every output; copying them) \[s].
    pub parts: [Option<[f64; 3]>; 2],
    /// Communication step \[s].
    pub step: f64,
    /// Communication steps.
    pub steps: usize,
    /// The heave force at the end of the FMU run and of the library run \[N/m].
    pub final_force: [f64; 2],
}

impl FmuTiming {
    /// The fastest run of a side (0 the FMU, 1 the library) in parts: setup \[ms], and per
    /// communication step the step \[ms], the outputs \[us] and the rest of the loop \[us].
    pub fn per_step(&self, side: usize) -> Option<[f64; 4]> {
        let [setup, step, outputs] = self.parts[side]?;
        let total = [self.fmu_seconds, self.library_seconds][side];
        let n = self.steps as f64;
        Some([
            setup * 1e3,
            step / n * 1e3,
            outputs / n * 1e6,
            (total - setup - step - outputs) / n * 1e6,
        ])
    }
}

/// Alternating runs of the FMU and the library; the fastest of each is reported.
pub const FMU_REPEATS: usize = 8;
/// Periods simulated by each run.
pub const FMU_PERIODS: usize = 6;

/// The repository root this crate was built from (where `target/fmu`, `.venv` and `examples`
/// are).
fn repository_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The FMU (`ACCPOT_BENCH_FMU`, by default `target/fmu/accpot.fmu`) and the Python with fmpy
/// (`ACCPOT_BENCH_PYTHON`, by default `.venv/bin/python`, made by `tests/python/run.sh`), both
/// relative to the repository root.
fn fmu_and_python() -> (PathBuf, PathBuf) {
    let root = repository_root();
    let var =
        |name: &str, default: PathBuf| std::env::var_os(name).map(PathBuf::from).unwrap_or(default);
    (
        var("ACCPOT_BENCH_FMU", root.join("target/fmu/accpot.fmu")),
        var("ACCPOT_BENCH_PYTHON", root.join(".venv/bin/python")),
    )
}

/// One number of the flat JSON object a timing run prints.
fn json_field(text: &str, key: &str) -> Option<f64> {
    let v: serde_json::Value = serde_json::from_str(text.trim()).ok()?;
    v.get(key)?.as_f64()
}

/// The option that makes `accpot bench` (and the binary of `cargo bench`) the library's side of
/// [`fmu_over_library`]: `bench --library-run STOP STEP` runs [`library_run`] and prints its
/// JSON object.
pub const LIBRARY_RUN: &str = "--library-run";

/// Steps of the untimed run that each side of [`fmu_over_library`] makes in its process before
/// the timed one (as `examples/fmpy_timing.py`).
pub const WARM_UP_STEPS: usize = 20;

/// An error of the arguments of [`library_run`].
fn invalid_input(message: String) -> Error {
    Error::new(ErrorKind::InvalidInput, message)
}

/// `Some` when `args` (a program's arguments) ask for [`library_run`]: [`LIBRARY_RUN`] followed
/// by STOP and STEP, anywhere among them.
pub fn library_run_from_args(args: &[String]) -> Option<Result<String>> {
    let k = args.iter().position(|a| a == LIBRARY_RUN)?;
    let number = |i: usize, name: &str| -> Result<f64> {
        let text = args.get(i).ok_or_else(|| {
            invalid_input(format!(
                "{LIBRARY_RUN} needs STOP and STEP (missing {name})"
            ))
        })?;
        text.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && *v > 0.0)
            .ok_or_else(|| {
                invalid_input(format!(
                    "{LIBRARY_RUN}: {name} `{text}` is not a positive number"
                ))
            })
    };
    Some(number(k + 1, "STOP").and_then(|stop| library_run(stop, number(k + 2, "STEP")?)))
}

/// The library's side of [`fmu_over_library`], in the calling process, the counterpart of
/// `examples/fmpy_timing.py`: an untimed run of [`WARM_UP_STEPS`] steps (a simulation made and
/// dropped), then the timed one, from `Simulation::new` to the last `step_to` at the
/// communication points `k STEP + STEP` up to STOP, every output copied after each step. The
/// JSON object the script prints: seconds, cpu_seconds (this thread's, where the system
/// reports it), steps, time, the final heave force, and the parts of the timed span:
/// setup_seconds (`Simulation::new` and the first outputs), step_seconds (in `step_to`) and
/// outputs_seconds (copying the outputs).
pub fn library_run(stop: f64, step: f64) -> Result<String> {
    let ratio = (stop / step).round();
    if !(1.0..=1e6).contains(&ratio) {
        return Err(invalid_input(format!(
            "{LIBRARY_RUN}: STOP / STEP = {stop} / {step} must be 1 to 1e6 steps"
        )));
    }
    let steps = ratio as usize;
    let run = |steps: usize| -> Result<(f64, Option<f64>, f64, [f64; 3])> {
        let c0 = thread_cpu_time();
        let t0 = Instant::now();
        let mut sim = Simulation::new(Config::default())?;
        let mut outputs = sim.outputs().clone();
        let setup = t0.elapsed().as_secs_f64();
        let (mut in_step, mut in_outputs) = (0.0, 0.0);
        for k in 0..steps {
            let a = Instant::now();
            // The FMU's arithmetic: currentCommunicationPoint + communicationStepSize.
            sim.step_to(k as f64 * step + step)?;
            let b = Instant::now();
            outputs = sim.outputs().clone();
            in_step += (b - a).as_secs_f64();
            in_outputs += b.elapsed().as_secs_f64();
        }
        let seconds = t0.elapsed().as_secs_f64();
        let cpu = c0
            .zip(thread_cpu_time())
            .map(|(a, b)| (b - a).as_secs_f64());
        let force = std::hint::black_box(outputs).force_total[Dof::Heave.index()];
        Ok((seconds, cpu, force, [setup, in_step, in_outputs]))
    };
    run(WARM_UP_STEPS.min(steps))?;
    let (seconds, cpu, force, [setup, in_step, in_outputs]) = run(steps)?;
    Ok(format!(
        "{{\"seconds\": {}, \"cpu_seconds\": {}, \"steps\": {steps}, \"time\": {}, \"force_heave_total\": {}, \"setup_seconds\": {}, \"step_seconds\": {}, \"outputs_seconds\": {}}}\n",
        json_number(seconds),
        cpu.map_or_else(|| "null".to_string(), json_number),
        json_number(steps as f64 * step),
        json_number(force),
        json_number(setup),
        json_number(in_step),
        json_number(in_outputs),
    ))
}

/// What one timed run of a side of [`fmu_over_library`] printed.
struct TimedRun {
    seconds: f64,
    cpu_seconds: Option<f64>,
    final_force: f64,
    /// Setup, steps and outputs, where the run reports them \[s].
    parts: Option<[f64; 3]>,
}

/// One timed run of a side of [`fmu_over_library`]: the program and its arguments.
fn timed_run(
    program: &std::path::Path,
    args: &[String],
    steps: usize,
) -> std::result::Result<TimedRun, String> {
    let what = || format!("{} {}", program.display(), args.join(" "));
    let out = std::process::Command::new(program)
        .args(args)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", what()))?;
    let text = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        return Err(format!(
            "{} failed ({}): {}",
            what(),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    let seconds = json_field(&text, "seconds")
        .ok_or_else(|| format!("{} printed no wall time: {text}", what()))?;
    let got_steps = json_field(&text, "steps").unwrap_or(f64::NAN);
    if got_steps != steps as f64 {
        return Err(format!("{} made {got_steps} steps, not {steps}", what()));
    }
    let part = |key: &str| json_field(&text, key);
    Ok(TimedRun {
        seconds,
        cpu_seconds: part("cpu_seconds"),
        final_force: part("force_heave_total").unwrap_or(f64::NAN),
        parts: part("setup_seconds")
            .zip(part("step_seconds"))
            .zip(part("outputs_seconds"))
            .map(|((a, b), c)| [a, b, c]),
    })
}

/// The paper's forced heave at the defaults for [`FMU_PERIODS`] periods at a communication
/// step of T/50, driven by fmpy (`examples/fmpy_timing.py`, FMI 2.0 co-simulation, every
/// output read after each step) and through `Simulation::step_to` at the same communication
/// points (every output copied after each step, [`library_run`]). Each run is a process of its
/// own (this program again, with [`LIBRARY_RUN`], for the library), with the same warm-up,
/// the two sides alternating: a long-running process that has already made larger
/// simulations keeps a heap grown to their size, which a fresh one has to grow and fault in
/// first. `Err` says why it was not measured.
pub fn fmu_over_library() -> std::result::Result<FmuTiming, String> {
    let (fmu, python) = fmu_and_python();
    let script = repository_root().join("examples/fmpy_timing.py");
    if !fmu.is_file() {
        return Err(format!(
            "no FMU at {} (fmu/build.sh builds it; ACCPOT_BENCH_FMU names another)",
            fmu.display()
        ));
    }
    if !python.is_file() {
        return Err(format!(
            "no Python at {} (tests/python/run.sh makes the venv with fmpy; ACCPOT_BENCH_PYTHON names another)",
            python.display()
        ));
    }
    let this = std::env::current_exe()
        .map_err(|e| format!("cannot find this program to run the library's side: {e}"))?;
    let period = 2.0 * std::f64::consts::PI / SIGMA;
    let step = period / 50.0;
    let steps = FMU_PERIODS * 50;
    let stop = steps as f64 * step;
    let fmu_args = [
        script.display().to_string(),
        fmu.display().to_string(),
        format!("{stop}"),
        format!("{step}"),
    ];
    let lib_args = [
        "bench".to_string(),
        LIBRARY_RUN.to_string(),
        format!("{stop}"),
        format!("{step}"),
    ];
    let mut best = [f64::INFINITY; 2];
    let mut parts = [None; 2];
    let mut cpu_best = Some([f64::INFINITY; 2]);
    let mut final_force = [f64::NAN; 2];
    for _ in 0..FMU_REPEATS {
        let runs = [
            timed_run(&python, &fmu_args, steps)?,
            timed_run(&this, &lib_args, steps)?,
        ];
        for (i, r) in runs.iter().enumerate() {
            if r.seconds < best[i] {
                best[i] = r.seconds;
                parts[i] = r.parts;
            }
            final_force[i] = r.final_force;
            cpu_best = match (cpu_best, r.cpu_seconds) {
                (Some(mut c), Some(s)) => {
                    c[i] = c[i].min(s);
                    Some(c)
                }
                _ => None,
            };
        }
    }
    Ok(FmuTiming {
        fmu_seconds: best[0],
        library_seconds: best[1],
        cpu_seconds: cpu_best,
        parts,
        step,
        steps,
        final_force,
    })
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
    // The same step cost at the communication step T/50 (iterated like the default
    // step, so its work per step is the same).
    let rtf_t50 = 2.0 * std::f64::consts::PI / 1.6 / 50.0 / step;
    let cpu = paper.cpu.map(|(st, lu)| {
        (
            st.as_secs_f64(),
            lu.as_secs_f64(),
            st.as_secs_f64() / lu.as_secs_f64(),
            paper.dt / st.as_secs_f64(),
        )
    });
    let opt = |v: Option<f64>| v.map_or_else(|| "null".to_string(), json_number);
    let accuracy = equal_accuracy()?;
    let varying = varying_steps()?;
    let fmu = fmu_over_library();
    let mut not_measured = Vec::new();
    if accuracy.speedup().is_none() {
        not_measured.push(format!(
            "equal_accuracy_speedup: no NT up to {} reaches the error {EQUAL_ACCURACY_TARGET} with both formulations",
            EQUAL_ACCURACY_NT[EQUAL_ACCURACY_NT.len() - 1]
        ));
    }
    if let Err(why) = &fmu {
        not_measured.push(format!("fmu_over_library: {why}"));
    }
    if json {
        let fmu_ok = fmu.as_ref().ok();
        let mut fields: Vec<(String, String)> = vec![
            (
                "step_over_lu".into(),
                json_number(step / paper.lu.as_secs_f64()),
            ),
            ("cost_exponent".into(), json_number(slope)),
            (
                "accpot_over_velocity_only".into(),
                json_number(accel_over_velocity),
            ),
            ("equal_accuracy_speedup".into(), opt(accuracy.speedup())),
            ("realtime_factor".into(), json_number(paper.realtime_factor)),
            (
                "fmu_over_library".into(),
                opt(fmu_ok.map(|f| f.fmu_seconds / f.library_seconds)),
            ),
            (
                "varying_step_over_equal".into(),
                json_number(varying.varying.as_secs_f64() / varying.equal.as_secs_f64()),
            ),
            (
                "varying_step_jacobians".into(),
                varying.jacobians.to_string(),
            ),
            ("step_ms".into(), json_number(ms(paper.step))),
            ("lu_ms".into(), json_number(ms(paper.lu))),
            ("dt_s".into(), json_number(paper.dt)),
            ("stable_step_s".into(), json_number(paper.stable_step)),
            ("realtime_factor_at_t_over_50".into(), json_number(rtf_t50)),
            ("step_cpu_ms".into(), opt(cpu.map(|c| c.0 * 1e3))),
            ("lu_cpu_ms".into(), opt(cpu.map(|c| c.1 * 1e3))),
            ("step_over_lu_cpu".into(), opt(cpu.map(|c| c.2))),
            ("realtime_factor_cpu".into(), opt(cpu.map(|c| c.3))),
            (
                "peak_memory_bytes".into(),
                memory
                    .map(|m| m.to_string())
                    .unwrap_or_else(|| "null".into()),
            ),
            (
                "equal_accuracy_target".into(),
                json_number(EQUAL_ACCURACY_TARGET),
            ),
            (
                "equal_accuracy_reference_nt".into(),
                EQUAL_ACCURACY_REFERENCE_NT.to_string(),
            ),
            (
                "equal_accuracy_reference_s".into(),
                json_number(accuracy.reference_seconds),
            ),
        ];
        for (k, name) in ["bandyk", "backward_difference"].into_iter().enumerate() {
            let r = accuracy.reached[k].as_ref();
            let b = accuracy.below[k].as_ref();
            let nt = |r: Option<&AccuracyRun>| r.map_or("null".into(), |r| r.nt.to_string());
            let err = |r: Option<&AccuracyRun>| opt(r.and_then(|r| r.error));
            fields.push((format!("equal_accuracy_{name}_nt"), nt(r)));
            fields.push((format!("equal_accuracy_{name}_error"), err(r)));
            fields.push((
                format!("equal_accuracy_{name}_s"),
                opt(r.map(|r| r.seconds)),
            ));
            fields.push((format!("equal_accuracy_{name}_below_nt"), nt(b)));
            fields.push((format!("equal_accuracy_{name}_below_error"), err(b)));
        }
        fields.extend([
            ("fmu_s".into(), opt(fmu_ok.map(|f| f.fmu_seconds))),
            (
                "fmu_over_library_cpu".into(),
                opt(fmu_ok.and_then(|f| f.cpu_seconds).map(|c| c[0] / c[1])),
            ),
            (
                "fmu_cpu_s".into(),
                opt(fmu_ok.and_then(|f| f.cpu_seconds).map(|c| c[0])),
            ),
            (
                "fmu_library_cpu_s".into(),
                opt(fmu_ok.and_then(|f| f.cpu_seconds).map(|c| c[1])),
            ),
            (
                "fmu_library_s".into(),
                opt(fmu_ok.map(|f| f.library_seconds)),
            ),
            (
                "fmu_communication_step_s".into(),
                opt(fmu_ok.map(|f| f.step)),
            ),
            (
                "fmu_steps".into(),
                fmu_ok.map_or("null".into(), |f| f.steps.to_string()),
            ),
            (
                "fmu_final_heave_force".into(),
                opt(fmu_ok.map(|f| f.final_force[0])),
            ),
            (
                "library_final_heave_force".into(),
                opt(fmu_ok.map(|f| f.final_force[1])),
            ),
        ]);
        for (side, name) in [(0, "fmu"), (1, "library")] {
            let part = |k: usize| opt(fmu_ok.and_then(|f| f.per_step(side)).map(|p| p[k]));
            fields.extend([
                (format!("{name}_setup_ms"), part(0)),
                (format!("{name}_step_ms"), part(1)),
                (format!("{name}_outputs_us"), part(2)),
                (format!("{name}_loop_rest_us"), part(3)),
            ]);
        }
        if !not_measured.is_empty() {
            fields.push((
                "not_measured".into(),
                serde_json::Value::String(not_measured.join("; ")).to_string(),
            ));
        }
        let body: Vec<String> = fields
            .iter()
            .map(|(k, v)| format!("\"{k}\": {v}"))
            .collect();
        return Ok(format!("{{{}}}\n", body.join(", ")));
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
        "  whole step      {:>9.3} ms; one LU {:.3} ms; step / LU = {:.2}\n  acceleration potential (phi_t^M, psi solves and the phi_t body condition): {:.3} ms, step / step without it = {:.3}\n  real-time factor {:.1} at the default step {:.4} s = T/{:.0} ({:.1} at T/50; explicit free-surface stability limit {:.4} s); peak memory {}\n",
        ms(paper.step),
        ms(paper.lu),
        step / paper.lu.as_secs_f64(),
        extra * 1e3,
        accel_over_velocity,
        paper.realtime_factor,
        paper.dt,
        2.0 * std::f64::consts::PI / 1.6 / paper.dt,
        rtf_t50,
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
    s += &format!(
        "\nequal-accuracy cost, semicircle heave (150 body panels, 25 free-surface nodes per wavelength, mesh.fs_refinement = 1, {EQUAL_ACCURACY_PERIODS} periods per run): target error {EQUAL_ACCURACY_TARGET} (the larger relative error of a'33, b'33 against bandyk at NT = {EQUAL_ACCURACY_REFERENCE_NT}: a'33 = {:.5}, b'33 = {:.5}, {:.2} s)\n",
        accuracy.reference[0], accuracy.reference[1], accuracy.reference_seconds
    );
    for r in &accuracy.runs {
        s += &format!(
            "  {:<19} NT {:>4}: {} in {:.2} s\n",
            r.formulation.name(),
            r.nt,
            match (&r.error, &r.failure) {
                (Some(e), _) => format!("error {e:.3e}"),
                (None, Some(f)) => format!("failed ({f})"),
                (None, None) => "failed".into(),
            },
            r.seconds
        );
    }
    for (k, name) in ["bandyk", "backward_difference"].into_iter().enumerate() {
        match &accuracy.reached[k] {
            Some(r) => {
                s += &format!(
                    "  {name}: smallest NT of the list reaching it {} (error {:.3e}, {:.2} s)",
                    r.nt,
                    r.error.unwrap_or(f64::NAN),
                    r.seconds
                );
                if let Some(b) = &accuracy.below[k] {
                    s += &format!(
                        "; NT {} misses it ({})",
                        b.nt,
                        match b.error {
                            Some(e) => format!("error {e:.3e}"),
                            None => "the run fails: unstable or invalid at this NT".into(),
                        }
                    );
                }
                s += "\n";
            }
            None => s += &format!("  {name}: no NT of the list reaches it\n"),
        }
    }
    match accuracy.speedup() {
        Some(x) => {
            s += &format!(
                "  wall time of backward differencing / acceleration potential at equal accuracy: {x:.1}\n"
            )
        }
        None => s += "  equal-accuracy speedup not measured\n",
    }
    s += &format!(
        "\nsteps of changing length (an adaptive master), paper's forced heave: T/50 (1 + {VARYING_STEP_CHANGE} sin 0.7 k) against equal steps of T/50, {} of each in alternating batches: {:.3} against {:.3} ms a step, varying / equal = {:.3}, {} free-surface Jacobians built by the varying steps\n",
        varying.steps,
        ms(varying.varying),
        ms(varying.equal),
        varying.varying.as_secs_f64() / varying.equal.as_secs_f64(),
        varying.jacobians
    );
    match &fmu {
        Ok(f) => {
            s += &format!(
                "\nFMU in fmpy against the library, paper's forced heave, {FMU_PERIODS} periods at the communication step T/50 = {:.4} s ({} steps), best of {FMU_REPEATS} alternating runs: FMU {:.3} s, library {:.3} s, FMU / library = {:.3}{}; final heave force {:e} (FMU) and {:e} N/m (library), {}\n",
                f.step,
                f.steps,
                f.fmu_seconds,
                f.library_seconds,
                f.fmu_seconds / f.library_seconds,
                f.cpu_seconds.map_or(String::new(), |[a, b]| format!(
                    " (on-CPU time of the computing thread: FMU {a:.3} s, library {b:.3} s, FMU / library = {:.3})",
                    a / b
                )),
                f.final_force[0],
                f.final_force[1],
                if f.final_force[0] == f.final_force[1] {
                    "bit for bit the same".to_string()
                } else {
                    format!(
                        "relative difference {:.1e}",
                        (f.final_force[0] / f.final_force[1] - 1.0).abs()
                    )
                }
            );
            if let (Some(a), Some(b)) = (f.per_step(0), f.per_step(1)) {
                s += &format!(
                    "  the two fastest runs in parts: instantiation to initialised {:.1} ms (library: Simulation::new {:.1} ms); a communication step: fmpy's doStep {:.3} ms (library: step_to {:.3} ms), fmpy's getReal of every output {:.1} us (library: copying them {:.1} us), the rest of the loop {:.1} us ({:.1} us)\n",
                    a[0], b[0], a[1], b[1], a[2], b[2], a[3], b[3]
                );
            }
        }
        Err(why) => s += &format!("\nFMU over library not measured: {why}\n"),
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(a: &[&str]) -> Vec<String> {
        a.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn the_library_run_is_asked_for_by_its_option_alone() {
        assert!(library_run_from_args(&args(&["--json"])).is_none());
        assert!(library_run_from_args(&args(&[])).is_none());
        for (bad, named) in [
            (&["bench", LIBRARY_RUN][..], "missing STOP"),
            (&[LIBRARY_RUN, "1"][..], "missing STEP"),
            (&[LIBRARY_RUN, "x", "1"][..], "STOP `x`"),
            (&[LIBRARY_RUN, "1", "-0.1"][..], "STEP `-0.1`"),
            (&[LIBRARY_RUN, "1", "nan"][..], "STEP `nan`"),
            (&[LIBRARY_RUN, "1", "3"][..], "1 to 1e6 steps"),
            (&[LIBRARY_RUN, "1e300", "1e-300"][..], "1 to 1e6 steps"),
        ] {
            let e = library_run_from_args(&args(bad))
                .expect("asked for")
                .expect_err("refused");
            assert!(e.to_string().contains(named), "{e}");
        }
    }

    #[test]
    fn the_library_run_prints_what_the_fmu_side_prints() {
        let step = 2.0 * std::f64::consts::PI / SIGMA / 50.0;
        let text = library_run_from_args(&args(&[
            "bench",
            LIBRARY_RUN,
            &format!("{}", 3.0 * step),
            &format!("{step}"),
        ]))
        .expect("asked for")
        .expect("runs");
        assert_eq!(json_field(&text, "steps"), Some(3.0));
        let seconds = json_field(&text, "seconds").expect("seconds");
        let parts: Vec<f64> = ["setup_seconds", "step_seconds", "outputs_seconds"]
            .iter()
            .map(|k| json_field(&text, k).expect("a part"))
            .collect();
        assert!(parts.iter().all(|p| *p >= 0.0), "{text}");
        assert!(parts.iter().sum::<f64>() <= seconds, "{text}");
        // The same three steps through the library: the same force, every digit.
        let mut sim = Simulation::new(Config::default()).unwrap();
        for k in 0..3 {
            sim.step_to(k as f64 * step + step).unwrap();
        }
        assert_eq!(
            json_field(&text, "force_heave_total"),
            Some(sim.outputs().force_total[Dof::Heave.index()])
        );
    }
}
