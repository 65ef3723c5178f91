//! The native C API (`accpot_*`, header `include/accpot.h`): create a simulation from the
//! defaults, set parameters by their FMU names, initialise, set inputs, step, read outputs, save
//! and restore the state. The conventions (status codes, errors, ownership, threads, panics) are
//! in `docs/c-api.md`.
//!
//! The safety contract of every function is stated in `docs/c-api.md` and the header.
#![allow(clippy::missing_safety_doc)]

use crate::config::{Config, PROBES};
use crate::error::{Error, ErrorKind};
use crate::ffi;
use crate::fmi::variables::{Binding, EnumType, Kind, Table, Value};
use crate::sim::{Inputs, Outputs, Simulation};
use std::ffi::{CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Number of wave probes (`wave.<k>.elevation`, `probe.<k>.y`).
pub const ACCPOT_PROBES: usize = 4;
const _: () = assert!(ACCPOT_PROBES == PROBES);

/// Status of every `accpot_*` function that can fail.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AccpotStatus {
    /// Success.
    AccpotOk = 0,
    /// A NULL pointer, an unknown parameter name or a value of the wrong type.
    AccpotInvalidArgument = 1,
    /// A parameter outside its valid range (reported by `accpot_init`).
    AccpotInvalidParameter = 2,
    /// An offsets file that is missing or malformed.
    AccpotOffsets = 3,
    /// An input that is not finite or not allowed.
    AccpotInvalidInput = 4,
    /// The computation failed (NaN, blow-up, body out of the water).
    AccpotNumerical = 5,
    /// A state blob that is corrupt, truncated or of another configuration or version.
    AccpotState = 6,
    /// A function called in the wrong order (e.g. stepping before `accpot_init`).
    AccpotCallOrder = 7,
    /// A buffer too small; the required size was written.
    AccpotBufferTooSmall = 8,
    /// An internal error (a panic, caught); the handle can only be freed.
    AccpotInternal = 9,
    /// The process cannot reserve the address space the linear algebra needs in this thread
    /// (an address-space limit or strict overcommit); nothing was changed.
    AccpotResources = 10,
}

/// The inputs of a simulation (see `input.*` in the FMU); used where the mode is `input`,
/// external loads on free degrees of freedom. Index 0 sway, 1 heave, 2 roll.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct AccpotInputs {
    /// Position \[m, m, rad].
    pub position: [f64; 3],
    /// Velocity \[m/s, m/s, rad/s].
    pub velocity: [f64; 3],
    /// Acceleration \[m/s2, m/s2, rad/s2].
    pub acceleration: [f64; 3],
    /// External load \[N/m, N/m, N.m/m].
    pub external: [f64; 3],
}

/// All outputs at the current time (see `force.*`, `body.*`, `wave.*` in the FMU). Forces per
/// unit length, earth-fixed axes, moment about the body origin. Index 0 sway, 1 heave, 2 roll.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct AccpotOutputs {
    /// Time \[s].
    pub time: f64,
    /// `force.<dof>.total`.
    pub force_total: [f64; 3],
    /// `force.<dof>.phi_t`.
    pub force_phi_t: [f64; 3],
    /// `force.<dof>.velocity_squared`.
    pub force_velocity_squared: [f64; 3],
    /// `force.<dof>.hydrostatic`.
    pub force_hydrostatic: [f64; 3],
    /// `force.<dof>.memory`.
    pub force_memory: [f64; 3],
    /// `impulsive_added_mass.<i>_<j>`, row i = force, column j = acceleration.
    pub impulsive_added_mass: [[f64; 3]; 3],
    /// `body.<dof>.position`.
    pub position: [f64; 3],
    /// `body.<dof>.velocity`.
    pub velocity: [f64; 3],
    /// `body.<dof>.acceleration`.
    pub acceleration: [f64; 3],
    /// `wave.<k>.elevation`.
    pub probe_elevation: [f64; ACCPOT_PROBES],
}

impl From<&Outputs> for AccpotOutputs {
    fn from(o: &Outputs) -> Self {
        Self {
            time: o.time,
            force_total: o.force_total,
            force_phi_t: o.force_phi_t,
            force_velocity_squared: o.force_velocity_squared,
            force_hydrostatic: o.force_hydrostatic,
            force_memory: o.force_memory,
            impulsive_added_mass: o.impulsive_added_mass,
            position: o.position,
            velocity: o.velocity,
            acceleration: o.acceleration,
            probe_elevation: o.probe_elevation,
        }
    }
}

/// An opaque simulation handle.
pub struct AccpotSim {
    config: Config,
    sim: Option<Simulation>,
    poisoned: bool,
    last_error: CString,
    last_warning: CString,
    warning_count: usize,
}

fn status_of(e: &Error) -> AccpotStatus {
    match e.kind() {
        ErrorKind::InvalidParameter => AccpotStatus::AccpotInvalidParameter,
        ErrorKind::Offsets => AccpotStatus::AccpotOffsets,
        ErrorKind::InvalidInput => AccpotStatus::AccpotInvalidInput,
        ErrorKind::Numerical => AccpotStatus::AccpotNumerical,
        ErrorKind::State => AccpotStatus::AccpotState,
        ErrorKind::CallOrder => AccpotStatus::AccpotCallOrder,
        ErrorKind::Resources => AccpotStatus::AccpotResources,
    }
}

struct Fail(AccpotStatus, String);

impl From<Error> for Fail {
    fn from(e: Error) -> Self {
        Fail(status_of(&e), e.message().to_string())
    }
}

/// A NULL or malformed argument (from the `ffi` helpers) is `AccpotInvalidArgument`.
fn argument(e: Error) -> Fail {
    invalid(e.message())
}

fn invalid(m: impl Into<String>) -> Fail {
    Fail(AccpotStatus::AccpotInvalidArgument, m.into())
}

/// Run `f` on the handle: NULL check, panic boundary, last-error bookkeeping.
unsafe fn with(
    sim: *mut AccpotSim,
    f: impl FnOnce(&mut AccpotSim) -> std::result::Result<(), Fail>,
) -> AccpotStatus {
    if sim.is_null() {
        return AccpotStatus::AccpotInvalidArgument;
    }
    // SAFETY: a non-NULL handle comes from accpot_new and is not used concurrently (docs).
    let s = unsafe { &mut *sim };
    if s.poisoned {
        s.set_error("the handle is unusable after an internal error; free it");
        return AccpotStatus::AccpotInternal;
    }
    match catch_unwind(AssertUnwindSafe(|| f(s))) {
        Ok(Ok(())) => {
            s.last_error = CString::default();
            AccpotStatus::AccpotOk
        }
        Ok(Err(Fail(st, m))) => {
            s.set_error(&m);
            st
        }
        Err(p) => {
            s.poisoned = true;
            s.set_error(&format!(
                "internal error (panic caught): {}",
                ffi::panic_message(&*p)
            ));
            AccpotStatus::AccpotInternal
        }
    }
}

impl AccpotSim {
    fn set_error(&mut self, m: &str) {
        self.last_error = CString::new(m.replace('\0', "")).unwrap_or_default();
    }

    fn running(&mut self) -> std::result::Result<&mut Simulation, Fail> {
        self.sim.as_mut().ok_or_else(|| {
            Fail(
                AccpotStatus::AccpotCallOrder,
                "call accpot_init first".into(),
            )
        })
    }

    fn set(&mut self, name: &str, value: Value) -> std::result::Result<(), Fail> {
        if self.sim.is_some() {
            return Err(Fail(
                AccpotStatus::AccpotCallOrder,
                "parameters can only be set before accpot_init".into(),
            ));
        }
        let v = Table::get()
            .by_name(name)
            .ok_or_else(|| invalid(format!("unknown parameter `{name}`")))?;
        let (Binding::Param(p) | Binding::ItemNumber(p)) = v.binding else {
            return Err(invalid(format!("`{name}` is not a parameter")));
        };
        let value = match (v.kind, value) {
            (Kind::Real, Value::Real(x)) => Value::Real(x),
            (Kind::Integer, Value::Real(x)) if x.fract() == 0.0 && x.abs() < 1e15 => {
                Value::Integer(x as i64)
            }
            (Kind::Enumeration(_), Value::Real(x)) if x.fract() == 0.0 && x.abs() < 1e15 => {
                Value::Integer(x as i64)
            }
            (Kind::Boolean, Value::Real(x)) if x == 0.0 || x == 1.0 => Value::Boolean(x == 1.0),
            (Kind::Enumeration(e), Value::String(s)) => Value::Integer(enum_value(e, name, &s)?),
            (Kind::String, Value::String(s)) => Value::String(s),
            (k, val) => {
                return Err(invalid(format!(
                    "`{name}` is of type {k:?} and cannot take {val:?}"
                )));
            }
        };
        p.set(&mut self.config, name, value)?;
        Ok(())
    }
}

fn enum_value(e: EnumType, name: &str, s: &str) -> std::result::Result<i64, Fail> {
    e.value_of(s).ok_or_else(|| {
        invalid(format!(
            "`{name}` = {s:?} is not one of {}",
            e.items().join(", ")
        ))
    })
}

/// A new simulation handle with the default parameters (the paper's forced heave of the
/// half-submerged circle). Returns NULL only after an internal error. Free with `accpot_free`.
#[unsafe(no_mangle)]
pub extern "C" fn accpot_new() -> *mut AccpotSim {
    catch_unwind(|| {
        Box::into_raw(Box::new(AccpotSim {
            config: Config::default(),
            sim: None,
            poisoned: false,
            last_error: CString::default(),
            last_warning: CString::default(),
            warning_count: 0,
        }))
    })
    .unwrap_or(std::ptr::null_mut())
}

/// Free a handle; NULL is a no-op.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn accpot_free(sim: *mut AccpotSim) {
    if !sim.is_null() {
        // SAFETY: a handle from accpot_new, freed once (docs).
        let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(sim) })));
    }
}

/// Set a numeric parameter by its FMU name (`section.radius`, `mesh.body_panels`, ...). Integers,
/// booleans (0/1) and enumerations (item values from 1) are given as doubles. Before
/// `accpot_init` only; ranges are checked by `accpot_init`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn accpot_set_parameter(
    sim: *mut AccpotSim,
    name: *const c_char,
    value: f64,
) -> AccpotStatus {
    unsafe {
        with(sim, |s| {
            let n = ffi::string(name, "name").map_err(argument)?;
            s.set(&n, Value::Real(value))
        })
    }
}

/// Set a string parameter (`section.offsets_file`, relative to the working directory) or an
/// enumeration by item name (`section.shape` = `"box"`). Before `accpot_init` only.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn accpot_set_parameter_string(
    sim: *mut AccpotSim,
    name: *const c_char,
    value: *const c_char,
) -> AccpotStatus {
    unsafe {
        with(sim, |s| {
            let n = ffi::string(name, "name").map_err(argument)?;
            let v = ffi::string(value, "value").map_err(argument)?;
            s.set(&n, Value::String(v))
        })
    }
}

/// Validate the parameters and build the simulation at t = 0.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn accpot_init(sim: *mut AccpotSim) -> AccpotStatus {
    unsafe {
        with(sim, |s| {
            if s.sim.is_some() {
                return Err(Fail(
                    AccpotStatus::AccpotCallOrder,
                    "accpot_init was already called".into(),
                ));
            }
            s.sim = Some(
                Simulation::new(s.config.clone())
                    .map_err(|e| crate::ffi::initialization_context(e, &s.config))?,
            );
            Ok(())
        })
    }
}

/// Set the inputs (all of them); the outputs at the current time are re-evaluated.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn accpot_set_inputs(
    sim: *mut AccpotSim,
    inputs: *const AccpotInputs,
) -> AccpotStatus {
    unsafe {
        with(sim, |s| {
            if inputs.is_null() {
                return Err(invalid("argument `inputs` is NULL"));
            }
            let i = *inputs;
            s.running()?.set_inputs(Inputs {
                position: i.position,
                velocity: i.velocity,
                acceleration: i.acceleration,
                external: i.external,
            })?;
            Ok(())
        })
    }
}

/// Advance by `step` seconds (internal sub-steps of at most `solver.step`).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn accpot_do_step(sim: *mut AccpotSim, step: f64) -> AccpotStatus {
    unsafe {
        with(sim, |s| {
            if !(step.is_finite() && step > 0.0) {
                return Err(Fail(
                    AccpotStatus::AccpotInvalidInput,
                    format!("step = {step} must be finite and > 0"),
                ));
            }
            let sim = s.running()?;
            let t = sim.time() + step;
            let result = sim.step_to(t);
            let warnings = sim.take_warnings();
            if !warnings.is_empty() {
                s.warning_count += warnings.len();
                let text = warnings.join("\n").replace('\0', "");
                s.last_warning = CString::new(text).unwrap_or_default();
            }
            result?;
            Ok(())
        })
    }
}

/// Copy the outputs at the current time into `*out` (written only on success).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn accpot_get_outputs(
    sim: *mut AccpotSim,
    out: *mut AccpotOutputs,
) -> AccpotStatus {
    unsafe {
        with(sim, |s| {
            if out.is_null() {
                return Err(invalid("argument `out` is NULL"));
            }
            *out = AccpotOutputs::from(s.running()?.outputs());
            Ok(())
        })
    }
}

/// Read one output by its FMU name (`force.heave.total`, ...) into `*value`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn accpot_get_output(
    sim: *mut AccpotSim,
    name: *const c_char,
    value: *mut f64,
) -> AccpotStatus {
    unsafe {
        with(sim, |s| {
            let n = ffi::string(name, "name").map_err(argument)?;
            if value.is_null() {
                return Err(invalid("argument `value` is NULL"));
            }
            let v = Table::get()
                .by_name(&n)
                .ok_or_else(|| invalid(format!("unknown output `{n}`")))?;
            let Binding::Output(o) = v.binding else {
                return Err(invalid(format!("`{n}` is not an output")));
            };
            *value = o.get(s.running()?.outputs());
            Ok(())
        })
    }
}

/// The message of the last failed call on `sim` ("" after a success); valid until the next call
/// on `sim`. NULL gives "".
#[unsafe(no_mangle)]
pub unsafe extern "C" fn accpot_last_error(sim: *const AccpotSim) -> *const c_char {
    if sim.is_null() {
        return c"".as_ptr();
    }
    // SAFETY: a live handle (docs).
    unsafe { &*sim }.last_error.as_ptr()
}

/// The warnings of the latest `accpot_do_step` that left any, one per line ("" if there was
/// none): kinematic inputs of a degree of freedom in input mode that are not the motion of one
/// body (judged when `accpot_do_step` leaves a communication point, against the inputs the
/// previous step left from; reported once per degree of freedom, and the step goes on and
/// returns as without it). Valid until the next warning or `accpot_free`. NULL gives "".
#[unsafe(no_mangle)]
pub unsafe extern "C" fn accpot_last_warning(sim: *const AccpotSim) -> *const c_char {
    if sim.is_null() {
        return c"".as_ptr();
    }
    // SAFETY: a live handle (docs).
    unsafe { &*sim }.last_warning.as_ptr()
}

/// The number of warnings `sim` has left since `accpot_new` (each a line of
/// `accpot_last_warning` when it came): a host that reports them compares it with the count it
/// saw last, and reads `accpot_last_warning` when it grew. NULL gives 0.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn accpot_warning_count(sim: *const AccpotSim) -> usize {
    if sim.is_null() {
        return 0;
    }
    // SAFETY: a live handle (docs).
    unsafe { &*sim }.warning_count
}

/// Serialize the state into `buf` of `capacity` bytes and write its size to `*size`. With a
/// too small (or NULL with capacity 0) buffer, writes the size and returns
/// `AccpotBufferTooSmall`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn accpot_save_state(
    sim: *mut AccpotSim,
    buf: *mut u8,
    capacity: usize,
    size: *mut usize,
) -> AccpotStatus {
    unsafe {
        with(sim, |s| {
            if size.is_null() {
                return Err(invalid("argument `size` is NULL"));
            }
            let blob = s.running()?.save_state();
            *size = blob.len();
            if capacity < blob.len() {
                return Err(Fail(
                    AccpotStatus::AccpotBufferTooSmall,
                    format!(
                        "the state needs {} bytes, the buffer has {capacity}",
                        blob.len()
                    ),
                ));
            }
            ffi::slice_mut(buf, blob.len(), "buf")
                .map_err(argument)?
                .copy_from_slice(&blob);
            Ok(())
        })
    }
}

/// Restore a state written by `accpot_save_state` of a simulation with the same parameters.
/// A corrupt blob is rejected and leaves the simulation unchanged.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn accpot_restore_state(
    sim: *mut AccpotSim,
    buf: *const u8,
    size: usize,
) -> AccpotStatus {
    unsafe {
        with(sim, |s| {
            let blob = ffi::slice(buf, size, "buf").map_err(argument)?;
            s.running()?.restore_state(blob)?;
            Ok(())
        })
    }
}

/// The current simulation time \[s] (0 before `accpot_init`, NaN for NULL).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn accpot_time(sim: *const AccpotSim) -> f64 {
    if sim.is_null() {
        return f64::NAN;
    }
    // SAFETY: a live handle (docs).
    unsafe { &*sim }.sim.as_ref().map_or(0.0, Simulation::time)
}

/// The library version, e.g. "0.1.0" (static storage).
#[unsafe(no_mangle)]
pub extern "C" fn accpot_version() -> *const c_char {
    const V: &str = concat!(env!("CARGO_PKG_VERSION"), "\0");
    V.as_ptr().cast()
}
