//! Call-sequence fuzzing of the FMI 2.0 and FMI 3.0 exports, in process through the rlib.
//!
//! Seeded random sequences of calls drive one instance at a time: life-cycle calls in and out of
//! order, typed getters and setters with valid, unknown and wrongly typed value references,
//! parameter values inside and outside their ranges, NaN and infinite values, zero, negative and
//! non-finite step sizes, NULL pointers, impossible and large array lengths, FMU states got,
//! set, freed (repeatedly), serialized, corrupted and deserialized, unsupported functions, calls
//! on a NULL instance and injected panics.
//!
//! A model of the FMI state machine, written from the standards and kept in this file, predicts
//! for every call whether it is legal. Checked after every call:
//! - nothing panics through the boundary (a panic would abort the test process);
//! - an illegal call returns `Error` and logs an error message naming the function through the
//!   host's logger; a rejected getter leaves the caller's buffer untouched;
//! - a legal call returns `OK` (`Discard` for the asynchronous status queries);
//! - the instance's mode equals the model's.
//!
//! After each sequence the instance is reset and runs a legal sequence (instantiate / parameters /
//! initialize / steps / outputs), whose outputs must equal, bit for bit, those of a fresh instance.
//! `ACCPOT_FUZZ_SEQUENCES` sets the number of sequences per FMI version (default 300; the
//! valgrind run of `scripts/memcheck.sh` uses fewer). Run with `--nocapture` for the counts.
#![cfg(all(feature = "fmi2", feature = "fmi3"))]

use accpot::fmi::fmi2 as f2;
use accpot::fmi::fmi3 as f3;
use accpot::fmi::instance::{Instance, Mode};
use accpot::fmi::variables::{Binding, Causality, Kind, Table, Value};
use std::collections::BTreeSet;
use std::ffi::{CStr, CString, c_char, c_void};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

/// splitmix64: small, seeded, reproducible.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, p: f64) -> bool {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 <= p
    }
    fn pick<T: Copy>(&mut self, s: &[T]) -> T {
        s[self.below(s.len())]
    }
}

type Log = Mutex<Vec<(i32, String)>>;

const OK: i32 = 0;
const DISCARD: i32 = 2;
const ERROR: i32 = 3;

// The FMI 2 logger is C-variadic; the FMU always calls it with "%s" and one string.
unsafe extern "C" fn logger2(
    env: f2::fmi2ComponentEnvironment,
    _name: f2::fmi2String,
    status: f2::fmi2Status,
    _category: f2::fmi2String,
    _format: f2::fmi2String,
    text: f2::fmi2String,
) {
    let log = unsafe { &*(env as *const Log) };
    let m = unsafe { CStr::from_ptr(text) }
        .to_string_lossy()
        .into_owned();
    log.lock().unwrap().push((status, m));
}

unsafe extern "C" fn logger3(
    env: f3::fmi3InstanceEnvironment,
    status: f3::fmi3Status,
    _category: f3::fmi3String,
    message: f3::fmi3String,
) {
    let log = unsafe { &*(env as *const Log) };
    let m = unsafe { CStr::from_ptr(message) }
        .to_string_lossy()
        .into_owned();
    log.lock().unwrap().push((status, m));
}

fn callbacks2(log: &Log) -> f2::fmi2CallbackFunctions {
    type Fixed = unsafe extern "C" fn(
        f2::fmi2ComponentEnvironment,
        f2::fmi2String,
        f2::fmi2Status,
        f2::fmi2String,
        f2::fmi2String,
        f2::fmi2String,
    );
    type Variadic = unsafe extern "C" fn(
        f2::fmi2ComponentEnvironment,
        f2::fmi2String,
        f2::fmi2Status,
        f2::fmi2String,
        f2::fmi2String,
        ...
    );
    f2::fmi2CallbackFunctions {
        logger: Some(unsafe { std::mem::transmute::<Fixed, Variadic>(logger2 as Fixed) }),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut _,
    }
}

fn vr(name: &str) -> u32 {
    Table::get()
        .by_name(name)
        .unwrap_or_else(|| panic!("{name}"))
        .vr
}

/// The small configuration every legal run uses: 16 panels, a short free surface, probes on it.
fn tiny_reals() -> Vec<(u32, f64)> {
    [
        ("mesh.fs_nodes_per_wavelength", 8.0),
        ("mesh.fs_wavelengths", 0.5),
        ("mesh.beach_wavelengths", 0.5),
        ("mesh.fs_refinement", 1.0),
        ("probe.1.y", 12.0),
        ("probe.2.y", 15.0),
        ("probe.3.y", 20.0),
        ("probe.4.y", 25.0),
    ]
    .iter()
    .map(|&(n, x)| (vr(n), x))
    .collect()
}

const TINY_PANELS: i64 = 16;

/// Every parameter whose value the model tracks for the "tiny" configuration.
fn tiny_vrs() -> BTreeSet<u32> {
    let mut s: BTreeSet<u32> = tiny_reals().iter().map(|p| p.0).collect();
    s.insert(vr("mesh.body_panels"));
    s.insert(vr("fluid.free_surface"));
    s.insert(vr("section.offsets_file"));
    s
}

/// Real parameters and a value outside their range that `Config::validate` refuses (accepted
/// by the setter, refused at the end of initialization).
fn invalidating_reals() -> Vec<(u32, f64)> {
    [
        ("motion.heave.amplitude", 2e3),
        ("fluid.density", -1.0),
        ("mesh.beach_growth", 2.0),
        ("solver.step", -1.0),
        ("section.radius", 0.0),
    ]
    .iter()
    .map(|&(n, x)| (vr(n), x))
    .collect()
}

/// The valid value of a parameter in the tiny configuration.
fn valid_value(v: u32) -> Value {
    if let Some(&(_, x)) = tiny_reals().iter().find(|p| p.0 == v) {
        return Value::Real(x);
    }
    if v == vr("mesh.body_panels") {
        return Value::Integer(TINY_PANELS);
    }
    let var = Table::get().by_vr(v).unwrap();
    var.start().unwrap()
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum M {
    I,
    N,
    S,
    T,
    E,
    P,
}

fn mode_of(m: Mode) -> M {
    match m {
        Mode::Instantiated => M::I,
        Mode::InitializationMode => M::N,
        Mode::StepMode => M::S,
        Mode::Terminated => M::T,
        Mode::Error => M::E,
        Mode::Poisoned => M::P,
    }
}

/// The functions by their state-machine class.
#[derive(Debug, Clone, Copy)]
enum F {
    Setup,
    Enter,
    Exit,
    DoStep,
    Terminate,
    Reset,
    Get,
    Set,
    GetState,
    SetState,
    FreeState,
    Serialize,
    Deserialize,
    DirDeriv,
    Status,
    Deps,
    Logging,
}

/// The modes in which each class of function may be called (FMI 2.0 Sect. 4.2.4 and FMI 3.0
/// Sect. 4.2 state machines, restricted to what a Co-Simulation FMU without event mode has; an
/// error leaves getters, state restore, reset and free; an internal error reset and free).
fn allowed(f: F, m: M) -> bool {
    use M::*;
    match f {
        F::Setup | F::Enter => m == I,
        F::Exit => m == N,
        F::DoStep | F::Terminate => m == S,
        F::Reset | F::FreeState => true,
        F::Get => matches!(m, N | S | T | E),
        F::Set => matches!(m, I | N | S),
        F::GetState | F::Deps => matches!(m, I | N | S | T),
        F::SetState | F::Serialize | F::Deserialize => matches!(m, I | N | S | T | E),
        F::DirDeriv => matches!(m, N | S),
        F::Status => matches!(m, S | T | E),
        F::Logging => m != P,
    }
}

/// What the model knows about an instance (and what an FMU state holds).
#[derive(Debug, Clone)]
struct Model {
    mode: M,
    time: f64,
    stop: Option<f64>,
    /// Parameters that hold a value `Config::validate` refuses.
    invalid: BTreeSet<u32>,
    /// Tracked parameters that hold their tiny value.
    tiny: BTreeSet<u32>,
    /// A simulation has been built (ExitInitializationMode, or outputs read in initialization).
    sim: bool,
}

impl Model {
    fn new() -> Model {
        Model {
            mode: M::I,
            time: 0.0,
            stop: None,
            invalid: BTreeSet::new(),
            tiny: BTreeSet::new(),
            sim: false,
        }
    }
    fn is_tiny(&self) -> bool {
        self.tiny.len() == tiny_vrs().len()
    }
    /// Outputs (and derivatives) can be computed in this mode; may build the simulation.
    fn outputs_available(&self) -> bool {
        match self.mode {
            M::S | M::T => true,
            M::N => self.invalid.is_empty(),
            _ => false,
        }
    }
}

/// What a call is expected to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Expect {
    Ok,
    Discard,
    Illegal,
}

fn expect(legal: bool) -> Expect {
    if legal { Expect::Ok } else { Expect::Illegal }
}

#[derive(Debug, Default)]
struct Counts {
    sequences: usize,
    calls: usize,
    legal: usize,
    illegal: usize,
    null_instance: usize,
    instantiations_refused: usize,
    panics_caught: usize,
    states_restored: usize,
    blobs_rejected: usize,
    legal_reruns: usize,
}

/// One FMI version's exports behind a common face. Pointers are passed as the caller built
/// them (NULL included); lengths separately.
trait Api {
    const LABEL: &'static str;
    unsafe fn instantiate(token: *const c_char, name: *const c_char, log: &Log) -> *mut c_void;
    /// Misuse of instantiation `k`: returns the function name and the instance (NULL expected).
    unsafe fn instantiate_wrong(k: usize, log: &Log) -> (&'static str, *mut c_void, bool);
    unsafe fn free(c: *mut c_void);
    unsafe fn setup(c: *mut c_void, start: f64, stop: Option<f64>) -> Option<i32>;
    unsafe fn enter(c: *mut c_void, start: f64, stop: Option<f64>) -> i32;
    /// Whether `enter` takes the experiment's times (FMI 3).
    const ENTER_TAKES_TIMES: bool;
    unsafe fn exit(c: *mut c_void) -> i32;
    unsafe fn terminate(c: *mut c_void) -> i32;
    unsafe fn reset(c: *mut c_void) -> i32;
    unsafe fn do_step(c: *mut c_void, t: f64, h: f64) -> i32;
    /// Whether getters and setters take a separate `nValues` (FMI 3).
    const HAS_NVALUES: bool;
    unsafe fn get_real(c: *mut c_void, v: *const u32, n: usize, out: *mut f64, nv: usize) -> i32;
    unsafe fn set_real(c: *mut c_void, v: *const u32, n: usize, x: *const f64, nv: usize) -> i32;
    /// `enumeration`: the FMI 3 Int64 accessor instead of Int32 (FMI 2: Integer for both).
    unsafe fn get_int(c: *mut c_void, v: *const u32, n: usize, nv: usize, en: bool) -> i32;
    unsafe fn set_int(
        c: *mut c_void,
        v: *const u32,
        n: usize,
        x: Option<&[i64]>,
        nv: usize,
        en: bool,
    ) -> i32;
    unsafe fn get_bool(c: *mut c_void, v: *const u32, n: usize, nv: usize) -> i32;
    unsafe fn set_bool(c: *mut c_void, v: *const u32, n: usize, x: &[bool], nv: usize) -> i32;
    unsafe fn get_str(c: *mut c_void, v: *const u32, n: usize, nv: usize) -> i32;
    unsafe fn set_str(
        c: *mut c_void,
        v: *const u32,
        n: usize,
        x: *const *const c_char,
        nv: usize,
    ) -> i32;
    /// FMI 3 Float32 (a type without variables); FMI 2 has none.
    unsafe fn get_absent(c: *mut c_void, v: *const u32, n: usize) -> Option<i32>;
    /// Whether an accessor accepts a variable kind (`en` as for `get_int`).
    fn int_accepts(k: Kind, en: bool) -> bool;
    unsafe fn get_state(c: *mut c_void, s: *mut *mut c_void) -> i32;
    unsafe fn set_state(c: *mut c_void, s: *mut c_void) -> i32;
    unsafe fn free_state(c: *mut c_void, s: *mut *mut c_void) -> i32;
    unsafe fn state_size(c: *mut c_void, s: *mut c_void, size: *mut usize) -> i32;
    unsafe fn serialize(c: *mut c_void, s: *mut c_void, b: *mut u8, size: usize) -> i32;
    unsafe fn deserialize(c: *mut c_void, b: *const u8, size: usize, s: *mut *mut c_void) -> i32;
    #[allow(clippy::too_many_arguments)]
    unsafe fn dir_deriv(
        c: *mut c_void,
        u: *const u32,
        nu: usize,
        k: *const u32,
        nk: usize,
        seed: *const f64,
        nseed: usize,
        out: *mut f64,
        nout: usize,
    ) -> i32;
    unsafe fn logging(c: *mut c_void, on: bool, cats: *const *const c_char, n: usize) -> i32;
    /// Unsupported function `k` (any index): its name and status.
    unsafe fn unsupported(c: *mut c_void, k: usize) -> (&'static str, i32);
    /// `GetRealStatus(LastSuccessfulTime)` (FMI 2 only).
    unsafe fn last_time(c: *mut c_void, out: *mut f64) -> Option<i32>;
    /// `GetStatus(DoStepStatus)`: Discard when allowed (FMI 2 only).
    unsafe fn do_step_status(c: *mut c_void) -> Option<i32>;
    /// `GetNumberOfVariableDependencies` (FMI 3 only).
    unsafe fn n_deps(c: *mut c_void, v: u32, out: *mut usize) -> Option<i32>;
    unsafe fn panic_on_next_step(c: *mut c_void);
    fn name(f: &str) -> String;
}

struct Fmi2;
struct Fmi3;

fn b2(b: bool) -> f2::fmi2Boolean {
    if b { f2::fmi2True } else { f2::fmi2False }
}

impl Api for Fmi2 {
    const LABEL: &'static str = "FMI 2.0";
    const ENTER_TAKES_TIMES: bool = false;
    const HAS_NVALUES: bool = false;

    unsafe fn instantiate(token: *const c_char, name: *const c_char, log: &Log) -> *mut c_void {
        let cb = callbacks2(log);
        unsafe {
            f2::fmi2Instantiate(
                name,
                f2::fmi2CoSimulation,
                token,
                c"file:///nonexistent/resources".as_ptr(),
                &cb,
                f2::fmi2False,
                f2::fmi2False,
            )
        }
    }
    unsafe fn instantiate_wrong(k: usize, log: &Log) -> (&'static str, *mut c_void, bool) {
        let cb = callbacks2(log);
        let token = CString::new(Table::get().token()).unwrap();
        let (name, ty, guid, functions): (*const c_char, _, *const c_char, *const _) = match k % 5 {
            0 => (
                c"x".as_ptr(),
                f2::fmi2CoSimulation,
                c"{wrong}".as_ptr(),
                &cb,
            ),
            1 => (null(), f2::fmi2CoSimulation, token.as_ptr(), &cb),
            2 => (c"x".as_ptr(), f2::fmi2ModelExchange, token.as_ptr(), &cb),
            3 => (c"x".as_ptr(), f2::fmi2CoSimulation, null(), &cb),
            _ => (c"x".as_ptr(), f2::fmi2CoSimulation, token.as_ptr(), null()),
        };
        let c = unsafe { f2::fmi2Instantiate(name, ty, guid, null(), functions, 0, 0) };
        // Without callbacks there is no logger to tell.
        ("fmi2Instantiate", c, k % 5 != 4)
    }
    unsafe fn free(c: *mut c_void) {
        unsafe { f2::fmi2FreeInstance(c) }
    }
    unsafe fn setup(c: *mut c_void, start: f64, stop: Option<f64>) -> Option<i32> {
        Some(unsafe {
            f2::fmi2SetupExperiment(
                c,
                f2::fmi2False,
                0.0,
                start,
                b2(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        })
    }
    unsafe fn enter(c: *mut c_void, _: f64, _: Option<f64>) -> i32 {
        unsafe { f2::fmi2EnterInitializationMode(c) }
    }
    unsafe fn exit(c: *mut c_void) -> i32 {
        unsafe { f2::fmi2ExitInitializationMode(c) }
    }
    unsafe fn terminate(c: *mut c_void) -> i32 {
        unsafe { f2::fmi2Terminate(c) }
    }
    unsafe fn reset(c: *mut c_void) -> i32 {
        unsafe { f2::fmi2Reset(c) }
    }
    unsafe fn do_step(c: *mut c_void, t: f64, h: f64) -> i32 {
        unsafe { f2::fmi2DoStep(c, t, h, f2::fmi2False) }
    }
    unsafe fn get_real(c: *mut c_void, v: *const u32, n: usize, out: *mut f64, _: usize) -> i32 {
        unsafe { f2::fmi2GetReal(c, v, n, out) }
    }
    unsafe fn set_real(c: *mut c_void, v: *const u32, n: usize, x: *const f64, _: usize) -> i32 {
        unsafe { f2::fmi2SetReal(c, v, n, x) }
    }
    unsafe fn get_int(c: *mut c_void, v: *const u32, n: usize, _: usize, _: bool) -> i32 {
        let mut out = vec![0; n];
        unsafe { f2::fmi2GetInteger(c, v, n, out.as_mut_ptr()) }
    }
    unsafe fn set_int(
        c: *mut c_void,
        v: *const u32,
        n: usize,
        x: Option<&[i64]>,
        _: usize,
        _: bool,
    ) -> i32 {
        let x: Option<Vec<i32>> = x.map(|x| x.iter().map(|&i| i as i32).collect());
        let p = x.as_ref().map_or(null(), |x| x.as_ptr());
        unsafe { f2::fmi2SetInteger(c, v, n, p) }
    }
    unsafe fn get_bool(c: *mut c_void, v: *const u32, n: usize, _: usize) -> i32 {
        let mut out = vec![0; n];
        unsafe { f2::fmi2GetBoolean(c, v, n, out.as_mut_ptr()) }
    }
    unsafe fn set_bool(c: *mut c_void, v: *const u32, n: usize, x: &[bool], _: usize) -> i32 {
        let x: Vec<f2::fmi2Boolean> = x.iter().map(|&b| b2(b)).collect();
        unsafe { f2::fmi2SetBoolean(c, v, n, x.as_ptr()) }
    }
    unsafe fn get_str(c: *mut c_void, v: *const u32, n: usize, _: usize) -> i32 {
        let mut out = vec![null(); n];
        unsafe { f2::fmi2GetString(c, v, n, out.as_mut_ptr()) }
    }
    unsafe fn set_str(
        c: *mut c_void,
        v: *const u32,
        n: usize,
        x: *const *const c_char,
        _: usize,
    ) -> i32 {
        unsafe { f2::fmi2SetString(c, v, n, x) }
    }
    unsafe fn get_absent(_: *mut c_void, _: *const u32, _: usize) -> Option<i32> {
        None
    }
    fn int_accepts(k: Kind, _: bool) -> bool {
        matches!(k, Kind::Integer | Kind::Enumeration(_))
    }
    unsafe fn get_state(c: *mut c_void, s: *mut *mut c_void) -> i32 {
        unsafe { f2::fmi2GetFMUstate(c, s) }
    }
    unsafe fn set_state(c: *mut c_void, s: *mut c_void) -> i32 {
        unsafe { f2::fmi2SetFMUstate(c, s) }
    }
    unsafe fn free_state(c: *mut c_void, s: *mut *mut c_void) -> i32 {
        unsafe { f2::fmi2FreeFMUstate(c, s) }
    }
    unsafe fn state_size(c: *mut c_void, s: *mut c_void, size: *mut usize) -> i32 {
        unsafe { f2::fmi2SerializedFMUstateSize(c, s, size) }
    }
    unsafe fn serialize(c: *mut c_void, s: *mut c_void, b: *mut u8, size: usize) -> i32 {
        unsafe { f2::fmi2SerializeFMUstate(c, s, b as *mut c_char, size) }
    }
    unsafe fn deserialize(c: *mut c_void, b: *const u8, size: usize, s: *mut *mut c_void) -> i32 {
        unsafe { f2::fmi2DeSerializeFMUstate(c, b as *const c_char, size, s) }
    }
    unsafe fn dir_deriv(
        c: *mut c_void,
        u: *const u32,
        nu: usize,
        k: *const u32,
        nk: usize,
        seed: *const f64,
        _: usize,
        out: *mut f64,
        _: usize,
    ) -> i32 {
        unsafe { f2::fmi2GetDirectionalDerivative(c, u, nu, k, nk, seed, out) }
    }
    unsafe fn logging(c: *mut c_void, on: bool, cats: *const *const c_char, n: usize) -> i32 {
        unsafe { f2::fmi2SetDebugLogging(c, b2(on), n, cats) }
    }
    unsafe fn unsupported(c: *mut c_void, k: usize) -> (&'static str, i32) {
        let mut x = [0.0; 2];
        let mut b = 0;
        let v = [vr("input.heave.position")];
        let o = [1];
        unsafe {
            match k % 8 {
                0 => ("fmi2EnterEventMode", f2::fmi2EnterEventMode(c)),
                1 => ("fmi2SetTime", f2::fmi2SetTime(c, 0.0)),
                2 => (
                    "fmi2GetDerivatives",
                    f2::fmi2GetDerivatives(c, x.as_mut_ptr(), 2),
                ),
                3 => (
                    "fmi2SetContinuousStates",
                    f2::fmi2SetContinuousStates(c, x.as_ptr(), usize::MAX),
                ),
                4 => (
                    "fmi2CompletedIntegratorStep",
                    f2::fmi2CompletedIntegratorStep(c, 0, &mut b, null_mut()),
                ),
                5 => ("fmi2CancelStep", f2::fmi2CancelStep(c)),
                6 => (
                    "fmi2SetRealInputDerivatives",
                    f2::fmi2SetRealInputDerivatives(c, v.as_ptr(), 1, o.as_ptr(), x.as_ptr()),
                ),
                _ => (
                    "fmi2GetRealOutputDerivatives",
                    f2::fmi2GetRealOutputDerivatives(c, v.as_ptr(), 1, o.as_ptr(), null_mut()),
                ),
            }
        }
    }
    unsafe fn last_time(c: *mut c_void, out: *mut f64) -> Option<i32> {
        Some(unsafe { f2::fmi2GetRealStatus(c, f2::fmi2LastSuccessfulTime, out) })
    }
    unsafe fn do_step_status(c: *mut c_void) -> Option<i32> {
        let mut s = 0;
        Some(unsafe { f2::fmi2GetStatus(c, f2::fmi2DoStepStatus, &mut s) })
    }
    unsafe fn n_deps(_: *mut c_void, _: u32, _: *mut usize) -> Option<i32> {
        None
    }
    unsafe fn panic_on_next_step(c: *mut c_void) {
        unsafe { f2::test_panic_on_next_step(c) }
    }
    fn name(f: &str) -> String {
        format!("fmi2{f}")
    }
}

impl Api for Fmi3 {
    const LABEL: &'static str = "FMI 3.0";
    const ENTER_TAKES_TIMES: bool = true;
    const HAS_NVALUES: bool = true;

    unsafe fn instantiate(token: *const c_char, name: *const c_char, log: &Log) -> *mut c_void {
        unsafe {
            f3::fmi3InstantiateCoSimulation(
                name,
                token,
                c"/nonexistent/resources/".as_ptr(),
                false,
                false,
                false,
                false,
                null(),
                0,
                log as *const Log as *mut _,
                Some(logger3),
                None,
            )
        }
    }
    unsafe fn instantiate_wrong(k: usize, log: &Log) -> (&'static str, *mut c_void, bool) {
        let env = log as *const Log as *mut c_void;
        let token = CString::new(Table::get().token()).unwrap();
        let cs = |name: *const c_char, tok: *const c_char, event: bool| unsafe {
            f3::fmi3InstantiateCoSimulation(
                name,
                tok,
                null(),
                false,
                false,
                event,
                false,
                null(),
                0,
                env,
                Some(logger3),
                None,
            )
        };
        unsafe {
            match k % 6 {
                0 => (
                    "fmi3InstantiateCoSimulation",
                    cs(c"x".as_ptr(), c"{wrong}".as_ptr(), false),
                    true,
                ),
                1 => (
                    "fmi3InstantiateCoSimulation",
                    cs(c"".as_ptr(), token.as_ptr(), false),
                    true,
                ),
                2 => (
                    "fmi3InstantiateCoSimulation",
                    cs(c"x".as_ptr(), null(), false),
                    true,
                ),
                3 => (
                    "fmi3InstantiateCoSimulation",
                    cs(c"x".as_ptr(), token.as_ptr(), true),
                    true,
                ),
                4 => (
                    "fmi3InstantiateModelExchange",
                    f3::fmi3InstantiateModelExchange(
                        c"x".as_ptr(),
                        token.as_ptr(),
                        null(),
                        false,
                        false,
                        env,
                        Some(logger3),
                    ),
                    true,
                ),
                _ => (
                    "fmi3InstantiateScheduledExecution",
                    f3::fmi3InstantiateScheduledExecution(
                        c"x".as_ptr(),
                        token.as_ptr(),
                        null(),
                        false,
                        false,
                        env,
                        Some(logger3),
                        None,
                        None,
                        None,
                    ),
                    true,
                ),
            }
        }
    }
    unsafe fn free(c: *mut c_void) {
        unsafe { f3::fmi3FreeInstance(c) }
    }
    unsafe fn setup(_: *mut c_void, _: f64, _: Option<f64>) -> Option<i32> {
        None
    }
    unsafe fn enter(c: *mut c_void, start: f64, stop: Option<f64>) -> i32 {
        unsafe {
            f3::fmi3EnterInitializationMode(
                c,
                false,
                0.0,
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        }
    }
    unsafe fn exit(c: *mut c_void) -> i32 {
        unsafe { f3::fmi3ExitInitializationMode(c) }
    }
    unsafe fn terminate(c: *mut c_void) -> i32 {
        unsafe { f3::fmi3Terminate(c) }
    }
    unsafe fn reset(c: *mut c_void) -> i32 {
        unsafe { f3::fmi3Reset(c) }
    }
    unsafe fn do_step(c: *mut c_void, t: f64, h: f64) -> i32 {
        let (mut e, mut term, mut early, mut last) = (true, true, true, f64::NAN);
        unsafe { f3::fmi3DoStep(c, t, h, false, &mut e, &mut term, &mut early, &mut last) }
    }
    unsafe fn get_real(c: *mut c_void, v: *const u32, n: usize, out: *mut f64, nv: usize) -> i32 {
        unsafe { f3::fmi3GetFloat64(c, v, n, out, nv) }
    }
    unsafe fn set_real(c: *mut c_void, v: *const u32, n: usize, x: *const f64, nv: usize) -> i32 {
        unsafe { f3::fmi3SetFloat64(c, v, n, x, nv) }
    }
    unsafe fn get_int(c: *mut c_void, v: *const u32, n: usize, nv: usize, en: bool) -> i32 {
        unsafe {
            if en {
                let mut out = vec![0i64; nv];
                f3::fmi3GetInt64(c, v, n, out.as_mut_ptr(), nv)
            } else {
                let mut out = vec![0i32; nv];
                f3::fmi3GetInt32(c, v, n, out.as_mut_ptr(), nv)
            }
        }
    }
    unsafe fn set_int(
        c: *mut c_void,
        v: *const u32,
        n: usize,
        x: Option<&[i64]>,
        nv: usize,
        en: bool,
    ) -> i32 {
        unsafe {
            if en {
                f3::fmi3SetInt64(c, v, n, x.map_or(null(), |x| x.as_ptr()), nv)
            } else {
                let x: Option<Vec<i32>> = x.map(|x| x.iter().map(|&i| i as i32).collect());
                f3::fmi3SetInt32(c, v, n, x.as_ref().map_or(null(), |x| x.as_ptr()), nv)
            }
        }
    }
    unsafe fn get_bool(c: *mut c_void, v: *const u32, n: usize, nv: usize) -> i32 {
        let mut out = vec![false; nv];
        unsafe { f3::fmi3GetBoolean(c, v, n, out.as_mut_ptr(), nv) }
    }
    unsafe fn set_bool(c: *mut c_void, v: *const u32, n: usize, x: &[bool], nv: usize) -> i32 {
        unsafe { f3::fmi3SetBoolean(c, v, n, x.as_ptr(), nv) }
    }
    unsafe fn get_str(c: *mut c_void, v: *const u32, n: usize, nv: usize) -> i32 {
        let mut out = vec![null(); nv];
        unsafe { f3::fmi3GetString(c, v, n, out.as_mut_ptr(), nv) }
    }
    unsafe fn set_str(
        c: *mut c_void,
        v: *const u32,
        n: usize,
        x: *const *const c_char,
        nv: usize,
    ) -> i32 {
        unsafe { f3::fmi3SetString(c, v, n, x, nv) }
    }
    unsafe fn get_absent(c: *mut c_void, v: *const u32, n: usize) -> Option<i32> {
        let mut out = vec![0f32; n];
        Some(unsafe { f3::fmi3GetFloat32(c, v, n, out.as_mut_ptr(), n) })
    }
    fn int_accepts(k: Kind, en: bool) -> bool {
        if en {
            matches!(k, Kind::Enumeration(_))
        } else {
            k == Kind::Integer
        }
    }
    unsafe fn get_state(c: *mut c_void, s: *mut *mut c_void) -> i32 {
        unsafe { f3::fmi3GetFMUState(c, s) }
    }
    unsafe fn set_state(c: *mut c_void, s: *mut c_void) -> i32 {
        unsafe { f3::fmi3SetFMUState(c, s) }
    }
    unsafe fn free_state(c: *mut c_void, s: *mut *mut c_void) -> i32 {
        unsafe { f3::fmi3FreeFMUState(c, s) }
    }
    unsafe fn state_size(c: *mut c_void, s: *mut c_void, size: *mut usize) -> i32 {
        unsafe { f3::fmi3SerializedFMUStateSize(c, s, size) }
    }
    unsafe fn serialize(c: *mut c_void, s: *mut c_void, b: *mut u8, size: usize) -> i32 {
        unsafe { f3::fmi3SerializeFMUState(c, s, b, size) }
    }
    unsafe fn deserialize(c: *mut c_void, b: *const u8, size: usize, s: *mut *mut c_void) -> i32 {
        unsafe { f3::fmi3DeserializeFMUState(c, b, size, s) }
    }
    unsafe fn dir_deriv(
        c: *mut c_void,
        u: *const u32,
        nu: usize,
        k: *const u32,
        nk: usize,
        seed: *const f64,
        nseed: usize,
        out: *mut f64,
        nout: usize,
    ) -> i32 {
        unsafe { f3::fmi3GetDirectionalDerivative(c, u, nu, k, nk, seed, nseed, out, nout) }
    }
    unsafe fn logging(c: *mut c_void, on: bool, cats: *const *const c_char, n: usize) -> i32 {
        unsafe { f3::fmi3SetDebugLogging(c, on, n, cats) }
    }
    unsafe fn unsupported(c: *mut c_void, k: usize) -> (&'static str, i32) {
        let mut x = [0.0; 2];
        let v = [vr("force.heave.total")];
        unsafe {
            match k % 7 {
                0 => ("fmi3EnterEventMode", f3::fmi3EnterEventMode(c)),
                1 => ("fmi3EnterStepMode", f3::fmi3EnterStepMode(c)),
                2 => (
                    "fmi3EnterConfigurationMode",
                    f3::fmi3EnterConfigurationMode(c),
                ),
                3 => ("fmi3SetTime", f3::fmi3SetTime(c, 1.0)),
                4 => (
                    "fmi3GetAdjointDerivative",
                    f3::fmi3GetAdjointDerivative(
                        c,
                        v.as_ptr(),
                        1,
                        v.as_ptr(),
                        1,
                        x.as_ptr(),
                        1,
                        x.as_mut_ptr(),
                        1,
                    ),
                ),
                5 => (
                    "fmi3GetContinuousStates",
                    f3::fmi3GetContinuousStates(c, x.as_mut_ptr(), usize::MAX),
                ),
                _ => (
                    "fmi3ActivateModelPartition",
                    f3::fmi3ActivateModelPartition(c, 0, 0.0),
                ),
            }
        }
    }
    unsafe fn last_time(_: *mut c_void, _: *mut f64) -> Option<i32> {
        None
    }
    unsafe fn do_step_status(_: *mut c_void) -> Option<i32> {
        None
    }
    unsafe fn n_deps(c: *mut c_void, v: u32, out: *mut usize) -> Option<i32> {
        Some(unsafe { f3::fmi3GetNumberOfVariableDependencies(c, v, out) })
    }
    unsafe fn panic_on_next_step(c: *mut c_void) {
        unsafe { f3::test_panic_on_next_step(c) }
    }
    fn name(f: &str) -> String {
        format!("fmi3{f}")
    }
}

/// An FMU state slot of the master with the model of what it holds.
struct Slot {
    ptr: *mut c_void,
    model: Option<Model>,
}

/// A fuzzed session: one instance, its log, its model, its states and blobs.
struct Session<A: Api> {
    c: *mut c_void,
    log: Box<Log>,
    seen: usize,
    model: Model,
    slots: Vec<Slot>,
    blobs: Vec<(Vec<u8>, Model)>,
    rng: Rng,
    n: Counts,
    trace: Vec<String>,
    _api: std::marker::PhantomData<A>,
}

const STEPS: usize = 8;

/// A NaN payload no getter produces: a refused getter must leave it in the caller's buffer.
const SENTINEL: u64 = 0x7ff8_dead_beef_0001;

/// The legal run every check compares with: the tiny configuration, 8 steps of 0.05 s, every
/// real output after each step.
unsafe fn legal_run<A: Api>(c: *mut c_void) -> std::result::Result<Vec<u64>, String> {
    let t = Table::get();
    let outputs: Vec<u32> = t
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.vr)
        .collect();
    let ok = |what: &str, s: i32| {
        if s == OK {
            Ok(())
        } else {
            Err(format!("{what} returned {s}"))
        }
    };
    unsafe {
        if let Some(s) = A::setup(c, 0.0, None) {
            ok("setup", s)?;
        }
        ok("enter", A::enter(c, 0.0, None))?;
        for (v, x) in tiny_reals() {
            ok("set tiny", A::set_real(c, &v, 1, &x, 1))?;
        }
        let panels = vr("mesh.body_panels");
        ok(
            "set panels",
            A::set_int(c, &panels, 1, Some(&[TINY_PANELS]), 1, false),
        )?;
        ok("exit", A::exit(c))?;
        let mut all = Vec::new();
        let mut out = vec![0.0; outputs.len()];
        for k in 0..STEPS {
            ok("step", A::do_step(c, k as f64 * 0.05, 0.05))?;
            ok(
                "get",
                A::get_real(
                    c,
                    outputs.as_ptr(),
                    outputs.len(),
                    out.as_mut_ptr(),
                    out.len(),
                ),
            )?;
            all.extend(out.iter().map(|x| x.to_bits()));
        }
        Ok(all)
    }
}

impl<A: Api> Session<A> {
    fn new(seed: u64) -> Session<A> {
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let token = CString::new(Table::get().token()).unwrap();
        let c = unsafe { A::instantiate(token.as_ptr(), c"fuzz".as_ptr(), &log) };
        assert!(!c.is_null());
        Session {
            c,
            log,
            seen: 0,
            model: Model::new(),
            slots: (0..3)
                .map(|_| Slot {
                    ptr: null_mut(),
                    model: None,
                })
                .collect(),
            blobs: Vec::new(),
            rng: Rng(seed),
            n: Counts::default(),
            trace: Vec::new(),
            _api: std::marker::PhantomData,
        }
    }

    fn fail(&self, what: &str) -> ! {
        let log = self.log.lock().unwrap();
        let tail: Vec<_> = log.iter().rev().take(6).collect();
        panic!(
            "{}: {what}\nlast calls: {:#?}\nlast log: {tail:#?}\nmodel: {:?}",
            A::LABEL,
            &self.trace[self.trace.len().saturating_sub(12)..],
            self.model
        );
    }

    /// Check the outcome of a call named `func` against `e`, and the mode against the model.
    fn check(&mut self, func: &str, status: i32, e: Expect) {
        self.n.calls += 1;
        self.trace
            .push(format!("{func} -> {status} (expected {e:?})"));
        let new: Vec<(i32, String)> = self.log.lock().unwrap()[self.seen..].to_vec();
        self.seen += new.len();
        match e {
            Expect::Ok | Expect::Discard => {
                let want = if e == Expect::Ok { OK } else { DISCARD };
                if status != want {
                    self.fail(&format!("{func} returned {status}, expected {want}"));
                }
                self.n.legal += 1;
            }
            Expect::Illegal => {
                if status != ERROR {
                    self.fail(&format!("{func} returned {status}, expected Error"));
                }
                if !new
                    .iter()
                    .any(|(s, m)| *s == ERROR && m.starts_with(func) && m.len() > func.len() + 2)
                {
                    self.fail(&format!("{func} failed without an error message naming it"));
                }
                self.n.illegal += 1;
            }
        }
        let actual = mode_of(unsafe { &*(self.c as *const Instance) }.mode());
        if actual != self.model.mode {
            self.fail(&format!(
                "after {func} the instance is in {actual:?}, the model in {:?}",
                self.model.mode
            ));
        }
    }

    fn real_vrs(&self) -> Vec<u32> {
        let t = Table::get();
        t.variables
            .iter()
            .filter(|v| v.kind == Kind::Real)
            .map(|v| v.vr)
            .collect()
    }

    fn op_setup(&mut self) {
        let start = self.rng.pick(&[0.0, 2.5, 0.0, f64::NAN, f64::INFINITY]);
        let stop = match self.rng.below(6) {
            0 | 1 => None,
            2 => Some(start + 1e4),
            3 => Some(start + 0.12),
            4 => Some(start - 1.0),
            _ => Some(f64::NAN),
        };
        let args_ok = start.is_finite() && stop.is_none_or(|s| s.is_finite() && s >= start);
        let f = if A::ENTER_TAKES_TIMES {
            F::Enter
        } else {
            F::Setup
        };
        let legal = allowed(f, self.model.mode) && args_ok;
        let (name, status) = if A::ENTER_TAKES_TIMES {
            (A::name("EnterInitializationMode"), unsafe {
                A::enter(self.c, start, stop)
            })
        } else {
            (A::name("SetupExperiment"), unsafe {
                A::setup(self.c, start, stop).unwrap()
            })
        };
        if legal {
            self.model.time = start;
            self.model.stop = stop;
            if A::ENTER_TAKES_TIMES {
                self.model.mode = M::N;
            }
        }
        self.check(&name, status, expect(legal));
    }

    fn op_enter(&mut self) {
        if A::ENTER_TAKES_TIMES {
            return self.op_setup();
        }
        let legal = allowed(F::Enter, self.model.mode);
        let s = unsafe { A::enter(self.c, 0.0, None) };
        if legal {
            self.model.mode = M::N;
        }
        self.check(&A::name("EnterInitializationMode"), s, expect(legal));
    }

    fn op_exit(&mut self) {
        let m = self.model.mode;
        if m == M::N && !self.model.is_tiny() {
            return self.op_tiny();
        }
        let s = unsafe { A::exit(self.c) };
        let e = if !allowed(F::Exit, m) {
            Expect::Illegal
        } else if self.model.invalid.is_empty() {
            self.model.mode = M::S;
            self.model.sim = true;
            Expect::Ok
        } else {
            self.model.mode = M::E;
            Expect::Illegal
        };
        self.check(&A::name("ExitInitializationMode"), s, e);
    }

    fn op_tiny(&mut self) {
        let legal = matches!(self.model.mode, M::I | M::N);
        for (v, x) in tiny_reals() {
            let s = unsafe { A::set_real(self.c, &v, 1, &x, 1) };
            if legal {
                self.model.tiny.insert(v);
                self.model.invalid.remove(&v);
            }
            self.check(
                &A::name(if A::HAS_NVALUES {
                    "SetFloat64"
                } else {
                    "SetReal"
                }),
                s,
                expect(legal),
            );
        }
        let p = vr("mesh.body_panels");
        let s = unsafe { A::set_int(self.c, &p, 1, Some(&[TINY_PANELS]), 1, false) };
        if legal {
            self.model.tiny.insert(p);
            self.model.invalid.remove(&p);
        }
        self.check(
            &A::name(if A::HAS_NVALUES {
                "SetInt32"
            } else {
                "SetInteger"
            }),
            s,
            expect(legal),
        );
        let b = vr("fluid.free_surface");
        let s = unsafe { A::set_bool(self.c, &b, 1, &[true], 1) };
        if legal {
            self.model.tiny.insert(b);
        }
        self.check(&A::name("SetBoolean"), s, expect(legal));
        let f = vr("section.offsets_file");
        let s = unsafe { A::set_str(self.c, &f, 1, &c"".as_ptr(), 1) };
        if legal {
            self.model.tiny.insert(f);
        }
        self.check(&A::name("SetString"), s, expect(legal));
    }

    fn op_step(&mut self, legal_args: bool) {
        let tm = self.model.time;
        let (t, h) = if legal_args {
            (tm, self.rng.pick(&[0.05, 0.013, 0.05, 1e-300]))
        } else {
            (
                self.rng.pick(&[tm, tm, tm + 1.0, f64::NAN, tm - 0.05]),
                self.rng
                    .pick(&[0.05, 0.0, -0.05, f64::NAN, f64::INFINITY, -0.0, 0.05]),
            )
        };
        let tol = 1e-9 * (1.0 + tm.abs());
        let args = t.is_finite()
            && (t - tm).abs() <= tol
            && h.is_finite()
            && h > 0.0
            && self
                .model
                .stop
                .is_none_or(|s| t + h <= s + 1e-9 * (1.0 + s.abs()));
        let m = self.model.mode;
        let s = unsafe { A::do_step(self.c, t, h) };
        let legal = allowed(F::DoStep, m) && args;
        if legal {
            self.model.time = t + h;
        }
        self.check(&A::name("DoStep"), s, expect(legal));
    }

    fn op_panic(&mut self) {
        if self.model.mode != M::S || self.model.stop.is_some_and(|s| self.model.time + 0.05 > s) {
            return;
        }
        unsafe { A::panic_on_next_step(self.c) };
        let s = unsafe { A::do_step(self.c, self.model.time, 0.05) };
        self.model.mode = M::P;
        self.n.panics_caught += 1;
        self.check(&A::name("DoStep"), s, Expect::Illegal);
    }

    fn op_terminate(&mut self) {
        let legal = allowed(F::Terminate, self.model.mode);
        let s = unsafe { A::terminate(self.c) };
        if legal {
            self.model.mode = M::T;
        }
        self.check(&A::name("Terminate"), s, expect(legal));
    }

    fn op_reset(&mut self) {
        let legal = allowed(F::Reset, self.model.mode);
        let s = unsafe { A::reset(self.c) };
        self.model = Model::new();
        self.check(&A::name("Reset"), s, expect(legal));
    }

    fn get_real_name() -> String {
        A::name(if A::HAS_NVALUES {
            "GetFloat64"
        } else {
            "GetReal"
        })
    }
    fn set_real_name() -> String {
        A::name(if A::HAS_NVALUES {
            "SetFloat64"
        } else {
            "SetReal"
        })
    }

    fn op_get_real(&mut self) {
        let t = Table::get();
        let reals = self.real_vrs();
        let outputs_ok = self.model.outputs_available();
        // Reading outputs in initialization mode builds the simulation: only the tiny one.
        let avoid_outputs = self.model.mode == M::N && !self.model.is_tiny();
        let pool: Vec<u32> = reals
            .iter()
            .copied()
            .filter(|&v| !(avoid_outputs && t.by_vr(v).unwrap().causality == Causality::Output))
            .collect();
        let kind = self.rng.below(10);
        let n = 1 + self.rng.below(6);
        let mut vrs: Vec<u32> = (0..n).map(|_| self.rng.pick(&pool)).collect();
        let mut legal_args = true;
        let (mut v_null, mut out_null, mut extra_value) = (false, false, 0);
        match kind {
            0 => {
                vrs.push(self.rng.pick(&[99, 5000, u32::MAX, 1999]));
                legal_args = false;
            }
            1 => {
                vrs.push(
                    self.rng
                        .pick(&[vr("mesh.body_panels"), vr("section.shape")]),
                );
                legal_args = false;
            }
            2 => {
                v_null = true;
                legal_args = false;
            }
            3 => {
                out_null = true;
                legal_args = false;
            }
            4 => {
                // Empty: NULL arrays are allowed.
                vrs.clear();
                v_null = true;
                out_null = true;
            }
            5 => {
                // A large array: one value reference many times.
                let v = self.rng.pick(&pool);
                vrs = vec![v; 100_000];
            }
            6 if A::HAS_NVALUES => {
                extra_value = 1;
                legal_args = false;
            }
            _ => {}
        }
        let n = vrs.len();
        let nv = n + extra_value;
        let needs_sim = vrs
            .iter()
            .any(|&v| t.by_vr(v).is_some_and(|x| x.causality == Causality::Output));
        let mut out = vec![f64::from_bits(SENTINEL); nv];
        let (mut nn, mut nvv) = (n, nv);
        if self.rng.chance(0.05) && n > 0 {
            // An impossible length with real (short) arrays: refused before any access.
            (nn, nvv) = (usize::MAX / 2, usize::MAX / 2);
            legal_args = false;
        }
        let vptr = if v_null { null() } else { vrs.as_ptr() };
        let optr = if out_null {
            null_mut()
        } else {
            out.as_mut_ptr()
        };
        let m = self.model.mode;
        let s = unsafe { A::get_real(self.c, vptr, nn, optr, nvv) };
        let legal = allowed(F::Get, m) && legal_args && (!needs_sim || outputs_ok);
        if legal && needs_sim && m == M::N {
            self.model.sim = true;
        }
        if !legal && out.iter().any(|x| x.to_bits() != SENTINEL) {
            self.fail("a refused getter wrote into the caller's buffer");
        }
        if legal && s == OK && out[..n].iter().any(|x| !x.is_finite()) {
            self.fail("a getter returned a non-finite value");
        }
        self.check(&Self::get_real_name(), s, expect(legal));
    }

    fn op_set_real(&mut self) {
        let m = self.model.mode;
        let params_ok = matches!(m, M::I | M::N);
        let count = 1 + self.rng.below(3);
        let mut vrs = Vec::new();
        let mut xs = Vec::new();
        let mut legal_args = true;
        let mut effects: Vec<(u32, bool)> = Vec::new(); // (vr, valid) for tracked parameters
        for _ in 0..count {
            match self.rng.below(8) {
                0 | 1 => {
                    let (v, bad) = self.rng.pick(&invalidating_reals());
                    vrs.push(v);
                    if self.rng.chance(0.5) {
                        xs.push(bad);
                        effects.push((v, false));
                    } else {
                        let Value::Real(x) = valid_value(v) else {
                            unreachable!()
                        };
                        xs.push(x);
                        effects.push((v, true));
                    }
                    legal_args &= params_ok;
                }
                2 => {
                    let (v, x) = self.rng.pick(&tiny_reals());
                    vrs.push(v);
                    xs.push(x);
                    effects.push((v, true));
                    legal_args &= params_ok;
                }
                3 => {
                    let (v, _) = self.rng.pick(&tiny_reals());
                    vrs.push(v);
                    xs.push(self.rng.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]));
                    legal_args = false;
                }
                4 => {
                    let v = vr(self.rng.pick(&[
                        "input.heave.position",
                        "input.sway.velocity",
                        "input.roll.moment",
                    ]));
                    vrs.push(v);
                    if self.rng.chance(0.3) {
                        xs.push(f64::NAN);
                        legal_args = false;
                    } else {
                        xs.push(self.rng.pick(&[0.0, 1.5, -3.0, 1e300]));
                    }
                }
                5 => {
                    vrs.push(self.rng.pick(&[
                        vr("force.heave.total"),
                        vr("body.roll.position"),
                        0,
                    ]));
                    xs.push(1.0);
                    legal_args = false;
                }
                6 => {
                    vrs.push(self.rng.pick(&[7, 1500, u32::MAX]));
                    xs.push(1.0);
                    legal_args = false;
                }
                _ => {
                    vrs.push(vr("fluid.free_surface"));
                    xs.push(1.0);
                    legal_args = false;
                }
            }
        }
        let n = vrs.len();
        let (vptr, xptr, nn, nv) = match self.rng.below(12) {
            0 => {
                legal_args = false;
                (null(), xs.as_ptr(), n, n)
            }
            1 => {
                legal_args = false;
                (vrs.as_ptr(), null(), n, n)
            }
            2 => {
                effects.clear();
                legal_args = true;
                (null(), null(), 0, 0)
            }
            3 => {
                legal_args = false;
                (vrs.as_ptr(), xs.as_ptr(), usize::MAX / 4, usize::MAX / 4)
            }
            4 if A::HAS_NVALUES => {
                legal_args = false;
                (vrs.as_ptr(), xs.as_ptr(), n, n - 1)
            }
            _ => (vrs.as_ptr(), xs.as_ptr(), n, n),
        };
        let s = unsafe { A::set_real(self.c, vptr, nn, xptr, nv) };
        let legal = allowed(F::Set, m) && legal_args;
        if legal {
            for (v, valid) in effects {
                if valid {
                    self.model.invalid.remove(&v);
                    if tiny_vrs().contains(&v) {
                        self.model.tiny.insert(v);
                    }
                } else {
                    self.model.invalid.insert(v);
                }
            }
        }
        self.check(&Self::set_real_name(), s, expect(legal));
    }

    fn op_int(&mut self) {
        let t = Table::get();
        let m = self.model.mode;
        let panels = vr("mesh.body_panels");
        let shape = vr("section.shape");
        let choices: [(u32, i64, Option<bool>); 9] = [
            // (vr, value, Some(valid) if accepted by the setter / None if refused)
            (panels, TINY_PANELS, Some(true)),
            (panels, 1_000_000_000, Some(false)),
            (panels, -5, None),
            (shape, 1, Some(true)),
            (shape, 3, Some(false)),
            (shape, 0, None),
            (shape, 4, None),
            (vr("solver.formulation"), 7, None),
            (vr("motion.heave.mode"), 2, Some(true)),
        ];
        let (v, x, outcome) = self.rng.pick(&choices);
        let kind = t.by_vr(v).unwrap().kind;
        let en = matches!(kind, Kind::Enumeration(_)) ^ self.rng.chance(0.15);
        let typed = A::int_accepts(kind, en);
        if self.rng.chance(0.5) {
            let name = A::name(match (A::HAS_NVALUES, en) {
                (false, _) => "GetInteger",
                (true, true) => "GetInt64",
                (true, false) => "GetInt32",
            });
            let wrong_vr = self.rng.chance(0.2);
            let vv = if wrong_vr { vr("force.heave.total") } else { v };
            let s = unsafe { A::get_int(self.c, &vv, 1, 1, en) };
            let legal = allowed(F::Get, m) && typed && !wrong_vr;
            return self.check(&name, s, expect(legal));
        }
        let name = A::name(match (A::HAS_NVALUES, en) {
            (false, _) => "SetInteger",
            (true, true) => "SetInt64",
            (true, false) => "SetInt32",
        });
        let null_values = self.rng.chance(0.1);
        let xs = [x];
        let s = unsafe {
            A::set_int(
                self.c,
                &v,
                1,
                if null_values { None } else { Some(&xs) },
                1,
                en,
            )
        };
        let legal = allowed(F::Set, m)
            && matches!(m, M::I | M::N)
            && typed
            && !null_values
            && outcome.is_some();
        if legal {
            if outcome == Some(true) {
                self.model.invalid.remove(&v);
                if v == panels {
                    self.model.tiny.insert(v);
                }
            } else {
                self.model.invalid.insert(v);
                self.model.tiny.remove(&v);
            }
        }
        self.check(&name, s, expect(legal));
    }

    fn op_bool_str(&mut self) {
        let m = self.model.mode;
        let fs = vr("fluid.free_surface");
        let file = vr("section.offsets_file");
        match self.rng.below(6) {
            0 => {
                let s = unsafe { A::get_bool(self.c, &fs, 1, 1) };
                self.check(&A::name("GetBoolean"), s, expect(allowed(F::Get, m)));
            }
            1 => {
                let value = self.rng.chance(0.5);
                let wrong = self.rng.chance(0.2);
                let v = if wrong { vr("section.radius") } else { fs };
                let s = unsafe { A::set_bool(self.c, &v, 1, &[value], 1) };
                let legal = allowed(F::Set, m) && matches!(m, M::I | M::N) && !wrong;
                if legal {
                    if value {
                        self.model.tiny.insert(fs);
                    } else {
                        self.model.tiny.remove(&fs);
                    }
                }
                self.check(&A::name("SetBoolean"), s, expect(legal));
            }
            2 => {
                let s = unsafe { A::get_str(self.c, &file, 1, 1) };
                self.check(&A::name("GetString"), s, expect(allowed(F::Get, m)));
            }
            _ => {
                let kind = self.rng.below(3);
                let p: *const c_char = match kind {
                    0 => c"".as_ptr(),
                    1 => c"hull.txt".as_ptr(),
                    _ => null(),
                };
                let s = unsafe { A::set_str(self.c, &file, 1, &p, 1) };
                let legal = allowed(F::Set, m) && matches!(m, M::I | M::N) && kind != 2;
                if legal {
                    if kind == 0 {
                        self.model.tiny.insert(file);
                    } else {
                        self.model.tiny.remove(&file);
                    }
                }
                self.check(&A::name("SetString"), s, expect(legal));
            }
        }
    }

    fn op_absent(&mut self) {
        let m = self.model.mode;
        let n = self.rng.below(2);
        let v = [vr("force.heave.total")];
        if let Some(s) = unsafe { A::get_absent(self.c, v.as_ptr(), n) } {
            let legal = allowed(F::Get, m) && n == 0;
            self.check(&A::name("GetFloat32"), s, expect(legal));
        }
    }

    fn op_get_state(&mut self) {
        let k = self.rng.below(self.slots.len());
        let m = self.model.mode;
        let null_arg = self.rng.chance(0.05);
        let p: *mut *mut c_void = if null_arg {
            null_mut()
        } else {
            &mut self.slots[k].ptr
        };
        let s = unsafe { A::get_state(self.c, p) };
        let blocked = m == M::N && self.model.sim && !self.model.invalid.is_empty();
        let legal = allowed(F::GetState, m) && !null_arg && !blocked;
        if legal {
            self.slots[k].model = Some(self.model.clone());
        }
        self.check(&state_name::<A>("GetFMUstate"), s, expect(legal));
    }

    fn op_set_state(&mut self) {
        let k = self.rng.below(self.slots.len());
        let m = self.model.mode;
        let ptr = self.slots[k].ptr;
        let s = unsafe { A::set_state(self.c, ptr) };
        let legal = allowed(F::SetState, m) && !ptr.is_null();
        if legal {
            self.model = self.slots[k]
                .model
                .clone()
                .expect("a live slot has a model");
            self.n.states_restored += 1;
        }
        self.check(&state_name::<A>("SetFMUstate"), s, expect(legal));
    }

    fn op_free_state(&mut self) {
        let k = self.rng.below(self.slots.len());
        let null_arg = self.rng.chance(0.05);
        let p: *mut *mut c_void = if null_arg {
            null_mut()
        } else {
            &mut self.slots[k].ptr
        };
        // Freeing an already freed (NULL) slot again is a no-op.
        let s = unsafe { A::free_state(self.c, p) };
        if !null_arg {
            self.slots[k].model = None;
            if !self.slots[k].ptr.is_null() {
                self.fail("FreeFMUstate did not set the state to NULL");
            }
        }
        let legal = allowed(F::FreeState, self.model.mode) && !null_arg;
        self.check(&state_name::<A>("FreeFMUstate"), s, expect(legal));
    }

    fn op_serialize(&mut self) {
        let k = self.rng.below(self.slots.len());
        let m = self.model.mode;
        let ptr = self.slots[k].ptr;
        let allowed_here = allowed(F::Serialize, m);
        let mut size = 0usize;
        let null_size = self.rng.chance(0.05);
        let s =
            unsafe { A::state_size(self.c, ptr, if null_size { null_mut() } else { &mut size }) };
        let legal = allowed_here && !ptr.is_null() && !null_size;
        self.check(&state_name::<A>("SerializedFMUstateSize"), s, expect(legal));
        if !legal {
            return;
        }
        let mut buf = vec![0u8; size + 1];
        let (bp, n, ok) = match self.rng.below(6) {
            0 => (buf.as_mut_ptr(), size + 1, false),
            1 => (buf.as_mut_ptr(), size - 1, false),
            2 => (null_mut(), size, false),
            _ => (buf.as_mut_ptr(), size, true),
        };
        let s = unsafe { A::serialize(self.c, ptr, bp, n) };
        self.check(&state_name::<A>("SerializeFMUstate"), s, expect(ok));
        if ok {
            buf.truncate(size);
            let model = self.slots[k].model.clone().unwrap();
            if self.blobs.len() < 4 {
                self.blobs.push((buf, model));
            } else {
                let j = self.rng.below(4);
                self.blobs[j] = (buf, model);
            }
        }
    }

    fn op_deserialize(&mut self) {
        let k = self.rng.below(self.slots.len());
        let m = self.model.mode;
        let allowed_here = allowed(F::Deserialize, m);
        let genuine = !self.blobs.is_empty() && self.rng.chance(0.6);
        let (mut blob, model) = if genuine {
            let j = self.rng.below(self.blobs.len());
            (self.blobs[j].0.clone(), Some(self.blobs[j].1.clone()))
        } else {
            (Vec::new(), None)
        };
        let mut size = blob.len();
        let mut legal = allowed_here;
        let mut null_ptr = false;
        let mut null_slot = false;
        if genuine {
            match self.rng.below(8) {
                0 => {
                    let i = self.rng.below(blob.len());
                    blob[i] ^= 1 << self.rng.below(8);
                    legal = false;
                }
                1 => {
                    size = self.rng.below(blob.len());
                    legal = false;
                }
                2 => {
                    null_ptr = true;
                    legal = false;
                }
                3 => {
                    size = usize::MAX;
                    legal = false;
                }
                4 if self.rng.chance(0.3) => {
                    null_slot = true;
                    legal = false;
                }
                _ => {}
            }
        } else {
            let n = self.rng.below(64);
            blob = (0..n).map(|_| self.rng.next() as u8).collect();
            if n > 8 && self.rng.chance(0.5) {
                blob[..8].copy_from_slice(b"ACCPOTFU");
            }
            size = blob.len();
            legal = false;
        }
        let bp = if null_ptr { null() } else { blob.as_ptr() };
        let sp: *mut *mut c_void = if null_slot {
            null_mut()
        } else {
            &mut self.slots[k].ptr
        };
        let s = unsafe { A::deserialize(self.c, bp, size, sp) };
        if legal {
            self.slots[k].model = model;
        } else if allowed_here {
            self.n.blobs_rejected += 1;
        }
        self.check(&state_name::<A>("DeSerializeFMUstate"), s, expect(legal));
    }

    fn op_dir_deriv(&mut self) {
        let m = self.model.mode;
        if m == M::N && !self.model.is_tiny() {
            return;
        }
        let u = [vr("force.heave.total"), vr("body.heave.acceleration")];
        let good_k = [vr("input.heave.acceleration")];
        let bad_k = [vr("input.heave.velocity")];
        let seed = [1.0];
        let mut out = [0.0; 2];
        let (k, legal_args, nseed, nout, null_out) = match self.rng.below(6) {
            0 => (bad_k.as_ptr(), false, 1, 2, false),
            1 => (good_k.as_ptr(), false, 1, 2, true),
            2 if A::HAS_NVALUES => (good_k.as_ptr(), false, 2, 2, false),
            _ => (good_k.as_ptr(), true, 1, 2, false),
        };
        let s = unsafe {
            A::dir_deriv(
                self.c,
                u.as_ptr(),
                2,
                k,
                1,
                seed.as_ptr(),
                nseed,
                if null_out {
                    null_mut()
                } else {
                    out.as_mut_ptr()
                },
                nout,
            )
        };
        let legal = allowed(F::DirDeriv, m) && legal_args && self.model.outputs_available();
        if legal && m == M::N {
            self.model.sim = true;
        }
        self.check(&A::name("GetDirectionalDerivative"), s, expect(legal));
    }

    fn op_logging(&mut self) {
        let m = self.model.mode;
        let names = [c"logEvents".as_ptr(), c"logStatusError".as_ptr()];
        let bogus = [c"logEvents".as_ptr(), c"noSuchCategory".as_ptr()];
        let with_null = [c"logEvents".as_ptr(), null()];
        let on = self.rng.chance(0.5);
        let (p, n, ok) = match self.rng.below(5) {
            0 => (null(), 0, true),
            1 => (names.as_ptr(), 2, true),
            2 => (bogus.as_ptr(), 2, false),
            3 => (with_null.as_ptr(), 2, false),
            _ => (null(), 3, false),
        };
        let s = unsafe { A::logging(self.c, on, p, n) };
        self.check(
            &A::name("SetDebugLogging"),
            s,
            expect(allowed(F::Logging, m) && ok),
        );
    }

    fn op_unsupported(&mut self) {
        let k = self.rng.below(64);
        let (name, s) = unsafe { A::unsupported(self.c, k) };
        self.check(name, s, Expect::Illegal);
    }

    fn op_status(&mut self) {
        let m = self.model.mode;
        let null_out = self.rng.chance(0.2);
        let mut t = f64::NAN;
        if let Some(s) = unsafe { A::last_time(self.c, if null_out { null_mut() } else { &mut t }) }
        {
            let legal = allowed(F::Status, m) && !null_out;
            if legal && t != self.model.time {
                self.fail(&format!(
                    "last successful time {t}, model {}",
                    self.model.time
                ));
            }
            self.check("fmi2GetRealStatus", s, expect(legal));
            let s = unsafe { A::do_step_status(self.c) }.unwrap();
            let e = if allowed(F::Status, m) {
                Expect::Discard
            } else {
                Expect::Illegal
            };
            self.check("fmi2GetStatus", s, e);
        }
        let v = self
            .rng
            .pick(&[vr("force.heave.total"), vr("section.radius"), 4242]);
        let mut n = usize::MAX;
        let null_n = self.rng.chance(0.2);
        if let Some(s) = unsafe { A::n_deps(self.c, v, if null_n { null_mut() } else { &mut n }) } {
            let legal = allowed(F::Deps, m) && !null_n && v != 4242;
            self.check("fmi3GetNumberOfVariableDependencies", s, expect(legal));
        }
    }

    /// A call with a NULL instance: an error, nothing to log to, no crash.
    fn op_null_instance(&mut self) {
        let v = [vr("force.heave.total")];
        let mut x = [0.0];
        let mut st: *mut c_void = null_mut();
        let s = unsafe {
            match self.rng.below(8) {
                0 => A::do_step(null_mut(), 0.0, 0.05),
                1 => A::get_real(null_mut(), v.as_ptr(), 1, x.as_mut_ptr(), 1),
                2 => A::exit(null_mut()),
                3 => A::get_state(null_mut(), &mut st),
                4 => A::reset(null_mut()),
                5 => A::unsupported(null_mut(), self.rng.below(8)).1,
                6 => A::free_state(null_mut(), &mut st),
                _ => A::set_real(null_mut(), v.as_ptr(), 1, x.as_ptr(), 1),
            }
        };
        unsafe { A::free(null_mut()) };
        if s != ERROR {
            self.fail(&format!("a call on a NULL instance returned {s}"));
        }
        self.n.calls += 1;
        self.n.null_instance += 1;
    }

    /// A lifecycle call that moves a legal run forward from the model's mode.
    fn op_forward(&mut self) {
        match self.model.mode {
            M::I => match self.rng.below(3) {
                0 if !A::ENTER_TAKES_TIMES => self.op_setup(),
                1 => self.op_tiny(),
                _ => self.op_enter(),
            },
            M::N => self.op_exit(),
            M::S => {
                if self.model.stop.is_some_and(|s| self.model.time + 0.05 > s)
                    || self.rng.chance(0.1)
                {
                    self.op_terminate()
                } else {
                    self.op_step(true)
                }
            }
            _ => self.op_reset(),
        }
    }

    fn random_op(&mut self) {
        if self.rng.chance(0.35) {
            return self.op_forward();
        }
        match self.rng.below(26) {
            0 => self.op_setup(),
            1 => self.op_enter(),
            2 => self.op_exit(),
            3 | 4 => self.op_step(false),
            5 => self.op_terminate(),
            6 => {
                if self.rng.chance(0.3) {
                    self.op_reset()
                } else {
                    self.op_tiny()
                }
            }
            7 | 8 => self.op_get_real(),
            9 | 10 => self.op_set_real(),
            11 => self.op_int(),
            12 => self.op_bool_str(),
            13 => self.op_get_state(),
            14 => self.op_set_state(),
            15 => self.op_free_state(),
            16 => self.op_serialize(),
            17 => self.op_deserialize(),
            18 => self.op_dir_deriv(),
            19 => {
                if self.rng.chance(0.5) {
                    self.op_logging()
                } else {
                    self.op_unsupported()
                }
            }
            20 => {
                if self.rng.chance(0.5) {
                    self.op_status()
                } else {
                    self.op_absent()
                }
            }
            21 => {
                if self.rng.chance(0.3) {
                    self.op_panic()
                } else {
                    self.op_null_instance()
                }
            }
            22 => self.op_get_state(),
            23 => self.op_set_state(),
            24 => self.op_serialize(),
            _ => self.op_deserialize(),
        }
    }

    /// Free every state, reset, run the legal sequence and compare; free the instance.
    fn finish(mut self, reference: &[u64]) -> Counts {
        for k in 0..self.slots.len() {
            let s = unsafe { A::free_state(self.c, &mut self.slots[k].ptr) };
            self.slots[k].model = None;
            self.check(&state_name::<A>("FreeFMUstate"), s, Expect::Ok);
        }
        self.op_reset();
        match unsafe { legal_run::<A>(self.c) } {
            Ok(r) if r == reference => {}
            Ok(_) => self.fail("the legal run after the sequence differs from a fresh run"),
            Err(e) => self.fail(&format!("the legal run after the sequence failed: {e}")),
        }
        self.n.legal_reruns += 1;
        unsafe { A::free(self.c) };
        self.n
    }
}

fn state_name<A: Api>(f: &str) -> String {
    let n = A::name(f);
    if A::HAS_NVALUES {
        n.replace("FMUstate", "FMUState")
            .replace("DeSerialize", "Deserialize")
    } else {
        n
    }
}

fn sequences() -> usize {
    std::env::var("ACCPOT_FUZZ_SEQUENCES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(300)
}

const CALLS_PER_SEQUENCE: usize = 40;

/// Injected panics are expected: keep their messages out of the test output.
fn quiet_injected_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let injected = info
                .payload()
                .downcast_ref::<&str>()
                .is_some_and(|m| m.contains("panic injected"));
            if !injected {
                default(info)
            }
        }));
    });
}

fn fuzz<A: Api>(seed: u64) {
    quiet_injected_panics();
    let token = CString::new(Table::get().token()).unwrap();
    let fresh = || {
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let c = unsafe { A::instantiate(token.as_ptr(), c"fresh".as_ptr(), &log) };
        assert!(!c.is_null());
        let r = unsafe { legal_run::<A>(c) }.unwrap_or_else(|e| panic!("{}: {e}", A::LABEL));
        unsafe { A::free(c) };
        r
    };
    let reference = fresh();
    assert_eq!(
        reference.len(),
        STEPS
            * Table::get()
                .variables
                .iter()
                .filter(|v| v.causality == Causality::Output)
                .count()
    );
    let mut total = Counts::default();
    let mut refused = 0;
    for k in 0..sequences() {
        let seed = seed ^ (k as u64).wrapping_mul(0x2545_f491_4f6c_dd1d);
        // Misused instantiation: NULL returned, the reason logged when there is a logger.
        if k % 7 == 0 {
            let log: Log = Mutex::new(Vec::new());
            let (name, c, logs) = unsafe { A::instantiate_wrong(k / 7, &log) };
            assert!(
                c.is_null(),
                "{}: {name} case {} gave an instance",
                A::LABEL,
                k / 7
            );
            if logs {
                let l = log.lock().unwrap();
                assert!(
                    l.iter().any(|(s, m)| *s == ERROR && !m.is_empty()),
                    "{}: {name} case {}: {l:?}",
                    A::LABEL,
                    k / 7
                );
            }
            refused += 1;
        }
        let mut s = Session::<A>::new(seed);
        for _ in 0..CALLS_PER_SEQUENCE {
            s.random_op();
        }
        let n = s.finish(&reference);
        total.sequences += 1;
        total.calls += n.calls;
        total.legal += n.legal;
        total.illegal += n.illegal;
        total.null_instance += n.null_instance;
        total.panics_caught += n.panics_caught;
        total.states_restored += n.states_restored;
        total.blobs_rejected += n.blobs_rejected;
        total.legal_reruns += n.legal_reruns;
    }
    total.instantiations_refused = refused;
    // Nothing global was disturbed: a fresh instance still gives the same numbers.
    assert_eq!(
        fresh(),
        reference,
        "{}: a fresh run after the fuzzing",
        A::LABEL
    );
    println!(
        "{}: {} sequences, {} calls ({} legal and OK, {} illegal with Error + log message, {} on a NULL instance), \
         {} refused instantiations, {} panics caught, {} state restores, {} corrupt or truncated blobs rejected, \
         {} legal reruns equal to a fresh run",
        A::LABEL,
        total.sequences,
        total.calls,
        total.legal,
        total.illegal,
        total.null_instance,
        total.instantiations_refused,
        total.panics_caught,
        total.states_restored,
        total.blobs_rejected,
        total.legal_reruns
    );
    // The fuzzing reached every class of call: a generator that stops producing illegal calls
    // or never gets to stepping fails here.
    assert!(total.illegal > total.sequences * 5, "{total:?}");
    assert!(total.legal > total.sequences * 10, "{total:?}");
    assert!(
        total.states_restored > 0 && total.blobs_rejected > 0,
        "{total:?}"
    );
}

#[test]
fn fmi2_random_call_sequences() {
    fuzz::<Fmi2>(0x00f1_2c0f_fee0_0001);
}

#[test]
fn fmi3_random_call_sequences() {
    fuzz::<Fmi3>(0x00f1_3c0f_fee0_0002);
}

// The variables of the table and their kinds are what the generator assumes.
#[test]
fn generator_assumptions_hold() {
    let t = Table::get();
    for (v, _) in tiny_reals().into_iter().chain(invalidating_reals()) {
        let var = t.by_vr(v).unwrap();
        assert_eq!(var.kind, Kind::Real, "{}", var.name);
        assert!(matches!(var.binding, Binding::Param(_)), "{}", var.name);
    }
    assert_eq!(t.by_vr(vr("mesh.body_panels")).unwrap().kind, Kind::Integer);
    assert!(matches!(
        t.by_vr(vr("section.shape")).unwrap().kind,
        Kind::Enumeration(_)
    ));
}
