//! Numerical faults through the FMI boundary: each is detected, stops the step with an error and
//! a message saying what happened and what to change, and leaves the instance at its last good
//! state, from which a saved FMU state restores and the run goes on.
//!
//! - a `solver.step` that does not resolve the waves (fewer than 5 steps per period), or, on a
//!   grid of more than 1000 free-surface nodes, above the explicit stability limit: refused at
//!   initialization; a communication step far too large cannot blow up (internal steps are at
//!   most `solver.step`);
//! - Kang's formulation with 45 degrees of roll on the paper's grid at 20 steps per period: the
//!   free-surface stepping goes unstable; restoring the state of the last period start and
//!   halving the communication step completes the run (FMI 2.0 and 3.0), bit for bit as an
//!   uninterrupted run on the same step schedule (`examples/restore_retry.rs` is the master);
//! - a body forced out of the water: stopped at the step where it leaves; a smaller step does
//!   not cure it, and the message says to reduce the motion.
#![cfg(all(feature = "fmi2", feature = "fmi3"))]

#[allow(dead_code)]
#[path = "../examples/restore_retry.rs"]
mod restore_retry;

use accpot::fmi::fmi2::*;
use accpot::fmi::instance::{Instance, Mode};
use accpot::fmi::variables::Table;
use restore_retry::{Retry, run_fmi2, run_fmi3};
use std::f64::consts::PI;
use std::ffi::{CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

type Log = Mutex<Vec<(fmi2Status, String)>>;

unsafe extern "C" fn logger(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    status: fmi2Status,
    _category: fmi2String,
    _format: fmi2String,
    text: fmi2String,
) {
    let log = unsafe { &*(env as *const Log) };
    let m = unsafe { CStr::from_ptr(text) }
        .to_string_lossy()
        .into_owned();
    log.lock().unwrap().push((status, m));
}

fn vr(name: &str) -> u32 {
    Table::get().by_name(name).unwrap().vr
}

struct Fmu {
    c: fmi2Component,
    log: Box<Log>,
}

impl Fmu {
    /// An instance in initialization mode with the tiny mesh and the given parameters set.
    fn new(reals: &[(&str, f64)]) -> Fmu {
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
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let cb = fmi2CallbackFunctions {
            logger: Some(unsafe { std::mem::transmute::<Fixed, Variadic>(logger as Fixed) }),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: &*log as *const Log as *mut _,
        };
        let token = CString::new(Table::get().token()).unwrap();
        let c = unsafe {
            fmi2Instantiate(
                c"faults".as_ptr(),
                fmi2CoSimulation,
                token.as_ptr(),
                null(),
                &cb,
                fmi2False,
                fmi2False,
            )
        };
        assert!(!c.is_null());
        let f = Fmu { c, log };
        unsafe {
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
            assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
            assert_eq!(fmi2SetInteger(c, &vr("mesh.body_panels"), 1, &16), fmi2OK);
            let tiny = [
                ("mesh.fs_nodes_per_wavelength", 8.0),
                ("mesh.fs_wavelengths", 0.5),
                ("mesh.beach_wavelengths", 0.5),
                ("mesh.fs_refinement", 1.0),
                ("probe.1.y", 12.0),
                ("probe.2.y", 15.0),
                ("probe.3.y", 20.0),
                ("probe.4.y", 25.0),
            ];
            for (n, x) in tiny.iter().chain(reals) {
                assert_eq!(fmi2SetReal(c, &vr(n), 1, x), fmi2OK, "{n}");
            }
        }
        f
    }

    fn last_error(&self) -> String {
        let l = self.log.lock().unwrap();
        let (s, m) = l.last().cloned().expect("a message");
        assert_eq!(s, fmi2Error, "{m}");
        m
    }

    fn mode(&self) -> Mode {
        unsafe { &*(self.c as *const Instance) }.mode()
    }

    fn heave_force(&self) -> f64 {
        let mut f = f64::NAN;
        assert_eq!(
            unsafe { fmi2GetReal(self.c, &vr("force.heave.total"), 1, &mut f) },
            fmi2OK
        );
        f
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

#[test]
fn a_time_step_far_too_large_is_refused_at_initialization() {
    // Fewer than 5 steps per period of the waves the grid is sized for (T = 3.93 s here).
    let f = Fmu::new(&[("solver.step", 10.0)]);
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, fmi2Error);
    let m = f.last_error();
    assert!(
        m.contains("solver.step")
            && m.contains("at least 5 steps")
            && m.contains("at most 0.7854 s"),
        "{m}"
    );
    assert_eq!(f.mode(), Mode::Error);
    // On a grid of more than 1000 nodes the step is explicit: above its stability limit it is
    // refused, naming the limit.
    let f = Fmu::new(&[
        ("mesh.fs_nodes_per_wavelength", 200.0),
        ("mesh.fs_wavelengths", 4.0),
        ("mesh.beach_wavelengths", 2.0),
        ("solver.step", 0.5),
    ]);
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, fmi2Error);
    let m = f.last_error();
    assert!(
        m.contains("solver.step") && m.contains("stable only for steps up to"),
        "{m}"
    );
    // A communication step far larger than solver.step is sub-stepped and cannot blow up.
    let f = Fmu::new(&[]);
    unsafe {
        assert_eq!(fmi2ExitInitializationMode(f.c), fmi2OK);
        assert_eq!(fmi2DoStep(f.c, 0.0, 5.0, fmi2False), fmi2OK);
    }
    assert!(f.heave_force().is_finite());
}

#[test]
fn a_body_forced_out_of_the_water_is_stopped_where_it_leaves() {
    // Heave 15 m at 0.5 rad/s without a ramp: the circle (R = 10 m) leaves the water at
    // x = 15 sin(0.5 t) = 10, t = 1.459 s.
    let params = [
        ("motion.heave.amplitude", 15.0),
        ("motion.heave.frequency", 0.5),
        ("motion.ramp_time", 0.0),
        // The longer waves of 0.5 rad/s put the first free-surface nodes farther out.
        ("probe.1.y", 50.0),
        ("probe.2.y", 80.0),
        ("probe.3.y", 120.0),
        ("probe.4.y", 150.0),
    ];
    let t_out = (10.0f64 / 15.0).asin() / 0.5;
    let run = |h: f64| {
        let f = Fmu::new(&params);
        let mut state: fmi2FMUstate = null_mut();
        unsafe {
            assert_eq!(
                fmi2ExitInitializationMode(f.c),
                fmi2OK,
                "{:?}",
                f.log.lock().unwrap()
            );
            assert_eq!(fmi2GetFMUstate(f.c, &mut state), fmi2OK);
        }
        let mut t = 0.0;
        while unsafe { fmi2DoStep(f.c, t, h, fmi2False) } == fmi2OK {
            t += h;
            assert!(t < 3.0, "never left the water");
        }
        let m = f.last_error();
        // Stopped in the step in which the body leaves the water, not later.
        assert!(
            t <= t_out && t + h >= t_out - 1e-9,
            "h = {h}: stopped in the step from {t} s, leaves at {t_out} s: {m}"
        );
        assert!(
            m.contains("out of the water") && m.contains("reduce the motion amplitude"),
            "{m}"
        );
        // Error mode: the outputs of the last good step stay readable, stepping is refused, a
        // saved state restores.
        assert_eq!(f.mode(), Mode::Error);
        assert!(f.heave_force().is_finite());
        unsafe {
            assert_eq!(fmi2DoStep(f.c, t, h, fmi2False), fmi2Error);
            assert!(f.last_error().contains("not allowed in Error"));
            assert_eq!(fmi2SetFMUstate(f.c, state), fmi2OK);
            assert_eq!(f.mode(), Mode::StepMode);
            assert_eq!(fmi2DoStep(f.c, 0.0, h, fmi2False), fmi2OK);
            assert_eq!(fmi2FreeFMUstate(f.c, &mut state), fmi2OK);
        }
        t
    };
    // A smaller step does not cure it: the body leaves at the same time.
    let a = run(0.1);
    let b = run(0.025);
    println!(
        "out of the water at {t_out:.4} s: stopped in the step from {a:.3} s (h = 0.1) and {b:.3} s (h = 0.025)"
    );
}

#[test]
fn kang_with_large_roll_blows_up_and_restore_and_retry_completes() {
    let period = 2.0 * PI / 1.6;
    let t_end = 6.0 * period;
    // Without retry: the step fails, with what happened and what to change.
    let plain = run_fmi2(Retry::No);
    assert_eq!(plain.failures.len(), 1, "{:?}", plain.failures);
    let (t_fail, m) = &plain.failures[0];
    assert!(*t_fail < t_end - 1.0, "{t_fail}");
    assert!(
        m.starts_with("fmi2DoStep: ")
            && (m.contains("node-to-node oscillation") || m.contains("does not converge"))
            && m.contains("reduce solver.step")
            && m.contains("SetFMUstate")
            && m.contains("smaller communication step"),
        "{m}"
    );
    // With retry: back to the last period start, half the step, and the run completes.
    let retried = run_fmi2(Retry::Halve);
    assert_eq!(retried.failures.len(), 1, "{:?}", retried.failures);
    assert!((retried.end - t_end).abs() < 1e-9, "{}", retried.end);
    // Restore is exact: the retried run equals an uninterrupted run that halves its step at the
    // same checkpoint, bit for bit.
    let checkpoint = (t_fail / period).floor() * period;
    let schedule = run_fmi2(Retry::HalveAt(checkpoint));
    assert!(schedule.failures.is_empty(), "{:?}", schedule.failures);
    let bits = |r: &restore_retry::Report| -> Vec<(u64, u64)> {
        r.history
            .iter()
            .map(|(t, f)| (t.to_bits(), f.to_bits()))
            .collect()
    };
    assert_eq!(bits(&retried), bits(&schedule));
    assert!(retried.history.iter().all(|(_, f)| f.is_finite()));
    // The same through FMI 3.0.
    let retried3 = run_fmi3(Retry::Halve);
    assert_eq!(retried3.failures.len(), 1, "{:?}", retried3.failures);
    assert!(retried3.failures[0].1.starts_with("fmi3DoStep: "));
    assert_eq!(bits(&retried3), bits(&retried));
    // How soon the blow-up is caught: the steps between the heave force of the failing run
    // leaving the stable run's by more than 0.1 % and the failure.
    let off: Vec<f64> = plain
        .history
        .iter()
        .map(|(t, f)| {
            let g = schedule
                .history
                .iter()
                .find(|(u, _)| (u - t).abs() < 1e-9)
                .map(|p| p.1)
                .unwrap();
            (f - g).abs() / g.abs()
        })
        .collect();
    // (The free-surface iteration may stop converging before the force is off by 0.1 %.)
    let onset = off.iter().position(|&d| d > 1e-3).unwrap_or(off.len());
    let steps_to_detection = off.len() - onset;
    println!(
        "kang with roll: DoStep from t = {t_fail:.4} s failed, {steps_to_detection} steps after the heave force left the stable run's by 0.1 %; \
         last good step off by {:.2} %; retried from t = {checkpoint:.4} s at h = T/40, completed {} steps to t = {:.4} s",
        100.0 * off.last().unwrap(),
        retried.steps,
        retried.end
    );
    assert!(steps_to_detection <= 4, "{off:?}");
}
