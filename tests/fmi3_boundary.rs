//! The FMI 3.0 exports driven in process through the rlib: call sequence, NULLs, misuse, panics,
//! typed access, dependencies, states and directional derivatives, compared with the library.
#![cfg(feature = "fmi3")]

use accpot::fmi::fmi3::*;
use accpot::fmi::variables::{Binding, Table};
use accpot::{Config, Simulation};
use std::ffi::{CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

type Log = Mutex<Vec<(fmi3Status, String)>>;

unsafe extern "C" fn logger(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    _category: fmi3String,
    message: fmi3String,
) {
    let log = unsafe { &*(env as *const Log) };
    let m = unsafe { CStr::from_ptr(message) }
        .to_string_lossy()
        .into_owned();
    log.lock().unwrap().push((status, m));
}

struct Fmu {
    c: fmi3Instance,
    log: Box<Log>,
}

fn vr(name: &str) -> fmi3ValueReference {
    Table::get()
        .by_name(name)
        .unwrap_or_else(|| panic!("{name}"))
        .vr
}

fn instantiate(token: &CStr, event_mode: bool, log: &Log) -> fmi3Instance {
    unsafe {
        fmi3InstantiateCoSimulation(
            c"test".as_ptr(),
            token.as_ptr(),
            c"/nonexistent/resources/".as_ptr(),
            false,
            false,
            event_mode,
            false,
            null(),
            0,
            log as *const Log as *mut _,
            Some(logger),
            None,
        )
    }
}

fn token() -> CString {
    CString::new(Table::get().token()).unwrap()
}

impl Fmu {
    fn new() -> Fmu {
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let c = instantiate(&token(), false, &log);
        assert!(!c.is_null());
        Fmu { c, log }
    }

    fn init() -> Fmu {
        let f = Fmu::new();
        unsafe {
            assert_eq!(
                fmi3EnterInitializationMode(f.c, false, 0.0, 0.0, false, 0.0),
                fmi3OK
            );
            assert_eq!(
                fmi3ExitInitializationMode(f.c),
                fmi3OK,
                "{:?}",
                f.log.lock().unwrap()
            );
        }
        f
    }

    fn last_error(&self) -> String {
        let log = self.log.lock().unwrap();
        log.iter()
            .rev()
            .find(|m| m.0 == fmi3Error)
            .expect("an error was logged")
            .1
            .clone()
    }

    fn outputs(&self) -> Vec<u64> {
        let vrs: Vec<u32> = outputs().iter().map(|v| v.0).collect();
        let mut v = vec![0.0; vrs.len()];
        assert_eq!(
            unsafe { fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) },
            fmi3OK
        );
        v.iter().map(|x| x.to_bits()).collect()
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.c) };
    }
}

fn outputs() -> Vec<(u32, accpot::fmi::variables::OutputField)> {
    Table::get()
        .variables
        .iter()
        .filter_map(|v| match v.binding {
            Binding::Output(o) => Some((v.vr, o)),
            _ => None,
        })
        .collect()
}

fn library(sim: &Simulation) -> Vec<u64> {
    outputs()
        .iter()
        .map(|(_, o)| o.get(sim.outputs()).to_bits())
        .collect()
}

const H: f64 = 0.05;

#[test]
fn forced_heave_equals_the_library_run_bit_for_bit() {
    let f = Fmu::init();
    let mut sim = Simulation::new(Config::default()).unwrap();
    assert_eq!(f.outputs(), library(&sim));
    for k in 0..4 {
        let t = k as f64 * H;
        let (mut ev, mut term, mut early, mut last) = (true, true, true, 0.0);
        assert_eq!(
            unsafe { fmi3DoStep(f.c, t, H, true, &mut ev, &mut term, &mut early, &mut last) },
            fmi3OK
        );
        assert!(!ev && !term && !early);
        assert_eq!(last, t + H);
        sim.step_to(t + H).unwrap();
        assert_eq!(f.outputs(), library(&sim), "step {k}");
    }
    let mut t = 0.0;
    assert_eq!(unsafe { fmi3GetFloat64(f.c, &0, 1, &mut t, 1) }, fmi3OK);
    assert_eq!(t, 4.0 * H);
}

#[test]
fn instantiation_checks_the_token_and_event_mode() {
    let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
    assert!(instantiate(c"{wrong}", false, &log).is_null());
    assert!(log.lock().unwrap()[0].1.contains("instantiation token"));
    assert!(instantiate(&token(), true, &log).is_null());
    assert!(log.lock().unwrap()[1].1.contains("eventModeUsed"));
    let me = unsafe {
        fmi3InstantiateModelExchange(
            c"x".as_ptr(),
            token().as_ptr(),
            null(),
            false,
            false,
            &*log as *const Log as *mut _,
            Some(logger),
        )
    };
    assert!(me.is_null());
    assert!(log.lock().unwrap()[2].1.contains("Co-Simulation only"));
}

#[test]
fn misuse_returns_error_with_a_message() {
    let f = Fmu::new();
    unsafe {
        let (mut a, mut b, mut c, mut d) = (false, false, false, 0.0);
        assert_eq!(
            fmi3DoStep(f.c, 0.0, H, true, &mut a, &mut b, &mut c, &mut d),
            fmi3Error
        );
        assert!(f.last_error().contains("not allowed in Instantiated"));
        assert_eq!(
            fmi3EnterInitializationMode(f.c, false, 0.0, 0.0, false, 0.0),
            fmi3OK
        );
        // nValues must match nValueReferences.
        let mut x = [0.0; 2];
        assert_eq!(
            fmi3GetFloat64(f.c, &vr("section.radius"), 1, x.as_mut_ptr(), 2),
            fmi3Error
        );
        assert!(f.last_error().contains("nValues"));
        // Types: enumerations through Int64, integers through Int32, nothing through Float32.
        let mut e = 0i64;
        assert_eq!(
            fmi3GetInt64(f.c, &vr("section.shape"), 1, &mut e, 1),
            fmi3OK
        );
        assert_eq!(e, 1);
        let mut n = 0i32;
        assert_eq!(
            fmi3GetInt32(f.c, &vr("mesh.body_panels"), 1, &mut n, 1),
            fmi3OK
        );
        assert_eq!(n as usize, Config::default().mesh.body_panels);
        assert_eq!(
            fmi3GetInt32(f.c, &vr("section.shape"), 1, &mut n, 1),
            fmi3Error
        );
        let mut f32v = 0f32;
        assert_eq!(
            fmi3GetFloat32(f.c, &vr("section.radius"), 1, &mut f32v, 1),
            fmi3Error
        );
        assert_eq!(fmi3GetFloat32(f.c, null(), 0, null_mut(), 0), fmi3OK);
        assert_eq!(
            fmi3SetFloat64(f.c, &vr("section.radius"), 1, &-2.0, 1),
            fmi3OK
        );
        assert_eq!(fmi3ExitInitializationMode(f.c), fmi3Error);
        assert!(f.last_error().contains("section.radius"));
        assert_eq!(fmi3EnterEventMode(f.c), fmi3Error);
        assert_eq!(fmi3EnterStepMode(f.c), fmi3Error);
        assert_eq!(fmi3GetClock(f.c, null(), 0, null_mut()), fmi3Error);
        assert_eq!(
            fmi3DoStep(null_mut(), 0.0, H, true, &mut a, &mut b, &mut c, &mut d),
            fmi3Error
        );
        assert_eq!(CStr::from_ptr(fmi3GetVersion()).to_str().unwrap(), "3.0");
    }
}

#[test]
fn a_panic_is_caught_and_reported() {
    let f = Fmu::init();
    unsafe {
        test_panic_on_next_step(f.c);
        assert_eq!(
            fmi3DoStep(
                f.c,
                0.0,
                H,
                true,
                null_mut(),
                null_mut(),
                null_mut(),
                null_mut()
            ),
            fmi3Error
        );
        assert!(f.last_error().contains("panic caught"));
        assert_eq!(fmi3Reset(f.c), fmi3OK);
    }
}

#[test]
fn variable_dependencies_match_the_model_structure() {
    let f = Fmu::init();
    unsafe {
        let total = vr("force.heave.total");
        let mut n = 0;
        assert_eq!(
            fmi3GetNumberOfVariableDependencies(f.c, total, &mut n),
            fmi3OK
        );
        assert!(n >= 3);
        let (mut e1, mut ind, mut e2, mut kinds) = (vec![9; n], vec![0; n], vec![9; n], vec![0; n]);
        assert_eq!(
            fmi3GetVariableDependencies(
                f.c,
                total,
                e1.as_mut_ptr(),
                ind.as_mut_ptr(),
                e2.as_mut_ptr(),
                kinds.as_mut_ptr(),
                n
            ),
            fmi3OK
        );
        for d in [
            "input.sway.acceleration",
            "input.heave.acceleration",
            "input.roll.acceleration",
        ] {
            assert!(ind.contains(&vr(d)), "{d}");
        }
        assert!(kinds.iter().all(|k| *k == fmi3Dependent));
        assert_eq!(
            fmi3GetNumberOfVariableDependencies(f.c, vr("wave.1.elevation"), &mut n),
            fmi3OK
        );
        assert_eq!(n, 0);
    }
}

#[test]
fn serialized_state_restores_into_another_instance() {
    let a = Fmu::init();
    unsafe {
        let s = |f: &Fmu, t: f64| {
            assert_eq!(
                fmi3DoStep(
                    f.c,
                    t,
                    H,
                    false,
                    null_mut(),
                    null_mut(),
                    null_mut(),
                    null_mut()
                ),
                fmi3OK
            )
        };
        s(&a, 0.0);
        let mut st: fmi3FMUState = null_mut();
        assert_eq!(fmi3GetFMUState(a.c, &mut st), fmi3OK);
        let mut n = 0;
        assert_eq!(fmi3SerializedFMUStateSize(a.c, st, &mut n), fmi3OK);
        let mut blob = vec![0u8; n];
        assert_eq!(fmi3SerializeFMUState(a.c, st, blob.as_mut_ptr(), n), fmi3OK);
        assert_eq!(
            fmi3SerializeFMUState(a.c, st, blob.as_mut_ptr(), n - 1),
            fmi3Error
        );
        s(&a, H);
        let reference = a.outputs();
        let b = Fmu::new();
        let mut st2: fmi3FMUState = null_mut();
        assert_eq!(
            fmi3DeserializeFMUState(b.c, blob.as_ptr(), n, &mut st2),
            fmi3OK
        );
        assert_eq!(fmi3SetFMUState(b.c, st2), fmi3OK);
        s(&b, H);
        assert_eq!(b.outputs(), reference);
        blob[n - 1] ^= 1;
        let mut st3: fmi3FMUState = null_mut();
        assert_eq!(
            fmi3DeserializeFMUState(b.c, blob.as_ptr(), n, &mut st3),
            fmi3Error
        );
        assert!(b.last_error().contains("checksum"));
        assert_eq!(fmi3FreeFMUState(a.c, &mut st), fmi3OK);
        assert_eq!(fmi3FreeFMUState(b.c, &mut st2), fmi3OK);
    }
}

#[test]
fn directional_derivative_checks_sizes() {
    let f = Fmu::init();
    let (u, k) = (vr("force.heave.total"), vr("input.heave.acceleration"));
    let mut d = [7.0; 2];
    unsafe {
        // Heave is harmonic by default: no direct dependence on the acceleration input.
        assert_eq!(
            fmi3GetDirectionalDerivative(f.c, &u, 1, &k, 1, &1.0, 1, d.as_mut_ptr(), 1),
            fmi3OK
        );
        assert_eq!(d[0], 0.0);
        assert_eq!(
            fmi3GetDirectionalDerivative(f.c, &u, 1, &k, 1, &1.0, 1, d.as_mut_ptr(), 2),
            fmi3Error
        );
        assert!(f.last_error().contains("nSensitivity"));
    }
}
