//! The FMI 2.0 C functions: every function of `fmi2Functions.h`.
//!
//! Each export checks its pointers and lengths, makes one call into [`Instance`] through
//! [`Instance::call`] (mode check, panic boundary, error logging) and returns the status.
//! Model Exchange functions and capabilities the FMU does not declare return `fmi2Error` after
//! logging why.
//!
//! The safety contract of every export is the one the FMI 2.0 standard states for it.
#![allow(
    non_camel_case_types,
    non_snake_case,
    non_upper_case_globals,
    missing_docs,
    clippy::missing_safety_doc
)]

use super::instance::{Access, Call, Instance, Level, Snapshot};
use super::variables::Value;
use crate::error::{Error, ErrorKind, Result};
use crate::ffi;
use std::ffi::{CString, c_char, c_int, c_uint, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;

pub const fmi2True: fmi2Boolean = 1;
pub const fmi2False: fmi2Boolean = 0;

pub type fmi2Status = c_int;
pub const fmi2OK: fmi2Status = 0;
pub const fmi2Warning: fmi2Status = 1;
pub const fmi2Discard: fmi2Status = 2;
pub const fmi2Error: fmi2Status = 3;
pub const fmi2Fatal: fmi2Status = 4;
pub const fmi2Pending: fmi2Status = 5;

pub type fmi2Type = c_int;
pub const fmi2ModelExchange: fmi2Type = 0;
pub const fmi2CoSimulation: fmi2Type = 1;

pub type fmi2StatusKind = c_int;
pub const fmi2DoStepStatus: fmi2StatusKind = 0;
pub const fmi2PendingStatus: fmi2StatusKind = 1;
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
pub const fmi2Terminated: fmi2StatusKind = 3;

pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    ),
>;
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

#[repr(C)]
pub struct fmi2CallbackFunctions {
    pub logger: fmi2CallbackLogger,
    pub allocateMemory: fmi2CallbackAllocateMemory,
    pub freeMemory: fmi2CallbackFreeMemory,
    pub stepFinished: fmi2StepFinished,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

#[repr(C)]
pub struct fmi2EventInfo {
    pub newDiscreteStatesNeeded: fmi2Boolean,
    pub terminateSimulation: fmi2Boolean,
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    pub nextEventTimeDefined: fmi2Boolean,
    pub nextEventTime: fmi2Real,
}

/// The host's logger with its environment pointer; the host calls one instance from one thread
/// at a time, which makes moving it between threads sound.
struct HostLogger {
    f: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
    name: CString,
}

// SAFETY: the environment pointer is only handed back to the host's logger, which FMI requires
// to be callable from whichever thread the host uses for the instance.
unsafe impl Send for HostLogger {}

impl HostLogger {
    fn emit(&self, level: Level, category: &str, message: &str) {
        let Some(f) = self.f else { return };
        let status = match level {
            Level::Info => fmi2OK,
            Level::Warning => fmi2Warning,
            Level::Error => fmi2Error,
        };
        let cat = CString::new(category.replace('\0', "")).unwrap_or_default();
        let msg = CString::new(message.replace('\0', "")).unwrap_or_default();
        // SAFETY: the host's logger with its own environment; the message goes through "%s" so
        // that a '%' in it is never read as a format directive.
        unsafe {
            f(
                self.env,
                self.name.as_ptr(),
                status,
                cat.as_ptr(),
                c"%s".as_ptr(),
                msg.as_ptr(),
            )
        };
    }
}

/// Run `f` on the instance behind `c`; NULL gives `fmi2Error` (there is no logger to tell).
unsafe fn run(
    c: fmi2Component,
    func: &str,
    call: Call,
    f: impl FnOnce(&mut Instance) -> Result<()>,
) -> fmi2Status {
    unsafe { run_warned(c, func, call, |i| f(i).map(|()| false)) }
}

/// [`run`] for a function that may succeed with warnings (`f` returns whether it logged any):
/// `fmi2Warning` then.
unsafe fn run_warned(
    c: fmi2Component,
    func: &str,
    call: Call,
    f: impl FnOnce(&mut Instance) -> Result<bool>,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Error;
    }
    // SAFETY: a non-NULL component is a pointer returned by fmi2Instantiate and not yet freed;
    // FMI forbids concurrent calls on one instance.
    let inst = unsafe { &mut *(c as *mut Instance) };
    match inst.call(func, call, f) {
        Some(false) => fmi2OK,
        Some(true) => fmi2Warning,
        None => fmi2Error,
    }
}

/// A function for a capability the FMU does not have: log why, return `fmi2Error`.
unsafe fn unsupported(c: fmi2Component, func: &str, why: &str) -> fmi2Status {
    if !c.is_null() {
        // SAFETY: as in `run`.
        let inst = unsafe { &*(c as *mut Instance) };
        inst.log(Level::Error, &format!("{func}: {why}"));
    }
    fmi2Error
}

fn arg(m: &str) -> Error {
    Error::new(ErrorKind::InvalidInput, m)
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// `categories` must point to `nCategories` C strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        run(c, "fmi2SetDebugLogging", Call::SetDebugLogging, |i| {
            let cats = ffi::slice(categories, nCategories, "categories")?
                .iter()
                .map(|&p| ffi::string(p, "categories[i]"))
                .collect::<Result<Vec<_>>>()?;
            i.set_debug_logging(loggingOn != fmi2False, &cats)
        })
    }
}

/// # Safety
/// Pointer arguments must be NULL or valid as the FMI 2.0 standard describes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-NULL, points to the host's callback struct; copied, not kept.
        let cb = unsafe { &*functions };
        let name = unsafe { ffi::opt_string(instanceName) }.unwrap_or_default();
        let logger = HostLogger {
            f: cb.logger,
            env: cb.componentEnvironment,
            name: CString::new(name.replace('\0', "")).unwrap_or_default(),
        };
        let fail = |m: &str| {
            logger.emit(
                Level::Error,
                "logStatusError",
                &format!("fmi2Instantiate: {m}"),
            );
            std::ptr::null_mut()
        };
        if instanceName.is_null() || name.is_empty() {
            return fail("instanceName is NULL or empty");
        }
        if fmuType != fmi2CoSimulation {
            return fail("this FMU supports Co-Simulation only (fmuType must be fmi2CoSimulation)");
        }
        let Some(guid) = (unsafe { ffi::opt_string(fmuGUID) }) else {
            return fail("fmuGUID is NULL");
        };
        let resources = unsafe { ffi::opt_string(fmuResourceLocation) }
            .and_then(|u| super::path_from_file_uri(&u));
        let log: super::instance::Logger = Box::new(move |l, cat, m| logger.emit(l, cat, m));
        match Instance::new(&name, &guid, resources, log, loggingOn != fmi2False) {
            Ok(i) => Box::into_raw(Box::new(i)) as fmi2Component,
            Err(_) => std::ptr::null_mut(),
        }
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` must be NULL or a live instance; it is invalid afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: a pointer from fmi2Instantiate, freed exactly once here.
        drop(unsafe { Box::from_raw(c as *mut Instance) });
    }));
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    let stop = (stopTimeDefined != fmi2False).then_some(stopTime);
    unsafe {
        run(c, "fmi2SetupExperiment", Call::SetupExperiment, |i| {
            i.setup_experiment(startTime, stop)
        })
    }
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        run(
            c,
            "fmi2EnterInitializationMode",
            Call::EnterInitializationMode,
            |i| i.enter_initialization_mode(),
        )
    }
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        run(
            c,
            "fmi2ExitInitializationMode",
            Call::ExitInitializationMode,
            |i| i.exit_initialization_mode(),
        )
    }
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    unsafe { run(c, "fmi2Terminate", Call::Terminate, |i| i.terminate()) }
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    unsafe { run(c, "fmi2Reset", Call::Reset, |i| i.reset()) }
}

unsafe fn get<T>(
    c: fmi2Component,
    func: &str,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    access: Access,
    conv: impl Fn(Value, &mut Instance) -> T,
) -> fmi2Status {
    unsafe {
        run(c, func, Call::Get, |i| {
            let vrs = ffi::slice(vr, nvr, "vr")?;
            let out = ffi::slice_mut(value, nvr, "value")?;
            let values = i.get(vrs, access)?;
            if access == Access::String {
                i.strings.clear();
            }
            for (o, v) in out.iter_mut().zip(values) {
                *o = conv(v, i);
            }
            Ok(())
        })
    }
}

unsafe fn set<T: Copy>(
    c: fmi2Component,
    func: &str,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
    access: Access,
    conv: impl Fn(T) -> Result<Value>,
) -> fmi2Status {
    unsafe {
        run(c, func, Call::Set, |i| {
            let vrs = ffi::slice(vr, nvr, "vr")?;
            let values = ffi::slice(value, nvr, "value")?
                .iter()
                .map(|&v| conv(v))
                .collect::<Result<Vec<_>>>()?;
            i.set(vrs, values, access)
        })
    }
}

/// # Safety
/// `vr` and `value` must point to `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        get(
            c,
            "fmi2GetReal",
            vr,
            nvr,
            value,
            Access::Real,
            |v, _| match v {
                Value::Real(x) => x,
                _ => f64::NAN,
            },
        )
    }
}

/// # Safety
/// `vr` and `value` must point to `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        get(
            c,
            "fmi2GetInteger",
            vr,
            nvr,
            value,
            Access::Fmi2Integer,
            |v, _| match v {
                Value::Integer(x) => x as fmi2Integer,
                _ => 0,
            },
        )
    }
}

/// # Safety
/// `vr` and `value` must point to `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        get(
            c,
            "fmi2GetBoolean",
            vr,
            nvr,
            value,
            Access::Boolean,
            |v, _| match v {
                Value::Boolean(b) => fmi2Boolean::from(b),
                _ => 0,
            },
        )
    }
}

/// # Safety
/// `vr` and `value` must point to `nvr` elements. The strings stay valid until the next call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        get(
            c,
            "fmi2GetString",
            vr,
            nvr,
            value,
            Access::String,
            |v, i| {
                let s = match v {
                    Value::String(s) => s,
                    _ => String::new(),
                };
                i.strings
                    .push(CString::new(s.replace('\0', "")).unwrap_or_default());
                i.strings.last().expect("pushed").as_ptr()
            },
        )
    }
}

/// # Safety
/// `vr` and `value` must point to `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        set(c, "fmi2SetReal", vr, nvr, value, Access::Real, |v| {
            Ok(Value::Real(v))
        })
    }
}

/// # Safety
/// `vr` and `value` must point to `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        set(
            c,
            "fmi2SetInteger",
            vr,
            nvr,
            value,
            Access::Fmi2Integer,
            |v| Ok(Value::Integer(v.into())),
        )
    }
}

/// # Safety
/// `vr` and `value` must point to `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        set(c, "fmi2SetBoolean", vr, nvr, value, Access::Boolean, |v| {
            Ok(Value::Boolean(v != fmi2False))
        })
    }
}

/// # Safety
/// `vr` and `value` must point to `nvr` elements, the strings NUL-terminated.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        set(c, "fmi2SetString", vr, nvr, value, Access::String, |v| {
            Ok(Value::String(ffi::string(v, "value[i]")?))
        })
    }
}

/// # Safety
/// `state` must point to NULL or to a state of this FMU.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        run(c, "fmi2GetFMUstate", Call::GetState, |i| {
            if state.is_null() {
                return Err(arg("argument `FMUstate` is NULL"));
            }
            let snap = i.snapshot()?;
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
            } else {
                *(*state as *mut Snapshot) = snap;
            }
            Ok(())
        })
    }
}

/// # Safety
/// `state` must be NULL or a state of this FMU.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe {
        run(c, "fmi2SetFMUstate", Call::SetState, |i| {
            if state.is_null() {
                return Err(arg("argument `FMUstate` is NULL"));
            }
            i.restore(&*(state as *const Snapshot))
        })
    }
}

/// # Safety
/// `state` must be NULL or point to NULL or to a state of this FMU; it is set to NULL.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        run(c, "fmi2FreeFMUstate", Call::FreeState, |_| {
            if state.is_null() {
                return Err(arg("argument `FMUstate` is NULL"));
            }
            if !(*state).is_null() {
                drop(Box::from_raw(*state as *mut Snapshot));
                *state = std::ptr::null_mut();
            }
            Ok(())
        })
    }
}

/// # Safety
/// `state` must be a state of this FMU, `size` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        run(c, "fmi2SerializedFMUstateSize", Call::Serialize, |i| {
            if state.is_null() || size.is_null() {
                return Err(arg("argument `FMUstate` or `size` is NULL"));
            }
            *size = i.serialize(&mut *(state as *mut Snapshot)).len();
            Ok(())
        })
    }
}

/// # Safety
/// `state` must be a state of this FMU, `serializedState` writable for `size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        run(c, "fmi2SerializeFMUstate", Call::Serialize, |i| {
            if state.is_null() {
                return Err(arg("argument `FMUstate` is NULL"));
            }
            let blob = i.serialize(&mut *(state as *mut Snapshot));
            if size != blob.len() {
                return Err(arg(&format!(
                    "size is {size}, the serialized state has {} bytes",
                    blob.len()
                )));
            }
            ffi::slice_mut(serializedState as *mut u8, size, "serializedState")?
                .copy_from_slice(blob);
            Ok(())
        })
    }
}

/// # Safety
/// `serializedState` must point to `size` bytes, `state` be writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        run(c, "fmi2DeSerializeFMUstate", Call::Deserialize, |i| {
            if state.is_null() {
                return Err(arg("argument `FMUstate` is NULL"));
            }
            let blob = ffi::slice(serializedState as *const u8, size, "serializedState")?;
            let snap = i.deserialize(blob)?;
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
            } else {
                *(*state as *mut Snapshot) = snap;
            }
            Ok(())
        })
    }
}

/// # Safety
/// The arrays must have the lengths given.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        run(
            c,
            "fmi2GetDirectionalDerivative",
            Call::DirectionalDerivative,
            |i| {
                let u = ffi::slice(vUnknown_ref, nUnknown, "vUnknown_ref")?;
                let k = ffi::slice(vKnown_ref, nKnown, "vKnown_ref")?;
                let seed = ffi::slice(dvKnown, nKnown, "dvKnown")?;
                let out = ffi::slice_mut(dvUnknown, nUnknown, "dvUnknown")?;
                out.copy_from_slice(&i.directional_derivative(u, k, seed)?);
                Ok(())
            },
        )
    }
}

// Model Exchange: not supported by this Co-Simulation FMU.

const NOT_ME: &str = "Model Exchange is not supported by this FMU (Co-Simulation only)";

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    unsafe { unsupported(c, "fmi2EnterEventMode", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2NewDiscreteStates(
    c: fmi2Component,
    _eventInfo: *mut fmi2EventInfo,
) -> fmi2Status {
    unsafe { unsupported(c, "fmi2NewDiscreteStates", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    unsafe { unsupported(c, "fmi2EnterContinuousTimeMode", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    _enterEventMode: *mut fmi2Boolean,
    _terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe { unsupported(c, "fmi2CompletedIntegratorStep", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, _time: fmi2Real) -> fmi2Status {
    unsafe { unsupported(c, "fmi2SetTime", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: fmi2Component,
    _x: *const fmi2Real,
    _nx: usize,
) -> fmi2Status {
    unsafe { unsupported(c, "fmi2SetContinuousStates", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDerivatives(
    c: fmi2Component,
    _derivatives: *mut fmi2Real,
    _nx: usize,
) -> fmi2Status {
    unsafe { unsupported(c, "fmi2GetDerivatives", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    _eventIndicators: *mut fmi2Real,
    _ni: usize,
) -> fmi2Status {
    unsafe { unsupported(c, "fmi2GetEventIndicators", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetContinuousStates(
    c: fmi2Component,
    _x: *mut fmi2Real,
    _nx: usize,
) -> fmi2Status {
    unsafe { unsupported(c, "fmi2GetContinuousStates", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    _x_nominal: *mut fmi2Real,
    _nx: usize,
) -> fmi2Status {
    unsafe { unsupported(c, "fmi2GetNominalsOfContinuousStates", NOT_ME) }
}

// Co-Simulation.

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        unsupported(
            c,
            "fmi2SetRealInputDerivatives",
            "input derivatives are not supported (canInterpolateInputs=\"false\")",
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        unsupported(
            c,
            "fmi2GetRealOutputDerivatives",
            "output derivatives are not provided (maxOutputDerivativeOrder=\"0\")",
        )
    }
}

/// # Safety
/// `c` must be NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentCommunicationPoint: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        run_warned(c, "fmi2DoStep", Call::DoStep, |i| {
            i.do_step(currentCommunicationPoint, communicationStepSize)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    unsafe {
        unsupported(
            c,
            "fmi2CancelStep",
            "fmi2DoStep never returns fmi2Pending, so there is nothing to cancel",
        )
    }
}

unsafe fn discard(c: fmi2Component, func: &str, what: &str) -> fmi2Status {
    let ok = unsafe {
        run(c, func, Call::GetStatus, |i| {
            i.log(
                Level::Warning,
                &format!("{func}: {what} is not available: fmi2DoStep is synchronous"),
            );
            Ok(())
        })
    };
    if ok == fmi2OK { fmi2Discard } else { ok }
}

/// # Safety
/// `value` must be writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2Status,
) -> fmi2Status {
    unsafe { discard(c, "fmi2GetStatus", "the status") }
}

/// # Safety
/// `value` must be writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    if s != fmi2LastSuccessfulTime {
        return unsafe { discard(c, "fmi2GetRealStatus", "this status kind") };
    }
    unsafe {
        run(c, "fmi2GetRealStatus", Call::GetStatus, |i| {
            if value.is_null() {
                return Err(arg("argument `value` is NULL"));
            }
            *value = i.time();
            Ok(())
        })
    }
}

/// # Safety
/// `value` must be writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe { discard(c, "fmi2GetIntegerStatus", "the integer status") }
}

/// # Safety
/// `value` must be writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    if s != fmi2Terminated {
        return unsafe { discard(c, "fmi2GetBooleanStatus", "this status kind") };
    }
    unsafe {
        run(c, "fmi2GetBooleanStatus", Call::GetStatus, |_| {
            if value.is_null() {
                return Err(arg("argument `value` is NULL"));
            }
            *value = fmi2False;
            Ok(())
        })
    }
}

/// # Safety
/// `value` must be writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    unsafe { discard(c, "fmi2GetStringStatus", "the string status") }
}

/// Make the next `fmi2DoStep` of `c` panic inside the boundary (tests of the panic guard).
///
/// # Safety
/// `c` must be NULL or a live instance.
#[doc(hidden)]
pub unsafe fn test_panic_on_next_step(c: fmi2Component) {
    if !c.is_null() {
        // SAFETY: a live instance by the caller's contract.
        unsafe { &mut *(c as *mut Instance) }.panic_on_next_step();
    }
}
