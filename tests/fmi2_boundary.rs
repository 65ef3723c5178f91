//! The FMI 2.0 exports driven in process through the rlib: call sequence, NULLs, misuse, panics,
//! states, directional derivatives and threads. Results are compared with the library run of the
//! same configuration, so the checks hold whatever the solver computes.
#![cfg(feature = "fmi2")]

use accpot::fmi::fmi2::*;
use accpot::fmi::variables::Table;
use accpot::{Config, MotionMode, Simulation};
use std::ffi::{CStr, CString, c_char};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

/// Messages collected by the logger, one collector per instance.
type Log = Mutex<Vec<(fmi2Status, String)>>;

// The FMI 2 logger is C-variadic; the FMU always calls it with the format "%s" and one string
// argument, so a callee with those two fixed arguments reads the same registers on x86_64 and
// aarch64 (what ctypes-based masters such as fmpy rely on as well).
unsafe extern "C" fn logger(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    status: fmi2Status,
    _category: fmi2String,
    format: fmi2String,
    text: fmi2String,
) {
    let log = unsafe { &*(env as *const Log) };
    assert_eq!(unsafe { CStr::from_ptr(format) }.to_str().unwrap(), "%s");
    let m = unsafe { CStr::from_ptr(text) }
        .to_string_lossy()
        .into_owned();
    log.lock().unwrap().push((status, m));
}

struct Fmu {
    c: fmi2Component,
    log: Box<Log>,
    _callbacks: Box<fmi2CallbackFunctions>,
}

// SAFETY (test): an instance is used by one thread at a time.
unsafe impl Send for Fmu {}

fn callbacks(log: &Log) -> Box<fmi2CallbackFunctions> {
    Box::new(fmi2CallbackFunctions {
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
        componentEnvironment: log as *const Log as *mut _,
    })
}

fn token() -> CString {
    CString::new(Table::get().token()).unwrap()
}

fn vr(name: &str) -> fmi2ValueReference {
    Table::get()
        .by_name(name)
        .unwrap_or_else(|| panic!("{name}"))
        .vr
}

impl Fmu {
    fn with_guid(guid: &CStr) -> (fmi2Component, Box<Log>, Box<fmi2CallbackFunctions>) {
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let cb = callbacks(&log);
        let c = unsafe {
            fmi2Instantiate(
                c"test".as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                c"file:///nonexistent/resources".as_ptr(),
                &*cb,
                fmi2False,
                fmi2False,
            )
        };
        (c, log, cb)
    }

    fn new() -> Fmu {
        let (c, log, cb) = Fmu::with_guid(&token());
        assert!(!c.is_null());
        Fmu {
            c,
            log,
            _callbacks: cb,
        }
    }

    fn init(params: &[(&str, f64)], ints: &[(&str, i32)]) -> Fmu {
        let f = Fmu::new();
        unsafe {
            assert_eq!(
                fmi2SetupExperiment(f.c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
                fmi2OK
            );
            assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
            for (n, v) in params {
                assert_eq!(fmi2SetReal(f.c, &vr(n), 1, v), fmi2OK, "{n}");
            }
            for (n, v) in ints {
                assert_eq!(fmi2SetInteger(f.c, &vr(n), 1, v), fmi2OK, "{n}");
            }
            assert_eq!(
                fmi2ExitInitializationMode(f.c),
                fmi2OK,
                "{:?}",
                f.messages()
            );
        }
        f
    }

    fn messages(&self) -> Vec<String> {
        self.log
            .lock()
            .unwrap()
            .iter()
            .map(|m| m.1.clone())
            .collect()
    }

    fn last_error(&self) -> String {
        let log = self.log.lock().unwrap();
        let e = log
            .iter()
            .rev()
            .find(|m| m.0 == fmi2Error)
            .expect("an error was logged");
        e.1.clone()
    }

    fn outputs(&self) -> Vec<f64> {
        let vrs = output_vrs();
        let mut v = vec![0.0; vrs.len()];
        assert_eq!(
            unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) },
            fmi2OK,
            "{:?}",
            self.messages()
        );
        v
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

fn output_vrs() -> Vec<fmi2ValueReference> {
    Table::get()
        .variables
        .iter()
        .filter(|v| v.causality.name() == "output")
        .map(|v| v.vr)
        .collect()
}

fn library_outputs(sim: &Simulation) -> Vec<f64> {
    use accpot::fmi::variables::Binding;
    Table::get()
        .variables
        .iter()
        .filter_map(|v| match v.binding {
            Binding::Output(o) => Some(o.get(sim.outputs())),
            _ => None,
        })
        .collect()
}

const H: f64 = 0.05;

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn forced_heave_equals_the_library_run_bit_for_bit() {
    let f = Fmu::init(&[], &[]);
    let mut sim = Simulation::new(Config::default()).unwrap();
    assert_eq!(bits(&f.outputs()), bits(&library_outputs(&sim)));
    for k in 0..6 {
        let t = k as f64 * H;
        assert_eq!(
            unsafe { fmi2DoStep(f.c, t, H, fmi2True) },
            fmi2OK,
            "{:?}",
            f.messages()
        );
        sim.step_to(t + H).unwrap();
        assert_eq!(bits(&f.outputs()), bits(&library_outputs(&sim)), "step {k}");
    }
}

#[test]
fn a_long_communication_step_is_sub_stepped_to_its_end() {
    let f = Fmu::init(&[("solver.step", 0.02)], &[]);
    assert_eq!(unsafe { fmi2DoStep(f.c, 0.0, 0.1, fmi2True) }, fmi2OK);
    let mut t = 0.0;
    assert_eq!(
        unsafe { fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, &mut t) },
        fmi2OK
    );
    assert_eq!(t, 0.1);
    let mut c = Config::default();
    c.solver.step = 0.02;
    let mut sim = Simulation::new(c).unwrap();
    sim.step_to(0.1).unwrap();
    assert_eq!(bits(&f.outputs()), bits(&library_outputs(&sim)));
    // A master's time that jitters in the last bits (libcosim) is accepted ...
    assert_eq!(
        unsafe { fmi2DoStep(f.c, 0.1 + 1e-16, 0.1, fmi2True) },
        fmi2OK
    );
    // ... a jump in time is not.
    assert_eq!(unsafe { fmi2DoStep(f.c, 0.5, 0.1, fmi2True) }, fmi2Error);
    assert!(
        f.last_error().contains("currentCommunicationPoint"),
        "{}",
        f.last_error()
    );
}

#[test]
fn calls_out_of_order_return_error_with_a_message() {
    let f = Fmu::new();
    unsafe {
        assert_eq!(fmi2DoStep(f.c, 0.0, H, fmi2True), fmi2Error);
        assert!(
            f.last_error()
                .contains("fmi2DoStep: not allowed in Instantiated"),
            "{}",
            f.last_error()
        );
        assert_eq!(fmi2ExitInitializationMode(f.c), fmi2Error);
        assert_eq!(fmi2Terminate(f.c), fmi2Error);
        let mut x = 0.0;
        assert_eq!(
            fmi2GetReal(f.c, &vr("force.heave.total"), 1, &mut x),
            fmi2Error
        );
        assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
        assert_eq!(
            fmi2SetupExperiment(f.c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
            fmi2Error
        );
        assert_eq!(fmi2EnterInitializationMode(f.c), fmi2Error);
        assert_eq!(fmi2ExitInitializationMode(f.c), fmi2OK);
        // A fixed parameter cannot change in step mode.
        assert_eq!(fmi2SetReal(f.c, &vr("section.radius"), 1, &5.0), fmi2Error);
        assert!(f.last_error().contains("section.radius"));
        assert_eq!(fmi2Terminate(f.c), fmi2OK);
        assert_eq!(fmi2DoStep(f.c, 0.0, H, fmi2True), fmi2Error);
        assert_eq!(fmi2Reset(f.c), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
    }
}

#[test]
fn null_pointers_are_rejected() {
    unsafe {
        assert!(
            fmi2Instantiate(
                c"x".as_ptr(),
                fmi2CoSimulation,
                token().as_ptr(),
                null(),
                null(),
                0,
                0
            )
            .is_null()
        );
        let (c, log, _cb) = Fmu::with_guid(&token());
        assert!(!c.is_null());
        let mut x = [0.0; 2];
        assert_eq!(fmi2GetReal(c, null(), 2, x.as_mut_ptr()), fmi2Error);
        assert_eq!(fmi2SetReal(c, &vr("section.radius"), 1, null()), fmi2Error);
        assert_eq!(fmi2GetFMUstate(c, null_mut()), fmi2Error);
        assert_eq!(fmi2SetFMUstate(c, null_mut()), fmi2Error);
        assert_eq!(
            fmi2DeSerializeFMUstate(c, null(), 10, &mut null_mut()),
            fmi2Error
        );
        assert_eq!(
            fmi2SetString(c, &vr("section.offsets_file"), 1, &null()),
            fmi2Error
        );
        assert!(log.lock().unwrap().iter().any(|m| m.1.contains("is NULL")));
        // Zero-length arrays may be NULL.
        assert_eq!(fmi2SetReal(c, null(), 0, null()), fmi2OK);
        fmi2FreeInstance(c);
        // No instance: an error, no crash.
        assert_eq!(fmi2DoStep(null_mut(), 0.0, H, 0), fmi2Error);
        assert_eq!(fmi2GetReal(null_mut(), null(), 0, null_mut()), fmi2Error);
        fmi2FreeInstance(null_mut());
    }
}

#[test]
fn wrong_guid_and_model_exchange_are_refused_with_a_message() {
    let (c, log, _cb) = Fmu::with_guid(c"{00000000-0000-0000-0000-000000000000}");
    assert!(c.is_null());
    let m = log.lock().unwrap()[0].1.clone();
    assert!(
        m.contains("GUID mismatch") && m.contains(&Table::get().token()),
        "{m}"
    );
    let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
    let cb = callbacks(&log);
    let c = unsafe {
        fmi2Instantiate(
            c"me".as_ptr(),
            fmi2ModelExchange,
            token().as_ptr(),
            null(),
            &*cb,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert!(log.lock().unwrap()[0].1.contains("Co-Simulation only"));
}

#[test]
fn unknown_value_references_wrong_types_and_nan_inputs_are_errors() {
    let f = Fmu::init(&[], &[]);
    unsafe {
        let mut x = 0.0;
        assert_eq!(fmi2GetReal(f.c, &99_999, 1, &mut x), fmi2Error);
        assert!(f.last_error().contains("unknown value reference 99999"));
        assert_eq!(
            fmi2GetReal(f.c, &vr("mesh.body_panels"), 1, &mut x),
            fmi2Error
        );
        assert!(f.last_error().contains("not a variable of type Real"));
        assert_eq!(
            fmi2SetReal(f.c, &vr("input.heave.acceleration"), 1, &f64::NAN),
            fmi2Error
        );
        assert!(
            f.last_error().contains("input.heave.acceleration"),
            "{}",
            f.last_error()
        );
        assert_eq!(
            fmi2SetReal(f.c, &vr("input.heave.velocity"), 1, &f64::INFINITY),
            fmi2Error
        );
        assert_eq!(
            fmi2SetReal(f.c, &vr("force.heave.total"), 1, &1.0),
            fmi2Error
        );
        assert!(f.last_error().contains("cannot be set"));
        // The instance is still usable after these rejected calls.
        assert_eq!(fmi2DoStep(f.c, 0.0, H, fmi2True), fmi2OK);
    }
}

#[test]
fn invalid_parameters_fail_initialization_naming_the_parameter() {
    for (name, value, expect) in [
        ("section.radius", -1.0, "section.radius"),
        ("solver.step", -1.0, "solver.step"),
        ("fluid.density", f64::NAN, "fluid.density"),
    ] {
        let f = Fmu::new();
        unsafe {
            assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
            let s = fmi2SetReal(f.c, &vr(name), 1, &value);
            let s = if s == fmi2OK {
                fmi2ExitInitializationMode(f.c)
            } else {
                s
            };
            assert_eq!(s, fmi2Error, "{name}");
            assert!(f.last_error().contains(expect), "{}", f.last_error());
        }
    }
    let f = Fmu::new();
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
        assert_eq!(fmi2SetInteger(f.c, &vr("mesh.body_panels"), 1, &3), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), fmi2Error);
        assert!(f.last_error().contains("mesh.body_panels"));
        // After a failed initialization only reset (or free) helps.
        assert_eq!(fmi2DoStep(f.c, 0.0, H, fmi2True), fmi2Error);
        assert_eq!(fmi2Reset(f.c), fmi2OK);
        assert_eq!(fmi2SetInteger(f.c, &vr("section.shape"), 1, &9), fmi2Error);
        assert!(f.last_error().contains("section.shape"));
    }
}

#[test]
fn a_missing_offsets_file_is_reported_with_the_resolved_path() {
    let f = Fmu::new();
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
        assert_eq!(fmi2SetInteger(f.c, &vr("section.shape"), 1, &3), fmi2OK);
        assert_eq!(
            fmi2SetString(
                f.c,
                &vr("section.offsets_file"),
                1,
                &c"missing.txt".as_ptr()
            ),
            fmi2OK
        );
        let mut s: fmi2String = null();
        assert_eq!(
            fmi2GetString(f.c, &vr("section.offsets_file"), 1, &mut s),
            fmi2OK
        );
        assert_eq!(CStr::from_ptr(s).to_str().unwrap(), "missing.txt");
        assert_eq!(fmi2ExitInitializationMode(f.c), fmi2Error);
        let e = f.last_error();
        assert!(e.contains("/nonexistent/resources/missing.txt"), "{e}");
    }
}

#[test]
fn a_panic_is_caught_reported_and_the_instance_can_be_reset() {
    let f = Fmu::init(&[], &[]);
    unsafe {
        test_panic_on_next_step(f.c);
        assert_eq!(fmi2DoStep(f.c, 0.0, H, fmi2True), fmi2Error);
        assert!(
            f.last_error().contains("panic caught"),
            "{}",
            f.last_error()
        );
        assert_eq!(fmi2DoStep(f.c, 0.0, H, fmi2True), fmi2Error);
        assert!(f.last_error().contains("unusable"));
        assert_eq!(fmi2Reset(f.c), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), fmi2OK);
        assert_eq!(fmi2DoStep(f.c, 0.0, H, fmi2True), fmi2OK);
    }
}

#[test]
fn unsupported_functions_return_error_and_log() {
    let f = Fmu::init(&[], &[]);
    unsafe {
        assert_eq!(fmi2SetTime(f.c, 1.0), fmi2Error);
        assert!(f.last_error().contains("Model Exchange"));
        assert_eq!(fmi2EnterEventMode(f.c), fmi2Error);
        assert_eq!(fmi2GetDerivatives(f.c, null_mut(), 0), fmi2Error);
        assert_eq!(
            fmi2SetRealInputDerivatives(f.c, null(), 0, null(), null()),
            fmi2Error
        );
        assert_eq!(fmi2CancelStep(f.c), fmi2Error);
        let mut s = fmi2OK;
        assert_eq!(fmi2GetStatus(f.c, fmi2DoStepStatus, &mut s), fmi2Discard);
        let mut b = fmi2True;
        assert_eq!(fmi2GetBooleanStatus(f.c, fmi2Terminated, &mut b), fmi2OK);
        assert_eq!(b, fmi2False);
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str().unwrap(), "2.0");
        assert_eq!(
            CStr::from_ptr(fmi2GetTypesPlatform()).to_str().unwrap(),
            "default"
        );
    }
}

fn serialize(f: &Fmu, state: fmi2FMUstate) -> Vec<u8> {
    let mut n = 0;
    unsafe {
        assert_eq!(fmi2SerializedFMUstateSize(f.c, state, &mut n), fmi2OK);
        let mut blob = vec![0u8; n];
        assert_eq!(
            fmi2SerializeFMUstate(f.c, state, blob.as_mut_ptr() as *mut c_char, n),
            fmi2OK
        );
        blob
    }
}

#[test]
fn states_restore_bit_identically_in_the_same_and_another_instance() {
    let a = Fmu::init(&[], &[]);
    unsafe {
        assert_eq!(fmi2DoStep(a.c, 0.0, H, fmi2True), fmi2OK);
        let mut s: fmi2FMUstate = null_mut();
        assert_eq!(fmi2GetFMUstate(a.c, &mut s), fmi2OK);
        let blob = serialize(&a, s);
        assert_eq!(fmi2DoStep(a.c, H, H, fmi2False), fmi2OK);
        assert_eq!(fmi2DoStep(a.c, 2.0 * H, H, fmi2False), fmi2OK);
        let reference = a.outputs();
        // Same instance, in-memory state.
        assert_eq!(fmi2SetFMUstate(a.c, s), fmi2OK);
        assert_eq!(fmi2DoStep(a.c, H, H, fmi2False), fmi2OK);
        assert_eq!(fmi2DoStep(a.c, 2.0 * H, H, fmi2False), fmi2OK);
        assert_eq!(bits(&a.outputs()), bits(&reference));
        // Another, freshly instantiated instance, from the serialized state.
        let b = Fmu::new();
        let mut s2: fmi2FMUstate = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(b.c, blob.as_ptr() as *const c_char, blob.len(), &mut s2),
            fmi2OK,
            "{:?}",
            b.messages()
        );
        assert_eq!(fmi2SetFMUstate(b.c, s2), fmi2OK);
        assert_eq!(
            fmi2DoStep(b.c, H, H, fmi2False),
            fmi2OK,
            "{:?}",
            b.messages()
        );
        assert_eq!(fmi2DoStep(b.c, 2.0 * H, H, fmi2False), fmi2OK);
        assert_eq!(bits(&b.outputs()), bits(&reference));
        // A re-serialized restored state is the same blob.
        assert_eq!(serialize(&b, s2), blob);
        // Corrupt and truncated blobs are rejected with a message.
        let mut bad = blob.clone();
        bad[40] ^= 0x10;
        let mut s3: fmi2FMUstate = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(b.c, bad.as_ptr() as *const c_char, bad.len(), &mut s3),
            fmi2Error
        );
        assert!(
            b.last_error().contains("serialized FMU state rejected"),
            "{}",
            b.last_error()
        );
        assert_eq!(
            fmi2DeSerializeFMUstate(b.c, blob.as_ptr() as *const c_char, blob.len() / 2, &mut s3),
            fmi2Error
        );
        assert!(s3.is_null());
        assert_eq!(fmi2FreeFMUstate(a.c, &mut s), fmi2OK);
        assert!(s.is_null());
        assert_eq!(fmi2FreeFMUstate(b.c, &mut s2), fmi2OK);
    }
}

#[test]
fn directional_derivative_is_the_force_acceleration_jacobian_and_matches_differences() {
    let input = MotionMode::ALL
        .iter()
        .position(|m| *m == MotionMode::Input)
        .unwrap() as i32
        + 1;
    let f = Fmu::init(&[], &[("motion.heave.mode", input)]);
    let acc = vr("input.heave.acceleration");
    let outs = [
        vr("force.sway.total"),
        vr("force.heave.total"),
        vr("force.roll.total"),
        vr("body.heave.acceleration"),
    ];
    unsafe {
        assert_eq!(
            fmi2SetReal(f.c, &vr("input.heave.velocity"), 1, &0.1),
            fmi2OK
        );
        let mut d = [0.0; 4];
        assert_eq!(
            fmi2GetDirectionalDerivative(f.c, outs.as_ptr(), 4, &acc, 1, &1.0, d.as_mut_ptr()),
            fmi2OK,
            "{:?}",
            f.messages()
        );
        // Equal to minus the impulsive added mass the FMU outputs.
        let mut m = [0.0; 3];
        let mvr = [
            vr("impulsive_added_mass.sway_heave"),
            vr("impulsive_added_mass.heave_heave"),
            vr("impulsive_added_mass.roll_heave"),
        ];
        assert_eq!(fmi2GetReal(f.c, mvr.as_ptr(), 3, m.as_mut_ptr()), fmi2OK);
        for i in 0..3 {
            assert_eq!(d[i], -m[i]);
        }
        assert_eq!(d[3], 1.0);
        // Central differences of the outputs in the acceleration input.
        let da = 1e-3;
        let mut fp = [0.0; 4];
        let mut fm = [0.0; 4];
        assert_eq!(fmi2SetReal(f.c, &acc, 1, &da), fmi2OK);
        assert_eq!(fmi2GetReal(f.c, outs.as_ptr(), 4, fp.as_mut_ptr()), fmi2OK);
        assert_eq!(fmi2SetReal(f.c, &acc, 1, &-da), fmi2OK);
        assert_eq!(fmi2GetReal(f.c, outs.as_ptr(), 4, fm.as_mut_ptr()), fmi2OK);
        for i in 0..4 {
            let fd = (fp[i] - fm[i]) / (2.0 * da);
            assert!(
                (fd - d[i]).abs() <= 1e-6 * (1.0 + d[i].abs()),
                "{i}: {fd} vs {}",
                d[i]
            );
        }
        // Only accelerations are knowns with a derivative.
        let v = vr("input.heave.velocity");
        assert_eq!(
            fmi2GetDirectionalDerivative(f.c, outs.as_ptr(), 1, &v, 1, &1.0, d.as_mut_ptr()),
            fmi2Error
        );
        assert!(f.last_error().contains("input.<dof>.acceleration only"));
    }
}

fn run_instance(radius: f64, steps: usize) -> Vec<u64> {
    // A coarse mesh (48 panels, 12 free-surface nodes a wavelength), so that the threads
    // checks can repeat often.
    let f = Fmu::init(
        &[
            ("section.radius", radius),
            ("mesh.fs_nodes_per_wavelength", 12.0),
        ],
        &[("mesh.body_panels", 48)],
    );
    for k in 0..steps {
        assert_eq!(
            unsafe { fmi2DoStep(f.c, k as f64 * H, H, fmi2True) },
            fmi2OK
        );
    }
    bits(&f.outputs())
}

/// Threads of the concurrency checks (as many instances as a master's worker pool may run).
const THREADS: usize = 16;

#[test]
fn instances_in_threads_equal_sequential_runs() {
    let radii: Vec<f64> = (0..THREADS).map(|k| 8.0 + 0.25 * k as f64).collect();
    let sequential: Vec<_> = radii.iter().map(|&r| run_instance(r, 3)).collect();
    // Repeated, so that different interleavings of the 16 threads are met.
    for _ in 0..20 {
        let threads: Vec<_> = radii
            .iter()
            .map(|&r| std::thread::spawn(move || run_instance(r, 3)))
            .collect();
        let parallel: Vec<_> = threads.into_iter().map(|t| t.join().unwrap()).collect();
        assert_eq!(parallel, sequential);
    }
}

#[test]
fn one_instance_driven_from_different_threads_in_turn() {
    let steps = THREADS;
    let mut f = Fmu::init(&[], &[]);
    for k in 0..steps {
        f = std::thread::spawn(move || {
            assert_eq!(
                unsafe { fmi2DoStep(f.c, k as f64 * H, H, fmi2True) },
                fmi2OK
            );
            f
        })
        .join()
        .unwrap();
    }
    let mut sim = Simulation::new(Config::default()).unwrap();
    for k in 0..steps {
        sim.step_to(k as f64 * H + H).unwrap();
    }
    assert_eq!(bits(&f.outputs()), bits(&library_outputs(&sim)));
}

#[test]
fn the_simulation_clock_starts_at_the_start_time_and_stops_at_the_stop_time() {
    let f = Fmu::new();
    unsafe {
        assert_eq!(
            fmi2SetupExperiment(f.c, fmi2False, 0.0, 100.0, fmi2True, 100.0 + 2.0 * H),
            fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), fmi2OK);
        assert_eq!(fmi2DoStep(f.c, 100.0, H, fmi2True), fmi2OK);
        assert_eq!(fmi2DoStep(f.c, 100.0 + H, H, fmi2True), fmi2OK);
        let mut sim = Simulation::new(Config::default()).unwrap();
        sim.step_to(100.0 + H - 100.0).unwrap();
        sim.step_to(100.0 + H + H - 100.0).unwrap();
        assert_eq!(bits(&f.outputs()), bits(&library_outputs(&sim)));
        assert_eq!(fmi2DoStep(f.c, 100.0 + 2.0 * H, H, fmi2True), fmi2Error);
        assert!(f.last_error().contains("stop time"), "{}", f.last_error());
    }
}

#[test]
fn communication_steps_from_a_large_start_time_are_not_split() {
    // The master's times less the start time carry the round-off of 1e5 s (1.5e-11 s, 7e-11 of
    // the step): each communication step of one internal step's length stays one internal step,
    // so the run equals the library's from t = 0 to round-off in the times (a split step would
    // change the free surface's integration by its truncation error).
    let start = 1e5;
    let f = Fmu::new();
    let mut sim = Simulation::new(Config::default()).unwrap();
    let h = sim.step();
    unsafe {
        assert_eq!(
            fmi2SetupExperiment(f.c, fmi2False, 0.0, start, fmi2False, 0.0),
            fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), fmi2OK);
        for k in 0..60 {
            let t = start + k as f64 * h;
            assert_eq!(fmi2DoStep(f.c, t, h, fmi2True), fmi2OK);
        }
    }
    sim.step_to(60.0 * h).unwrap();
    let (a, b) = (f.outputs(), library_outputs(&sim));
    let scale = b.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let worst = a
        .iter()
        .zip(&b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(
        worst < 1e-10 * scale,
        "FMU and library differ by {worst:e} (scale {scale:e})"
    );
}

#[test]
fn debug_logging_categories_are_checked() {
    let f = Fmu::new();
    unsafe {
        let cats = [c"logEvents".as_ptr(), c"logStatusError".as_ptr()];
        assert_eq!(fmi2SetDebugLogging(f.c, fmi2True, 2, cats.as_ptr()), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), fmi2OK);
        assert!(
            f.messages()
                .iter()
                .any(|m| m.contains("entered initialization mode"))
        );
        let bad = [c"logNothing".as_ptr()];
        assert_eq!(
            fmi2SetDebugLogging(f.c, fmi2True, 1, bad.as_ptr()),
            fmi2Error
        );
        assert!(f.last_error().contains("logNothing"));
    }
}

#[test]
fn variable_communication_steps_equal_the_library_stepped_to_the_same_times() {
    let f = Fmu::init(&[], &[]);
    let mut sim = Simulation::new(Config::default()).unwrap();
    let mut t = 0.0;
    for h in [0.03, 0.07, 0.11, 0.02, 0.05] {
        assert_eq!(unsafe { fmi2DoStep(f.c, t, h, fmi2True) }, fmi2OK);
        t += h;
        sim.step_to(t).unwrap();
        assert_eq!(bits(&f.outputs()), bits(&library_outputs(&sim)), "t = {t}");
    }
}
