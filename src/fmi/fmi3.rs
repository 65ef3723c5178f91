//! The FMI 3.0 C functions: every function of `fmi3Functions.h`.
//!
//! Each export checks its pointers and lengths, makes one call into [`Instance`] through
//! [`Instance::call`] (mode check, panic boundary, error logging) and returns the status. Model
//! Exchange, Scheduled Execution, clocks, event mode and configuration mode are not supported:
//! those functions return `fmi3Error` after logging why.
//!
//! The safety contract of every export is the one the FMI 3.0 standard states for it.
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
use std::ffi::{CString, c_char, c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
pub type fmi3Boolean = bool;
pub type fmi3Char = c_char;
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
pub type fmi3Clock = bool;

pub type fmi3Status = c_int;
pub const fmi3OK: fmi3Status = 0;
pub const fmi3Warning: fmi3Status = 1;
pub const fmi3Discard: fmi3Status = 2;
pub const fmi3Error: fmi3Status = 3;
pub const fmi3Fatal: fmi3Status = 4;

pub type fmi3DependencyKind = c_int;
pub const fmi3Independent: fmi3DependencyKind = 0;
pub const fmi3Constant: fmi3DependencyKind = 1;
pub const fmi3Fixed: fmi3DependencyKind = 2;
pub const fmi3Tunable: fmi3DependencyKind = 3;
pub const fmi3Discrete: fmi3DependencyKind = 4;
pub const fmi3Dependent: fmi3DependencyKind = 5;

pub type fmi3IntervalQualifier = c_int;

pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

struct HostLogger {
    f: fmi3LogMessageCallback,
    env: fmi3InstanceEnvironment,
}

// SAFETY: the environment pointer is only handed back to the host's callback, which FMI requires
// to be callable from whichever thread the host uses for the instance.
unsafe impl Send for HostLogger {}

impl HostLogger {
    fn emit(&self, level: Level, category: &str, message: &str) {
        let Some(f) = self.f else { return };
        let status = match level {
            Level::Info => fmi3OK,
            Level::Warning => fmi3Warning,
            Level::Error => fmi3Error,
        };
        let cat = CString::new(category.replace('\0', "")).unwrap_or_default();
        let msg = CString::new(message.replace('\0', "")).unwrap_or_default();
        // SAFETY: the host's callback with its own environment and valid C strings.
        unsafe { f(self.env, status, cat.as_ptr(), msg.as_ptr()) };
    }
}

unsafe fn run(
    c: fmi3Instance,
    func: &str,
    call: Call,
    f: impl FnOnce(&mut Instance) -> Result<()>,
) -> fmi3Status {
    unsafe { run_warned(c, func, call, |i| f(i).map(|()| false)) }
}

/// [`run`] for a function that may succeed with warnings (`f` returns whether it logged any):
/// `fmi3Warning` then.
unsafe fn run_warned(
    c: fmi3Instance,
    func: &str,
    call: Call,
    f: impl FnOnce(&mut Instance) -> Result<bool>,
) -> fmi3Status {
    if c.is_null() {
        return fmi3Error;
    }
    // SAFETY: a non-NULL instance is a pointer returned by fmi3InstantiateCoSimulation and not
    // yet freed; FMI forbids concurrent calls on one instance.
    let inst = unsafe { &mut *(c as *mut Instance) };
    match inst.call(func, call, f) {
        Some(false) => fmi3OK,
        Some(true) => fmi3Warning,
        None => fmi3Error,
    }
}

/// A function for a capability the FMU does not have: log why, return `fmi3Error`.
unsafe fn unsupported(c: fmi3Instance, func: &str, why: &str) -> fmi3Status {
    if !c.is_null() {
        // SAFETY: as in `run`.
        let inst = unsafe { &*(c as *mut Instance) };
        inst.log(Level::Error, &format!("{func}: {why}"));
    }
    fmi3Error
}

fn arg(m: &str) -> Error {
    Error::new(ErrorKind::InvalidInput, m)
}

fn check_n(nvr: usize, nvalues: usize) -> Result<()> {
    if nvr != nvalues {
        return Err(arg(&format!(
            "nValues = {nvalues} but nValueReferences = {nvr} (all variables are scalars)"
        )));
    }
    Ok(())
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    unsafe {
        run(c, "fmi3SetDebugLogging", Call::SetDebugLogging, |i| {
            let cats = ffi::slice(categories, nCategories, "categories")?
                .iter()
                .map(|&p| ffi::string(p, "categories[i]"))
                .collect::<Result<Vec<_>>>()?;
            i.set_debug_logging(loggingOn, &cats)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    _instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    let l = HostLogger {
        f: logMessage,
        env: instanceEnvironment,
    };
    l.emit(
        Level::Error,
        "logStatusError",
        "fmi3InstantiateModelExchange: this FMU supports Co-Simulation only",
    );
    std::ptr::null_mut()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    _earlyReturnAllowed: fmi3Boolean,
    _requiredIntermediateVariables: *const fmi3ValueReference,
    _nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let r = catch_unwind(AssertUnwindSafe(|| {
        let logger = HostLogger {
            f: logMessage,
            env: instanceEnvironment,
        };
        let fail = |m: &str| {
            logger.emit(
                Level::Error,
                "logStatusError",
                &format!("fmi3InstantiateCoSimulation: {m}"),
            );
            std::ptr::null_mut()
        };
        let Some(name) = (unsafe { ffi::opt_string(instanceName) }).filter(|n| !n.is_empty())
        else {
            return fail("instanceName is NULL or empty");
        };
        let Some(token) = (unsafe { ffi::opt_string(instantiationToken) }) else {
            return fail("instantiationToken is NULL");
        };
        if eventModeUsed {
            return fail(
                "eventModeUsed = true, but this FMU has no event mode (hasEventMode=\"false\")",
            );
        }
        let resources = unsafe { ffi::opt_string(resourcePath) }
            .filter(|p| !p.is_empty())
            .map(PathBuf::from);
        let log: super::instance::Logger = Box::new(move |l, cat, m| logger.emit(l, cat, m));
        match Instance::new(&name, &token, resources, log, loggingOn) {
            Ok(i) => Box::into_raw(Box::new(i)) as fmi3Instance,
            Err(_) => std::ptr::null_mut(),
        }
    }));
    r.unwrap_or(std::ptr::null_mut())
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _clockUpdate: fmi3ClockUpdateCallback,
    _lockPreemption: fmi3LockPreemptionCallback,
    _unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    let l = HostLogger {
        f: logMessage,
        env: instanceEnvironment,
    };
    l.emit(
        Level::Error,
        "logStatusError",
        "fmi3InstantiateScheduledExecution: this FMU supports Co-Simulation only",
    );
    std::ptr::null_mut()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: a pointer from fmi3InstantiateCoSimulation, freed exactly once here.
        drop(unsafe { Box::from_raw(c as *mut Instance) });
    }));
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: fmi3Instance,
    _toleranceDefined: fmi3Boolean,
    _tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    let stop = stopTimeDefined.then_some(stopTime);
    unsafe {
        run(
            c,
            "fmi3EnterInitializationMode",
            Call::EnterInitializationMode,
            |i| {
                i.setup_experiment(startTime, stop)?;
                i.enter_initialization_mode()
            },
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
    unsafe {
        run(
            c,
            "fmi3ExitInitializationMode",
            Call::ExitInitializationMode,
            |i| i.exit_initialization_mode(),
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
    unsafe {
        unsupported(
            c,
            "fmi3EnterEventMode",
            "this FMU has no event mode (hasEventMode=\"false\")",
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
    unsafe { run(c, "fmi3Terminate", Call::Terminate, |i| i.terminate()) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
    unsafe { run(c, "fmi3Reset", Call::Reset, |i| i.reset()) }
}

#[allow(clippy::too_many_arguments)]
unsafe fn get<T>(
    c: fmi3Instance,
    func: &str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut T,
    nvalues: usize,
    access: Access,
    conv: impl Fn(Value, &mut Instance) -> T,
) -> fmi3Status {
    unsafe {
        run(c, func, Call::Get, |i| {
            check_n(nvr, nvalues)?;
            let vrs = ffi::slice(vr, nvr, "valueReferences")?;
            let out = ffi::slice_mut(value, nvalues, "values")?;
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

#[allow(clippy::too_many_arguments)]
unsafe fn set<T: Copy>(
    c: fmi3Instance,
    func: &str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const T,
    nvalues: usize,
    access: Access,
    conv: impl Fn(T) -> Result<Value>,
) -> fmi3Status {
    unsafe {
        run(c, func, Call::Set, |i| {
            check_n(nvr, nvalues)?;
            let vrs = ffi::slice(vr, nvr, "valueReferences")?;
            let values = ffi::slice(value, nvalues, "values")?
                .iter()
                .map(|&v| conv(v))
                .collect::<Result<Vec<_>>>()?;
            i.set(vrs, values, access)
        })
    }
}

// Types the model has no variable of: empty calls succeed, any value reference is an error.
// Written out (not generated by a macro) so that cbindgen sees them for the signature check.

#[allow(clippy::too_many_arguments)]
unsafe fn absent_get<T: Default>(
    c: fmi3Instance,
    func: &str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut T,
    nvalues: usize,
    name: &'static str,
) -> fmi3Status {
    unsafe {
        get(
            c,
            func,
            vr,
            nvr,
            value,
            nvalues,
            Access::None(name),
            |_, _| T::default(),
        )
    }
}

#[allow(clippy::too_many_arguments)]
unsafe fn absent_set<T: Copy>(
    c: fmi3Instance,
    func: &str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const T,
    nvalues: usize,
    name: &'static str,
) -> fmi3Status {
    unsafe {
        set(c, func, vr, nvr, value, nvalues, Access::None(name), |_| {
            Err(arg("no variable of this type"))
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat32(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3Float32,
    nvalues: usize,
) -> fmi3Status {
    unsafe { absent_get(c, "fmi3GetFloat32", vr, nvr, value, nvalues, "Float32") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat32(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3Float32,
    nvalues: usize,
) -> fmi3Status {
    unsafe { absent_set(c, "fmi3SetFloat32", vr, nvr, value, nvalues, "Float32") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt8(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3Int8,
    nvalues: usize,
) -> fmi3Status {
    unsafe { absent_get(c, "fmi3GetInt8", vr, nvr, value, nvalues, "Int8") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt8(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3Int8,
    nvalues: usize,
) -> fmi3Status {
    unsafe { absent_set(c, "fmi3SetInt8", vr, nvr, value, nvalues, "Int8") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt8(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3UInt8,
    nvalues: usize,
) -> fmi3Status {
    unsafe { absent_get(c, "fmi3GetUInt8", vr, nvr, value, nvalues, "UInt8") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt8(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3UInt8,
    nvalues: usize,
) -> fmi3Status {
    unsafe { absent_set(c, "fmi3SetUInt8", vr, nvr, value, nvalues, "UInt8") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt16(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3Int16,
    nvalues: usize,
) -> fmi3Status {
    unsafe { absent_get(c, "fmi3GetInt16", vr, nvr, value, nvalues, "Int16") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt16(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3Int16,
    nvalues: usize,
) -> fmi3Status {
    unsafe { absent_set(c, "fmi3SetInt16", vr, nvr, value, nvalues, "Int16") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt16(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3UInt16,
    nvalues: usize,
) -> fmi3Status {
    unsafe { absent_get(c, "fmi3GetUInt16", vr, nvr, value, nvalues, "UInt16") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt16(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3UInt16,
    nvalues: usize,
) -> fmi3Status {
    unsafe { absent_set(c, "fmi3SetUInt16", vr, nvr, value, nvalues, "UInt16") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt32(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3UInt32,
    nvalues: usize,
) -> fmi3Status {
    unsafe { absent_get(c, "fmi3GetUInt32", vr, nvr, value, nvalues, "UInt32") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt32(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3UInt32,
    nvalues: usize,
) -> fmi3Status {
    unsafe { absent_set(c, "fmi3SetUInt32", vr, nvr, value, nvalues, "UInt32") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetUInt64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3UInt64,
    nvalues: usize,
) -> fmi3Status {
    unsafe { absent_get(c, "fmi3GetUInt64", vr, nvr, value, nvalues, "UInt64") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetUInt64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3UInt64,
    nvalues: usize,
) -> fmi3Status {
    unsafe { absent_set(c, "fmi3SetUInt64", vr, nvr, value, nvalues, "UInt64") }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3Float64,
    nvalues: usize,
) -> fmi3Status {
    unsafe {
        get(
            c,
            "fmi3GetFloat64",
            vr,
            nvr,
            value,
            nvalues,
            Access::Real,
            |v, _| match v {
                Value::Real(x) => x,
                _ => f64::NAN,
            },
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3Float64,
    nvalues: usize,
) -> fmi3Status {
    unsafe {
        set(
            c,
            "fmi3SetFloat64",
            vr,
            nvr,
            value,
            nvalues,
            Access::Real,
            |v| Ok(Value::Real(v)),
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt32(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3Int32,
    nvalues: usize,
) -> fmi3Status {
    unsafe {
        get(
            c,
            "fmi3GetInt32",
            vr,
            nvr,
            value,
            nvalues,
            Access::Int32,
            |v, _| match v {
                Value::Integer(x) => x as i32,
                _ => 0,
            },
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt32(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3Int32,
    nvalues: usize,
) -> fmi3Status {
    unsafe {
        set(
            c,
            "fmi3SetInt32",
            vr,
            nvr,
            value,
            nvalues,
            Access::Int32,
            |v| Ok(Value::Integer(v.into())),
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3Int64,
    nvalues: usize,
) -> fmi3Status {
    unsafe {
        get(
            c,
            "fmi3GetInt64",
            vr,
            nvr,
            value,
            nvalues,
            Access::Int64,
            |v, _| match v {
                Value::Integer(x) => x,
                _ => 0,
            },
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3Int64,
    nvalues: usize,
) -> fmi3Status {
    unsafe {
        set(
            c,
            "fmi3SetInt64",
            vr,
            nvr,
            value,
            nvalues,
            Access::Int64,
            |v| Ok(Value::Integer(v)),
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBoolean(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3Boolean,
    nvalues: usize,
) -> fmi3Status {
    unsafe {
        get(
            c,
            "fmi3GetBoolean",
            vr,
            nvr,
            value,
            nvalues,
            Access::Boolean,
            |v, _| matches!(v, Value::Boolean(true)),
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBoolean(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3Boolean,
    nvalues: usize,
) -> fmi3Status {
    // Read as bytes: a C bool other than 0/1 must not become an invalid Rust bool.
    let bytes = value as *const u8;
    unsafe {
        set(
            c,
            "fmi3SetBoolean",
            vr,
            nvr,
            bytes,
            nvalues,
            Access::Boolean,
            |v| Ok(Value::Boolean(v != 0)),
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetString(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut fmi3String,
    nvalues: usize,
) -> fmi3Status {
    unsafe {
        get(
            c,
            "fmi3GetString",
            vr,
            nvr,
            value,
            nvalues,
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

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetString(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const fmi3String,
    nvalues: usize,
) -> fmi3Status {
    unsafe {
        set(
            c,
            "fmi3SetString",
            vr,
            nvr,
            value,
            nvalues,
            Access::String,
            |v| Ok(Value::String(ffi::string(v, "values[i]")?)),
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBinary(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    _valueSizes: *mut usize,
    value: *mut fmi3Binary,
    nvalues: usize,
) -> fmi3Status {
    unsafe {
        get(
            c,
            "fmi3GetBinary",
            vr,
            nvr,
            value,
            nvalues,
            Access::None("Binary"),
            |_, _| std::ptr::null(),
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBinary(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    _valueSizes: *const usize,
    value: *const fmi3Binary,
    nvalues: usize,
) -> fmi3Status {
    unsafe {
        set(
            c,
            "fmi3SetBinary",
            vr,
            nvr,
            value,
            nvalues,
            Access::None("Binary"),
            |_| Err(arg("no Binary variables")),
        )
    }
}

const NO_CLOCKS: &str = "this FMU has no clocks";

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetClock(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _values: *mut fmi3Clock,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3GetClock", NO_CLOCKS) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetClock(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _values: *const fmi3Clock,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3SetClock", NO_CLOCKS) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    c: fmi3Instance,
    vr: fmi3ValueReference,
    nDependencies: *mut usize,
) -> fmi3Status {
    unsafe {
        run(
            c,
            "fmi3GetNumberOfVariableDependencies",
            Call::Dependencies,
            |i| {
                if nDependencies.is_null() {
                    return Err(arg("argument `nDependencies` is NULL"));
                }
                *nDependencies = i.dependencies(vr)?.len();
                Ok(())
            },
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    c: fmi3Instance,
    dependent: fmi3ValueReference,
    elementIndicesOfDependent: *mut usize,
    independents: *mut fmi3ValueReference,
    elementIndicesOfIndependents: *mut usize,
    dependencyKinds: *mut fmi3DependencyKind,
    nDependencies: usize,
) -> fmi3Status {
    unsafe {
        run(c, "fmi3GetVariableDependencies", Call::Dependencies, |i| {
            let deps = i.dependencies(dependent)?;
            if deps.len() != nDependencies {
                return Err(arg(&format!(
                    "nDependencies = {nDependencies}, but the variable has {}",
                    deps.len()
                )));
            }
            let e1 = ffi::slice_mut(
                elementIndicesOfDependent,
                nDependencies,
                "elementIndicesOfDependent",
            )?;
            let ind = ffi::slice_mut(independents, nDependencies, "independents")?;
            let e2 = ffi::slice_mut(
                elementIndicesOfIndependents,
                nDependencies,
                "elementIndicesOfIndependents",
            )?;
            let kinds = ffi::slice_mut(dependencyKinds, nDependencies, "dependencyKinds")?;
            for (k, vr) in deps.into_iter().enumerate() {
                e1[k] = 0;
                ind[k] = vr;
                e2[k] = 0;
                kinds[k] = fmi3Dependent;
            }
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFMUState(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    unsafe {
        run(c, "fmi3GetFMUState", Call::GetState, |i| {
            if state.is_null() {
                return Err(arg("argument `FMUState` is NULL"));
            }
            let snap = i.snapshot()?;
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snap)) as fmi3FMUState;
            } else {
                *(*state as *mut Snapshot) = snap;
            }
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFMUState(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    unsafe {
        run(c, "fmi3SetFMUState", Call::SetState, |i| {
            if state.is_null() {
                return Err(arg("argument `FMUState` is NULL"));
            }
            i.restore(&*(state as *const Snapshot))
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeFMUState(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    unsafe {
        run(c, "fmi3FreeFMUState", Call::FreeState, |_| {
            if state.is_null() {
                return Err(arg("argument `FMUState` is NULL"));
            }
            if !(*state).is_null() {
                drop(Box::from_raw(*state as *mut Snapshot));
                *state = std::ptr::null_mut();
            }
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    unsafe {
        run(c, "fmi3SerializedFMUStateSize", Call::Serialize, |i| {
            if state.is_null() || size.is_null() {
                return Err(arg("argument `FMUState` or `size` is NULL"));
            }
            *size = i.serialize(&mut *(state as *mut Snapshot)).len();
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    c: fmi3Instance,
    state: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    unsafe {
        run(c, "fmi3SerializeFMUState", Call::Serialize, |i| {
            if state.is_null() {
                return Err(arg("argument `FMUState` is NULL"));
            }
            let blob = i.serialize(&mut *(state as *mut Snapshot));
            if size != blob.len() {
                return Err(arg(&format!(
                    "size is {size}, the serialized state has {} bytes",
                    blob.len()
                )));
            }
            ffi::slice_mut(serializedState, size, "serializedState")?.copy_from_slice(blob);
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    c: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    unsafe {
        run(c, "fmi3DeserializeFMUState", Call::Deserialize, |i| {
            if state.is_null() {
                return Err(arg("argument `FMUState` is NULL"));
            }
            let snap = i.deserialize(ffi::slice(serializedState, size, "serializedState")?)?;
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snap)) as fmi3FMUState;
            } else {
                *(*state as *mut Snapshot) = snap;
            }
            Ok(())
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    c: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    unsafe {
        run(
            c,
            "fmi3GetDirectionalDerivative",
            Call::DirectionalDerivative,
            |i| {
                if nSeed != nKnowns || nSensitivity != nUnknowns {
                    return Err(arg(&format!(
                        "nSeed = {nSeed} must equal nKnowns = {nKnowns} and nSensitivity = {nSensitivity} nUnknowns = {nUnknowns}"
                    )));
                }
                let u = ffi::slice(unknowns, nUnknowns, "unknowns")?;
                let k = ffi::slice(knowns, nKnowns, "knowns")?;
                let s = ffi::slice(seed, nSeed, "seed")?;
                let out = ffi::slice_mut(sensitivity, nSensitivity, "sensitivity")?;
                out.copy_from_slice(&i.directional_derivative(u, k, s)?);
                Ok(())
            },
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    c: fmi3Instance,
    _unknowns: *const fmi3ValueReference,
    _nUnknowns: usize,
    _knowns: *const fmi3ValueReference,
    _nKnowns: usize,
    _seed: *const fmi3Float64,
    _nSeed: usize,
    _sensitivity: *mut fmi3Float64,
    _nSensitivity: usize,
) -> fmi3Status {
    unsafe {
        unsupported(
            c,
            "fmi3GetAdjointDerivative",
            "adjoint derivatives are not provided (providesAdjointDerivatives=\"false\")",
        )
    }
}

const NO_CONFIG: &str = "this FMU has no structural parameters (no configuration mode)";

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: fmi3Instance) -> fmi3Status {
    unsafe { unsupported(c, "fmi3EnterConfigurationMode", NO_CONFIG) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: fmi3Instance) -> fmi3Status {
    unsafe { unsupported(c, "fmi3ExitConfigurationMode", NO_CONFIG) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetIntervalDecimal(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _intervals: *mut fmi3Float64,
    _qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3GetIntervalDecimal", NO_CLOCKS) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetIntervalFraction(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _counters: *mut fmi3UInt64,
    _resolutions: *mut fmi3UInt64,
    _qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3GetIntervalFraction", NO_CLOCKS) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetShiftDecimal(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _shifts: *mut fmi3Float64,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3GetShiftDecimal", NO_CLOCKS) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetShiftFraction(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _counters: *mut fmi3UInt64,
    _resolutions: *mut fmi3UInt64,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3GetShiftFraction", NO_CLOCKS) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetIntervalDecimal(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _intervals: *const fmi3Float64,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3SetIntervalDecimal", NO_CLOCKS) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetIntervalFraction(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _counters: *const fmi3UInt64,
    _resolutions: *const fmi3UInt64,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3SetIntervalFraction", NO_CLOCKS) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetShiftDecimal(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _shifts: *const fmi3Float64,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3SetShiftDecimal", NO_CLOCKS) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetShiftFraction(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _counters: *const fmi3UInt64,
    _resolutions: *const fmi3UInt64,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3SetShiftFraction", NO_CLOCKS) }
}

const NO_EVENTS: &str = "this FMU has no event mode and no discrete states";

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: fmi3Instance) -> fmi3Status {
    unsafe { unsupported(c, "fmi3EvaluateDiscreteStates", NO_EVENTS) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    c: fmi3Instance,
    _discreteStatesNeedUpdate: *mut fmi3Boolean,
    _terminateSimulation: *mut fmi3Boolean,
    _nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    _valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    _nextEventTimeDefined: *mut fmi3Boolean,
    _nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3UpdateDiscreteStates", NO_EVENTS) }
}

const NOT_ME: &str = "Model Exchange is not supported by this FMU (Co-Simulation only)";

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status {
    unsafe { unsupported(c, "fmi3EnterContinuousTimeMode", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    c: fmi3Instance,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    _enterEventMode: *mut fmi3Boolean,
    _terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3CompletedIntegratorStep", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetTime(c: fmi3Instance, _time: fmi3Float64) -> fmi3Status {
    unsafe { unsupported(c, "fmi3SetTime", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    c: fmi3Instance,
    _x: *const fmi3Float64,
    _nx: usize,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3SetContinuousStates", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    c: fmi3Instance,
    _d: *mut fmi3Float64,
    _nx: usize,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3GetContinuousStateDerivatives", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    c: fmi3Instance,
    _e: *mut fmi3Float64,
    _n: usize,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3GetEventIndicators", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    c: fmi3Instance,
    _x: *mut fmi3Float64,
    _nx: usize,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3GetContinuousStates", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    c: fmi3Instance,
    _n: *mut fmi3Float64,
    _nx: usize,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3GetNominalsOfContinuousStates", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    c: fmi3Instance,
    _n: *mut usize,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3GetNumberOfEventIndicators", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    c: fmi3Instance,
    _n: *mut usize,
) -> fmi3Status {
    unsafe { unsupported(c, "fmi3GetNumberOfContinuousStates", NOT_ME) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status {
    unsafe {
        unsupported(
            c,
            "fmi3EnterStepMode",
            "without event mode the instance is in step mode after fmi3ExitInitializationMode",
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    _nvr: usize,
    _orders: *const fmi3Int32,
    _values: *mut fmi3Float64,
    _nValues: usize,
) -> fmi3Status {
    unsafe {
        unsupported(
            c,
            "fmi3GetOutputDerivatives",
            "output derivatives are not provided (maxOutputDerivativeOrder=\"0\")",
        )
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DoStep(
    c: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    unsafe {
        run_warned(c, "fmi3DoStep", Call::DoStep, |i| {
            let r = i.do_step(currentCommunicationPoint, communicationStepSize);
            ffi::write(eventHandlingNeeded, false);
            ffi::write(terminateSimulation, false);
            ffi::write(earlyReturn, false);
            ffi::write(lastSuccessfulTime, i.time());
            r
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ActivateModelPartition(
    c: fmi3Instance,
    _clockReference: fmi3ValueReference,
    _activationTime: fmi3Float64,
) -> fmi3Status {
    unsafe {
        unsupported(
            c,
            "fmi3ActivateModelPartition",
            "Scheduled Execution is not supported by this FMU",
        )
    }
}

/// Make the next `fmi3DoStep` of `c` panic inside the boundary (tests of the panic guard).
///
/// # Safety
/// `c` must be NULL or a live instance.
#[doc(hidden)]
pub unsafe fn test_panic_on_next_step(c: fmi3Instance) {
    if !c.is_null() {
        // SAFETY: a live instance by the caller's contract.
        unsafe { &mut *(c as *mut Instance) }.panic_on_next_step();
    }
}
