//! Restore and retry: a co-simulation master that recovers from a numerical blow-up of the FMU.
//!
//! The paper's forced heave with 45 degrees of roll (Fig. 8) with Kang's formulation, on the
//! paper's grid, at 20 steps per period: the free-surface stepping becomes unstable and the FMU
//! stops the step with `fmi2Error` and a message saying what happened and what to change. The
//! master keeps the FMU state of the last completed communication point
//! (`fmi2GetFMUstate`), restores it (`fmi2SetFMUstate`) and continues with half the
//! communication step, which halves the internal step too (internal steps are at most
//! `min(h, solver.step)`); the run then completes. The same through FMI 3.0 with
//! `fmi3GetFMUState` / `fmi3SetFMUState`.
//!
//!     cargo run --release --example restore_retry

#[macro_use]
#[path = "support/out.rs"]
mod out;

use accpot::fmi::fmi2::*;
use accpot::fmi::fmi3 as f3;
use accpot::fmi::variables::Table;
use std::f64::consts::PI;
use std::ffi::{CStr, CString, c_void};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

type Log = Mutex<Vec<String>>;

unsafe extern "C" fn logger(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    _status: fmi2Status,
    _category: fmi2String,
    _format: fmi2String,
    text: fmi2String,
) {
    let log = unsafe { &*(env as *const Log) };
    let m = unsafe { CStr::from_ptr(text) }
        .to_string_lossy()
        .into_owned();
    log.lock().unwrap().push(m);
}

unsafe extern "C" fn logger3(
    env: *mut c_void,
    _status: f3::fmi3Status,
    _category: f3::fmi3String,
    message: f3::fmi3String,
) {
    let log = unsafe { &*(env as *const Log) };
    let m = unsafe { CStr::from_ptr(message) }
        .to_string_lossy()
        .into_owned();
    log.lock().unwrap().push(m);
}

fn vr(name: &str) -> u32 {
    Table::get().by_name(name).unwrap().vr
}

const SIGMA: f64 = 1.6;
const PERIODS: f64 = 6.0;

/// Parameters by name.
type Named<T> = Vec<(&'static str, T)>;

/// The parameters of the case: reals and integers (enumeration items are 1-based).
fn parameters(steps_per_period: f64) -> (Named<f64>, Named<i64>) {
    let t = 2.0 * PI / SIGMA;
    (
        vec![
            ("mesh.fs_nodes_per_wavelength", 25.0),
            ("mesh.fs_refinement", 1.0),
            ("mesh.wave_frequency", SIGMA),
            ("motion.ramp_time", 2.0 * t),
            ("motion.heave.amplitude", 0.1),
            ("motion.heave.frequency", SIGMA),
            ("motion.roll.amplitude", PI / 4.0),
            ("motion.roll.frequency", 0.6 * SIGMA),
            ("solver.step", t / steps_per_period),
        ],
        vec![
            ("mesh.body_panels", 150),
            ("solver.formulation", 3), // kang
            ("motion.roll.mode", 2),   // harmonic
        ],
    )
}

/// What a run did.
#[derive(Debug, Default)]
pub struct Report {
    /// Failed steps: the communication point and the logged message.
    pub failures: Vec<(f64, String)>,
    /// Completed communication steps.
    pub steps: usize,
    /// The time reached.
    pub end: f64,
    /// `force.heave.total` after every completed step, with its time.
    pub history: Vec<(f64, f64)>,
}

/// The master loop, for either FMI version: `step(t, h)` returns the status, `save`/`restore`
/// keep one FMU state, `force` reads `force.heave.total`. A state is saved at the start of
/// every period (a checkpoint); when a step fails, the master goes back to the last checkpoint
/// and continues with half the communication step.
/// `Retry::No` stops at the first failure; `Retry::Halve` goes back and halves the step;
/// `Retry::HalveAt(t)` halves the step at `t` without any failure (the schedule a retried run
/// ends up with).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Retry {
    No,
    Halve,
    HalveAt(f64),
}

fn master(
    mut step: impl FnMut(f64, f64) -> i32,
    mut save: impl FnMut(),
    mut restore: impl FnMut(),
    mut force: impl FnMut() -> f64,
    log: &Log,
    retry: Retry,
) -> Report {
    let period = 2.0 * PI / SIGMA;
    let t_end = PERIODS * period;
    let mut h = period / 20.0;
    let (mut t, mut checkpoint) = (0.0, 0.0);
    let mut r = Report::default();
    save();
    while t < t_end - 1e-9 {
        if let Retry::HalveAt(th) = retry
            && (t - th).abs() < 1e-9
            && h > period / 30.0
        {
            h /= 2.0;
        }
        let hk = h.min(t_end - t);
        if step(t, hk) == 0 {
            t += hk;
            r.steps += 1;
            // Drop what a restore undid.
            r.history.retain(|&(ti, _)| ti < t - 1e-9);
            r.history.push((t, force()));
            // A new period has begun: keep a state there.
            if (t / period + 1e-9).floor() > (checkpoint / period + 1e-9).floor() {
                save();
                checkpoint = t;
            }
            continue;
        }
        let m = log.lock().unwrap().last().cloned().unwrap_or_default();
        r.failures.push((t, m));
        if retry != Retry::Halve || r.failures.len() > 4 {
            break;
        }
        restore();
        t = checkpoint;
        h /= 2.0;
    }
    r.end = t;
    r
}

fn callbacks(log: &Log) -> fmi2CallbackFunctions {
    type Fixed = unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        fmi2String,
    );
    type Variadic = unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    );
    fmi2CallbackFunctions {
        logger: Some(unsafe { std::mem::transmute::<Fixed, Variadic>(logger as Fixed) }),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut _,
    }
}

/// The case through FMI 2.0, with or without restore-and-retry.
pub fn run_fmi2(retry: Retry) -> Report {
    let log: Log = Mutex::new(Vec::new());
    let cb = callbacks(&log);
    let token = CString::new(Table::get().token()).unwrap();
    unsafe {
        let c = fmi2Instantiate(
            c"kang".as_ptr(),
            fmi2CoSimulation,
            token.as_ptr(),
            null(),
            &cb,
            fmi2False,
            fmi2False,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        let (reals, ints) = parameters(20.0);
        for (n, x) in reals {
            assert_eq!(fmi2SetReal(c, &vr(n), 1, &x), fmi2OK, "{n}");
        }
        for (n, i) in ints {
            assert_eq!(fmi2SetInteger(c, &vr(n), 1, &(i as i32)), fmi2OK, "{n}");
        }
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK, "{:?}", log.lock());
        let state = std::cell::Cell::new(null_mut::<c_void>());
        let r = master(
            |t, h| fmi2DoStep(c, t, h, fmi2False),
            || {
                let mut s = state.get();
                assert_eq!(fmi2GetFMUstate(c, &mut s), fmi2OK);
                state.set(s);
            },
            || assert_eq!(fmi2SetFMUstate(c, state.get()), fmi2OK),
            || {
                let mut f = 0.0;
                fmi2GetReal(c, &vr("force.heave.total"), 1, &mut f);
                f
            },
            &log,
            retry,
        );
        let mut s = state.get();
        assert_eq!(fmi2FreeFMUstate(c, &mut s), fmi2OK);
        fmi2FreeInstance(c);
        r
    }
}

/// The case through FMI 3.0 with restore-and-retry.
pub fn run_fmi3(retry: Retry) -> Report {
    let log: Log = Mutex::new(Vec::new());
    let token = CString::new(Table::get().token()).unwrap();
    unsafe {
        let c = f3::fmi3InstantiateCoSimulation(
            c"kang".as_ptr(),
            token.as_ptr(),
            null(),
            false,
            false,
            false,
            false,
            null(),
            0,
            &log as *const Log as *mut c_void,
            Some(logger3),
            None,
        );
        assert!(!c.is_null());
        assert_eq!(
            f3::fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            f3::fmi3OK
        );
        let (reals, ints) = parameters(20.0);
        for (n, x) in reals {
            assert_eq!(f3::fmi3SetFloat64(c, &vr(n), 1, &x, 1), f3::fmi3OK, "{n}");
        }
        for (n, i) in ints {
            let s = if n == "mesh.body_panels" {
                f3::fmi3SetInt32(c, &vr(n), 1, &(i as i32), 1)
            } else {
                f3::fmi3SetInt64(c, &vr(n), 1, &i, 1)
            };
            assert_eq!(s, f3::fmi3OK, "{n}");
        }
        assert_eq!(f3::fmi3ExitInitializationMode(c), f3::fmi3OK);
        let state = std::cell::Cell::new(null_mut::<c_void>());
        let r = master(
            |t, h| {
                let (mut a, mut b, mut e, mut last) = (false, false, false, 0.0);
                f3::fmi3DoStep(c, t, h, false, &mut a, &mut b, &mut e, &mut last)
            },
            || {
                let mut s = state.get();
                assert_eq!(f3::fmi3GetFMUState(c, &mut s), f3::fmi3OK);
                state.set(s);
            },
            || assert_eq!(f3::fmi3SetFMUState(c, state.get()), f3::fmi3OK),
            || {
                let mut f = 0.0;
                f3::fmi3GetFloat64(c, &vr("force.heave.total"), 1, &mut f, 1);
                f
            },
            &log,
            retry,
        );
        let mut s = state.get();
        assert_eq!(f3::fmi3FreeFMUState(c, &mut s), f3::fmi3OK);
        f3::fmi3FreeInstance(c);
        r
    }
}

fn main() {
    let t0 = std::time::Instant::now();
    let plain = run_fmi2(Retry::No);
    outln!(
        "FMI 2.0, no retry: stopped at t = {:.4} s after {} steps of T/20",
        plain.end,
        plain.steps
    );
    for (t, m) in &plain.failures {
        outln!("  DoStep from t = {t:.4} s returned fmi2Error: {m}");
    }
    let tail: Vec<String> = plain.history[plain.history.len().saturating_sub(6)..]
        .iter()
        .map(|(t, f)| format!("{t:.3} s: {f:.0}"))
        .collect();
    outln!(
        "  force.heave.total over the last good steps (N/m): {}",
        tail.join(", ")
    );
    for (label, r) in [
        ("FMI 2.0", run_fmi2(Retry::Halve)),
        ("FMI 3.0", run_fmi3(Retry::Halve)),
    ] {
        for (t, _) in &r.failures {
            outln!(
                "{label}: DoStep from t = {t:.4} s failed; restored the state of the last period start and halved the step"
            );
        }
        let (t, f) = r.history.last().copied().unwrap_or_default();
        outln!(
            "{label} with restore and retry: reached t = {:.4} s in {} steps, force.heave.total = {f:.3} N/m at t = {t:.4} s",
            r.end,
            r.steps
        );
    }
    outln!("wall time {:.2} s", t0.elapsed().as_secs_f64());
}
