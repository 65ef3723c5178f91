//! Every FMI 3.0 function of the life cycle called in every mode: `fmi3OK` exactly where the
//! standard's state machine (Co-Simulation without event mode) allows it, `fmi3Error` with a
//! logged message naming the function everywhere else.
#![cfg(feature = "fmi3")]

use accpot::fmi::fmi3::*;
use accpot::fmi::variables::Table;
use std::ffi::{CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

type Log = Mutex<Vec<String>>;

unsafe extern "C" fn logger(
    env: fmi3InstanceEnvironment,
    _s: fmi3Status,
    _c: fmi3String,
    m: fmi3String,
) {
    let log = unsafe { &*(env as *const Log) };
    log.lock()
        .unwrap()
        .push(unsafe { CStr::from_ptr(m) }.to_string_lossy().into_owned());
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Instantiated,
    Initialization,
    Step,
    Terminated,
    Error,
}

const MODES: [Mode; 5] = [
    Mode::Instantiated,
    Mode::Initialization,
    Mode::Step,
    Mode::Terminated,
    Mode::Error,
];

fn vr(name: &str) -> fmi3ValueReference {
    Table::get().by_name(name).unwrap().vr
}

fn instance_in(mode: Mode, log: &Log) -> fmi3Instance {
    let token = CString::new(Table::get().token()).unwrap();
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            c"sm".as_ptr(),
            token.as_ptr(),
            null(),
            false,
            false,
            false,
            false,
            null(),
            0,
            log as *const Log as *mut _,
            Some(logger),
            None,
        )
    };
    assert!(!c.is_null());
    unsafe {
        assert_eq!(fmi3SetInt32(c, &vr("mesh.body_panels"), 1, &40, 1), fmi3OK);
        assert_eq!(
            fmi3SetFloat64(c, &vr("mesh.fs_nodes_per_wavelength"), 1, &10.0, 1),
            fmi3OK
        );
        if mode == Mode::Instantiated {
            return c;
        }
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            fmi3OK
        );
        match mode {
            Mode::Initialization => return c,
            Mode::Error => {
                assert_eq!(
                    fmi3SetFloat64(c, &vr("section.radius"), 1, &-1.0, 1),
                    fmi3OK
                );
                assert_eq!(fmi3ExitInitializationMode(c), fmi3Error);
                return c;
            }
            _ => {}
        }
        assert_eq!(fmi3ExitInitializationMode(c), fmi3OK);
        if mode == Mode::Terminated {
            assert_eq!(fmi3Terminate(c), fmi3OK);
        }
    }
    c
}

type CallFn = fn(fmi3Instance) -> fmi3Status;

fn calls() -> Vec<(&'static str, CallFn, &'static [Mode])> {
    use Mode::*;
    vec![
        (
            "fmi3EnterInitializationMode",
            |c| unsafe { fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0) },
            &[Instantiated],
        ),
        (
            "fmi3ExitInitializationMode",
            |c| unsafe { fmi3ExitInitializationMode(c) },
            &[Initialization],
        ),
        (
            "fmi3DoStep",
            |c| unsafe {
                fmi3DoStep(
                    c,
                    0.0,
                    0.05,
                    true,
                    null_mut(),
                    null_mut(),
                    null_mut(),
                    null_mut(),
                )
            },
            &[Step],
        ),
        ("fmi3Terminate", |c| unsafe { fmi3Terminate(c) }, &[Step]),
        (
            "fmi3Reset",
            |c| unsafe { fmi3Reset(c) },
            &[Instantiated, Initialization, Step, Terminated, Error],
        ),
        (
            "fmi3GetFloat64",
            |c| unsafe { fmi3GetFloat64(c, &vr("section.radius"), 1, &mut 0.0, 1) },
            &[Initialization, Step, Terminated, Error],
        ),
        (
            "fmi3SetFloat64",
            |c| unsafe { fmi3SetFloat64(c, &vr("section.radius"), 1, &9.0, 1) },
            &[Instantiated, Initialization],
        ),
        (
            "fmi3SetFloat64",
            |c| unsafe { fmi3SetFloat64(c, &vr("input.heave.velocity"), 1, &0.5, 1) },
            &[Instantiated, Initialization, Step],
        ),
        (
            "fmi3GetFMUState",
            |c| unsafe {
                let mut s = null_mut();
                let r = fmi3GetFMUState(c, &mut s);
                fmi3FreeFMUState(c, &mut s);
                r
            },
            &[Instantiated, Initialization, Step, Terminated],
        ),
        (
            "fmi3GetDirectionalDerivative",
            |c| unsafe {
                fmi3GetDirectionalDerivative(
                    c,
                    &vr("force.heave.total"),
                    1,
                    &vr("input.heave.acceleration"),
                    1,
                    &1.0,
                    1,
                    &mut 0.0,
                    1,
                )
            },
            &[Initialization, Step],
        ),
        (
            "fmi3GetNumberOfVariableDependencies",
            |c| unsafe { fmi3GetNumberOfVariableDependencies(c, vr("force.heave.total"), &mut 0) },
            &[Instantiated, Initialization, Step, Terminated],
        ),
        (
            "fmi3EnterEventMode",
            |c| unsafe { fmi3EnterEventMode(c) },
            &[],
        ),
        (
            "fmi3EnterStepMode",
            |c| unsafe { fmi3EnterStepMode(c) },
            &[],
        ),
        (
            "fmi3EnterConfigurationMode",
            |c| unsafe { fmi3EnterConfigurationMode(c) },
            &[],
        ),
        (
            "fmi3UpdateDiscreteStates",
            |c| unsafe {
                fmi3UpdateDiscreteStates(
                    c,
                    null_mut(),
                    null_mut(),
                    null_mut(),
                    null_mut(),
                    null_mut(),
                    null_mut(),
                )
            },
            &[],
        ),
    ]
}

#[test]
fn every_call_in_every_mode() {
    let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
    let mut failures = Vec::new();
    for (name, call, allowed) in calls() {
        for mode in MODES {
            let c = instance_in(mode, &log);
            log.lock().unwrap().clear();
            let status = call(c);
            let expected = if allowed.contains(&mode) {
                fmi3OK
            } else {
                fmi3Error
            };
            if status != expected {
                failures.push(format!("{name} in {mode:?}: {status}, expected {expected}"));
            } else if status == fmi3Error && !log.lock().unwrap().iter().any(|m| m.contains(name)) {
                failures.push(format!(
                    "{name} in {mode:?}: no message naming the function"
                ));
            }
            unsafe { fmi3FreeInstance(c) };
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
