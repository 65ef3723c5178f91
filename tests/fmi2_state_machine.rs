//! Every FMI 2.0 function of the life cycle called in every mode: `fmi2OK` exactly where the
//! standard's state machine allows the call, `fmi2Error` with a logged message everywhere else.
#![cfg(feature = "fmi2")]

use accpot::fmi::fmi2::*;
use accpot::fmi::variables::Table;
use std::ffi::{CStr, CString};
use std::ptr::null_mut;
use std::sync::Mutex;

type Log = Mutex<Vec<String>>;

// Called by the FMU with the format "%s" and one string argument (see fmi2_boundary.rs).
unsafe extern "C" fn logger(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    _status: fmi2Status,
    _category: fmi2String,
    _format: fmi2String,
    text: fmi2String,
) {
    let log = unsafe { &*(env as *const Log) };
    log.lock().unwrap().push(
        unsafe { CStr::from_ptr(text) }
            .to_string_lossy()
            .into_owned(),
    );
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

fn vr(name: &str) -> fmi2ValueReference {
    Table::get().by_name(name).unwrap().vr
}

/// A coarse mesh keeps the many initializations of this test quick.
fn coarse(c: fmi2Component) {
    unsafe {
        assert_eq!(fmi2SetInteger(c, &vr("mesh.body_panels"), 1, &40), fmi2OK);
        assert_eq!(
            fmi2SetReal(c, &vr("mesh.fs_nodes_per_wavelength"), 1, &10.0),
            fmi2OK
        );
    }
}

/// A new instance brought into `mode`.
fn instance_in(mode: Mode, cb: &fmi2CallbackFunctions) -> fmi2Component {
    let token = CString::new(Table::get().token()).unwrap();
    let c = unsafe {
        fmi2Instantiate(
            c"sm".as_ptr(),
            fmi2CoSimulation,
            token.as_ptr(),
            std::ptr::null(),
            cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    unsafe {
        coarse(c);
        if mode == Mode::Instantiated {
            return c;
        }
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        match mode {
            Mode::Initialization => return c,
            Mode::Error => {
                assert_eq!(fmi2SetReal(c, &vr("section.radius"), 1, &-1.0), fmi2OK);
                assert_eq!(fmi2ExitInitializationMode(c), fmi2Error);
                return c;
            }
            _ => {}
        }
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        if mode == Mode::Terminated {
            assert_eq!(fmi2Terminate(c), fmi2OK);
        }
    }
    c
}

type Call = fn(fmi2Component) -> fmi2Status;

fn calls() -> Vec<(&'static str, Call, &'static [Mode])> {
    use Mode::*;
    vec![
        (
            "fmi2SetupExperiment",
            |c| unsafe { fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) },
            &[Instantiated],
        ),
        (
            "fmi2EnterInitializationMode",
            |c| unsafe { fmi2EnterInitializationMode(c) },
            &[Instantiated],
        ),
        (
            "fmi2ExitInitializationMode",
            |c| unsafe { fmi2ExitInitializationMode(c) },
            &[Initialization],
        ),
        (
            "fmi2DoStep",
            |c| unsafe { fmi2DoStep(c, 0.0, 0.05, 1) },
            &[Step],
        ),
        ("fmi2Terminate", |c| unsafe { fmi2Terminate(c) }, &[Step]),
        (
            "fmi2Reset",
            |c| unsafe { fmi2Reset(c) },
            &[Instantiated, Initialization, Step, Terminated, Error],
        ),
        (
            "fmi2GetReal(parameter)",
            |c| unsafe {
                let mut x = 0.0;
                fmi2GetReal(c, &vr("section.radius"), 1, &mut x)
            },
            &[Initialization, Step, Terminated, Error],
        ),
        (
            "fmi2GetReal(output)",
            |c| unsafe {
                let mut x = 0.0;
                fmi2GetReal(c, &vr("force.heave.total"), 1, &mut x)
            },
            &[Initialization, Step, Terminated],
        ),
        (
            "fmi2SetReal(parameter)",
            |c| unsafe { fmi2SetReal(c, &vr("section.radius"), 1, &9.0) },
            &[Instantiated, Initialization],
        ),
        (
            "fmi2SetReal(input)",
            |c| unsafe { fmi2SetReal(c, &vr("input.heave.velocity"), 1, &0.5) },
            &[Instantiated, Initialization, Step],
        ),
        (
            "fmi2GetFMUstate",
            |c| unsafe {
                let mut s = null_mut();
                let r = fmi2GetFMUstate(c, &mut s);
                fmi2FreeFMUstate(c, &mut s);
                r
            },
            &[Instantiated, Initialization, Step, Terminated],
        ),
        (
            "fmi2GetDirectionalDerivative",
            |c| unsafe {
                let mut d = 0.0;
                fmi2GetDirectionalDerivative(
                    c,
                    &vr("force.heave.total"),
                    1,
                    &vr("input.heave.acceleration"),
                    1,
                    &1.0,
                    &mut d,
                )
            },
            &[Initialization, Step],
        ),
        (
            "fmi2GetRealStatus",
            |c| unsafe {
                let mut t = 0.0;
                fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &mut t)
            },
            &[Step, Terminated, Error],
        ),
        (
            "fmi2SetDebugLogging",
            |c| unsafe { fmi2SetDebugLogging(c, 1, 0, std::ptr::null()) },
            &[Instantiated, Initialization, Step, Terminated, Error],
        ),
        ("fmi2SetTime", |c| unsafe { fmi2SetTime(c, 0.0) }, &[]),
        ("fmi2CancelStep", |c| unsafe { fmi2CancelStep(c) }, &[]),
    ]
}

#[test]
fn every_call_in_every_mode() {
    let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
    let cb = fmi2CallbackFunctions {
        logger: Some(unsafe {
            std::mem::transmute::<
                unsafe extern "C" fn(
                    fmi2ComponentEnvironment,
                    fmi2String,
                    fmi2Status,
                    fmi2String,
                    fmi2String,
                    fmi2String,
                ),
                unsafe extern "C" fn(
                    fmi2ComponentEnvironment,
                    fmi2String,
                    fmi2Status,
                    fmi2String,
                    fmi2String,
                    ...
                ),
            >(logger)
        }),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: &*log as *const Log as *mut _,
    };
    let mut failures = Vec::new();
    for (name, call, allowed) in calls() {
        for mode in MODES {
            let c = instance_in(mode, &cb);
            log.lock().unwrap().clear();
            let status = call(c);
            let expected = if allowed.contains(&mode) {
                fmi2OK
            } else {
                fmi2Error
            };
            if status != expected {
                failures.push(format!("{name} in {mode:?}: {status}, expected {expected}"));
            } else if status == fmi2Error {
                let logged = log.lock().unwrap().clone();
                if !logged
                    .iter()
                    .any(|m| m.contains(name.split('(').next().unwrap()))
                {
                    failures.push(format!(
                        "{name} in {mode:?}: no message naming the function: {logged:?}"
                    ));
                }
            }
            unsafe { fmi2FreeInstance(c) };
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
