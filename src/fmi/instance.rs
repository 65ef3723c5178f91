//! The FMI-independent instance: call-sequence state machine, variable access through the table,
//! sub-stepped communication steps, FMU states and their serialization.
//!
//! The FMI 2 and FMI 3 glue converts C arguments and calls [`Instance::call`], which checks the
//! mode against the function's allowed set, catches panics and logs every error through the
//! host's logger. Model code never sees FMI types.

use super::variables::{Binding, Causality, InputField, Kind, Param, Table, Value, fnv1a};
use crate::config::{Config, MotionMode, SectionShape};
use crate::error::{Error, ErrorKind, Result};
use crate::sim::{Inputs, Simulation};
use std::ffi::CString;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// Severity of a log message; the glue maps it to `fmi2Status` / `fmi3Status`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Informational (category `logEvents`).
    Info,
    /// A warning (category `logStatusWarning`).
    Warning,
    /// An error (category `logStatusError`, always reported).
    Error,
}

/// The host's logger: `(level, category, message)`.
pub type Logger = Box<dyn Fn(Level, &str, &str) + Send>;

/// The mode of an instance (the FMI state machine).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// After instantiation or reset.
    Instantiated = 1,
    /// Between enter and exit of initialization mode.
    InitializationMode = 2,
    /// Stepping.
    StepMode = 4,
    /// After terminate.
    Terminated = 8,
    /// After an error that may have left the simulation inconsistent: only getters, setting a
    /// saved FMU state, reset and free are allowed.
    Error = 16,
    /// After a caught panic: only reset and free are allowed.
    Poisoned = 32,
}

const I: u8 = Mode::Instantiated as u8;
const N: u8 = Mode::InitializationMode as u8;
const S: u8 = Mode::StepMode as u8;
const T: u8 = Mode::Terminated as u8;
const E: u8 = Mode::Error as u8;
const P: u8 = Mode::Poisoned as u8;

/// The functions of the instance layer, each with its set of allowed modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum Call {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    Get,
    Set,
    DoStep,
    GetState,
    SetState,
    FreeState,
    Serialize,
    Deserialize,
    DirectionalDerivative,
    GetStatus,
    Dependencies,
}

impl Call {
    /// The modes in which the call is allowed, as a bit mask of [`Mode`] values.
    pub fn allowed(self) -> u8 {
        match self {
            Call::SetDebugLogging => I | N | S | T | E,
            Call::SetupExperiment | Call::EnterInitializationMode => I,
            Call::ExitInitializationMode => N,
            Call::Terminate | Call::DoStep => S,
            Call::Reset | Call::FreeState => I | N | S | T | E | P,
            Call::Get => N | S | T | E,
            Call::Set => I | N | S,
            Call::GetState => I | N | S | T,
            Call::SetState | Call::Serialize | Call::Deserialize => I | N | S | T | E,
            Call::DirectionalDerivative => N | S,
            Call::GetStatus => S | T | E,
            Call::Dependencies => I | N | S | T,
        }
    }
}

/// Which FMI types a typed getter/setter accesses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    /// Real / Float64.
    Real,
    /// FMI 2 Integer: integers and enumerations.
    Fmi2Integer,
    /// FMI 3 Int32: integers.
    Int32,
    /// FMI 3 Int64: enumerations.
    Int64,
    /// Boolean.
    Boolean,
    /// String.
    String,
    /// An FMI 3 type the model has no variable of (Float32, Int8, Binary, ...).
    None(&'static str),
}

impl Access {
    fn accepts(self, k: Kind) -> bool {
        matches!(
            (self, k),
            (Access::Real, Kind::Real)
                | (Access::Fmi2Integer, Kind::Integer | Kind::Enumeration(_))
                | (Access::Int32, Kind::Integer)
                | (Access::Int64, Kind::Enumeration(_))
                | (Access::Boolean, Kind::Boolean)
                | (Access::String, Kind::String)
        )
    }

    fn name(self) -> &'static str {
        match self {
            Access::Real => "Real/Float64",
            Access::Fmi2Integer => "Integer",
            Access::Int32 => "Int32",
            Access::Int64 => "Int64 (enumeration)",
            Access::Boolean => "Boolean",
            Access::String => "String",
            Access::None(n) => n,
        }
    }
}

/// Everything that makes up the state of an instance, for `Get/SetFMUstate`.
#[derive(Debug, Clone)]
pub struct Snapshot {
    mode: Mode,
    config: Config,
    inputs: Inputs,
    start_time: f64,
    stop_time: Option<f64>,
    time: f64,
    sim: Option<Simulation>,
    blob: Option<Vec<u8>>,
}

const STATE_MAGIC: &[u8; 8] = b"ACCPOTFU";
const STATE_VERSION: u32 = 1;

/// One FMU instance.
pub struct Instance {
    name: String,
    resources: Option<PathBuf>,
    logger: Logger,
    logging_on: bool,
    categories: [bool; 3],
    mode: Mode,
    config: Config,
    inputs: Inputs,
    pending_inputs: bool,
    sim: Option<Simulation>,
    sim_stale: bool,
    start_time: f64,
    stop_time: Option<f64>,
    time: f64,
    panic_on_next_step: bool,
    /// Strings handed out by the last string getter; valid until the next call.
    pub strings: Vec<CString>,
}

fn err(kind: ErrorKind, m: impl Into<String>) -> Error {
    Error::new(kind, m)
}

fn order(m: impl Into<String>) -> Error {
    err(ErrorKind::CallOrder, m)
}

impl Instance {
    /// A new instance. `token` must equal the model's instantiation token; `resources` is the
    /// resources folder (already decoded from the FMI 2 URI), if the host gave one.
    pub fn new(
        name: &str,
        token: &str,
        resources: Option<PathBuf>,
        logger: Logger,
        logging_on: bool,
    ) -> Result<Instance> {
        let expected = Table::get().token();
        if token != expected {
            let e = err(
                ErrorKind::InvalidParameter,
                format!(
                    "instantiation token / GUID mismatch: got {token:?}, this binary is {expected}; \
                     the modelDescription.xml does not belong to this binary"
                ),
            );
            logger(Level::Error, "logStatusError", &format!("{name}: {e}"));
            return Err(e);
        }
        let inst = Instance {
            name: name.to_string(),
            resources,
            logger,
            logging_on,
            categories: [true; 3],
            mode: Mode::Instantiated,
            config: Config::default(),
            inputs: Inputs::default(),
            pending_inputs: false,
            sim: None,
            sim_stale: true,
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            panic_on_next_step: false,
            strings: Vec::new(),
        };
        inst.log(
            Level::Info,
            &format!("instantiated, resources {:?}", inst.resources),
        );
        Ok(inst)
    }

    /// The instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The communication time \[s].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Log a message: errors always, the rest only with logging on and the category enabled.
    pub fn log(&self, level: Level, message: &str) {
        let (k, cat) = match level {
            Level::Info => (0, "logEvents"),
            Level::Warning => (1, "logStatusWarning"),
            Level::Error => (2, "logStatusError"),
        };
        // Errors and warnings come with a status the host sees (`Error`, `Warning`), which
        // promises a message: they are logged whatever loggingOn; it selects the events.
        if level != Level::Info || (self.logging_on && self.categories[k]) {
            (self.logger)(level, cat, message);
        }
    }

    /// Run `f` as the FMI function `func`: check the mode, catch panics, log errors. Returns
    /// `None` when the function failed (the error is logged).
    pub fn call<R>(
        &mut self,
        func: &str,
        call: Call,
        f: impl FnOnce(&mut Instance) -> Result<R>,
    ) -> Option<R> {
        if call.allowed() & self.mode as u8 == 0 {
            let e = if self.mode == Mode::Poisoned {
                order("the instance is unusable after an internal error; reset or free it")
            } else {
                order(format!("not allowed in {:?}", self.mode))
            };
            self.log(Level::Error, &format!("{func}: {e}"));
            return None;
        }
        match catch_unwind(AssertUnwindSafe(|| f(self))) {
            Ok(Ok(r)) => Some(r),
            Ok(Err(e)) => {
                self.log(Level::Error, &format!("{func}: {e}"));
                None
            }
            Err(payload) => {
                self.mode = Mode::Poisoned;
                let m = crate::ffi::panic_message(&*payload);
                self.log(
                    Level::Error,
                    &format!("{func}: internal error (panic caught): {m}"),
                );
                None
            }
        }
    }

    /// Log an error from the glue (NULL arguments, wrong lengths) for function `func`.
    pub fn report(&self, func: &str, e: &Error) {
        self.log(Level::Error, &format!("{func}: {e}"));
    }

    /// Make the next communication step panic (to test the panic boundary).
    #[doc(hidden)]
    pub fn panic_on_next_step(&mut self) {
        self.panic_on_next_step = true;
    }

    /// `SetDebugLogging`: an empty category list applies to all categories.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Result<()> {
        let names = super::model_description::LOG_CATEGORIES.map(|c| c.0);
        let mut enabled = if categories.is_empty() {
            [true; 3]
        } else {
            [false; 3]
        };
        for c in categories {
            let k = names.iter().position(|n| n == c).ok_or_else(|| {
                err(
                    ErrorKind::InvalidInput,
                    format!("unknown log category {c:?}; known: {}", names.join(", ")),
                )
            })?;
            enabled[k] = true;
        }
        self.logging_on = on;
        self.categories = enabled;
        Ok(())
    }

    /// `SetupExperiment` / the time arguments of FMI 3 `EnterInitializationMode`.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<()> {
        if !start.is_finite() {
            return Err(err(
                ErrorKind::InvalidInput,
                format!("start time {start} is not finite"),
            ));
        }
        if let Some(s) = stop
            && !(s.is_finite() && s >= start)
        {
            return Err(err(
                ErrorKind::InvalidInput,
                format!("stop time {s} is not a finite time after the start time {start}"),
            ));
        }
        self.start_time = start;
        self.stop_time = stop;
        self.time = start;
        Ok(())
    }

    /// `EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<()> {
        self.mode = Mode::InitializationMode;
        self.log(Level::Info, "entered initialization mode");
        Ok(())
    }

    /// `ExitInitializationMode`: build the simulation with the parameters set.
    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        if let Err(e) = self.ensure_sim() {
            self.mode = Mode::Error;
            return Err(e);
        }
        self.mode = Mode::StepMode;
        self.log(Level::Info, "initialized");
        Ok(())
    }

    /// `Terminate`.
    pub fn terminate(&mut self) -> Result<()> {
        self.mode = Mode::Terminated;
        Ok(())
    }

    /// `Reset`: back to the state after instantiation, all parameters at their defaults.
    pub fn reset(&mut self) -> Result<()> {
        self.mode = Mode::Instantiated;
        self.config = Config::default();
        self.inputs = Inputs::default();
        self.pending_inputs = false;
        self.sim = None;
        self.sim_stale = true;
        self.start_time = 0.0;
        self.stop_time = None;
        self.time = 0.0;
        self.panic_on_next_step = false;
        Ok(())
    }

    fn resolved_config(&self) -> Result<Config> {
        resolve(&self.config, self.resources.as_deref())
    }

    fn ensure_sim(&mut self) -> Result<()> {
        if self.sim.is_none() || self.sim_stale {
            let config = self.resolved_config()?;
            let mut sim = Simulation::new(config.clone())
                .map_err(|e| crate::ffi::initialization_context(e, &config))?;
            if self.inputs != Inputs::default() {
                sim.set_inputs(self.inputs)?;
            }
            self.sim = Some(sim);
            self.sim_stale = false;
            self.pending_inputs = false;
        }
        if self.pending_inputs {
            let inputs = self.inputs;
            self.sim.as_mut().expect("built above").set_inputs(inputs)?;
            self.pending_inputs = false;
        }
        Ok(())
    }

    /// Log the simulation's warnings (inputs that are not the motion of one body,
    /// `Simulation::take_warnings`); whether there were any.
    fn log_warnings(&mut self) -> bool {
        let warnings = self
            .sim
            .as_mut()
            .map(|s| s.take_warnings())
            .unwrap_or_default();
        for w in &warnings {
            self.log(Level::Warning, w);
        }
        !warnings.is_empty()
    }

    fn sim(&mut self) -> Result<&Simulation> {
        if self.mode == Mode::Error && self.sim.is_none() {
            return Err(order("no simulation: initialization failed"));
        }
        self.ensure_sim()?;
        Ok(self.sim.as_ref().expect("ensured"))
    }

    fn lookup(&self, vr: u32, access: Access) -> Result<&'static super::variables::Variable> {
        let v = Table::get().by_vr(vr).ok_or_else(|| {
            err(
                ErrorKind::InvalidInput,
                format!("unknown value reference {vr}"),
            )
        })?;
        if !access.accepts(v.kind) {
            return Err(err(
                ErrorKind::InvalidInput,
                format!(
                    "value reference {vr} (`{}`) is not a variable of type {}",
                    v.name,
                    access.name()
                ),
            ));
        }
        Ok(v)
    }

    /// Typed getter for the value references `vrs`.
    pub fn get(&mut self, vrs: &[u32], access: Access) -> Result<Vec<Value>> {
        let vars = vrs
            .iter()
            .map(|&vr| self.lookup(vr, access))
            .collect::<Result<Vec<_>>>()?;
        let mut out = Vec::with_capacity(vars.len());
        for v in vars {
            out.push(match v.binding {
                Binding::Time => Value::Real(self.time),
                Binding::Param(p) | Binding::ItemNumber(p) => p.get(&self.config),
                Binding::Input(f) => Value::Real(f.get(&self.inputs)),
                Binding::Output(o) => Value::Real(o.get(self.sim()?.outputs())),
            });
        }
        Ok(out)
    }

    /// Typed setter; all values are checked before any is stored.
    pub fn set(&mut self, vrs: &[u32], values: Vec<Value>, access: Access) -> Result<()> {
        let mut config = self.config.clone();
        let mut inputs = self.inputs;
        let (mut params, mut ins) = (false, false);
        for (&vr, value) in vrs.iter().zip(values) {
            let v = self.lookup(vr, access)?;
            match v.binding {
                Binding::Param(p) | Binding::ItemNumber(p) => {
                    if !matches!(self.mode, Mode::Instantiated | Mode::InitializationMode) {
                        return Err(order(format!(
                            "parameter `{}` is fixed: it can only be set before the end of initialization",
                            v.name
                        )));
                    }
                    p.set(&mut config, &v.name, value)?;
                    params = true;
                }
                Binding::Input(f) => {
                    let x = match value {
                        Value::Real(x) => x,
                        _ => unreachable!("inputs are real"),
                    };
                    if !x.is_finite() {
                        return Err(err(
                            ErrorKind::InvalidInput,
                            format!("input `{}` = {x} is not finite", v.name),
                        ));
                    }
                    f.set(&mut inputs, x);
                    ins = true;
                }
                _ => {
                    return Err(err(
                        ErrorKind::InvalidInput,
                        format!("`{}` is {} and cannot be set", v.name, v.causality.name()),
                    ));
                }
            }
        }
        if params {
            self.config = config;
            self.sim_stale = true;
        }
        if ins {
            self.inputs = inputs;
            self.pending_inputs = true;
        }
        Ok(())
    }

    /// `DoStep` from the master's `t` to `t + h`, sub-stepped by the simulation; whether it
    /// logged warnings (the export returns `Warning` then).
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<bool> {
        if !(t.is_finite() && h.is_finite() && h > 0.0) {
            return Err(err(
                ErrorKind::InvalidInput,
                format!(
                    "communication step from t = {t} with h = {h}: needs a finite t and a finite h > 0"
                ),
            ));
        }
        let tol = 1e-9 * (1.0 + self.time.abs());
        if (t - self.time).abs() > tol {
            return Err(err(
                ErrorKind::InvalidInput,
                format!(
                    "currentCommunicationPoint = {t} but the instance is at t = {}; it cannot jump in time (restore an FMU state to go back)",
                    self.time
                ),
            ));
        }
        let end = t + h;
        if let Some(stop) = self.stop_time
            && end > stop + 1e-9 * (1.0 + stop.abs())
        {
            return Err(err(
                ErrorKind::InvalidInput,
                format!("step to t = {end} goes past the stop time {stop}"),
            ));
        }
        let start = self.start_time;
        let result = (|| {
            self.ensure_sim()?;
            if self.panic_on_next_step {
                self.panic_on_next_step = false;
                panic!("panic injected for testing the FMI boundary");
            }
            let sim = self.sim.as_mut().expect("ensured");
            let target = (end - start).max(sim.time());
            sim.step_to_within(target, 8.0 * f64::EPSILON * (end.abs() + start.abs()))
        })();
        let warned = self.log_warnings();
        match result {
            Ok(()) => {
                self.time = end;
                Ok(warned)
            }
            Err(e) if e.kind() == ErrorKind::Numerical => {
                self.mode = Mode::Error;
                let mut m = format!(
                    "{e}. The instance keeps its last good internal step; to go on, restore an FMU state saved before the failure (SetFMUstate)"
                );
                if e.message().contains("solver.step") {
                    let internal = self.sim.as_ref().map_or(h, |s| s.step().min(h));
                    m.push_str(&format!(
                        " and continue with a smaller communication step: the internal step is min(h, solver.step), {internal:.6} s here"
                    ));
                }
                Err(Error::numerical(m))
            }
            Err(e) => {
                self.mode = Mode::Error;
                Err(e)
            }
        }
    }

    /// The derivatives of the outputs `unknowns` with respect to the inputs `knowns` times the
    /// seed. Only `input.<dof>.acceleration` knowns are supported.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
    ) -> Result<Vec<f64>> {
        if knowns.len() != seed.len() {
            return Err(err(
                ErrorKind::InvalidInput,
                format!("{} knowns but {} seed values", knowns.len(), seed.len()),
            ));
        }
        let table = Table::get();
        let mut ks = Vec::new();
        for &vr in knowns {
            match table.by_vr(vr).map(|v| (v, v.binding)) {
                Some((_, Binding::Input(InputField::Acceleration(j)))) => ks.push(j),
                Some((v, _)) => {
                    return Err(err(
                        ErrorKind::InvalidInput,
                        format!(
                            "derivatives are provided with respect to input.<dof>.acceleration only, not `{}`",
                            v.name
                        ),
                    ));
                }
                None => {
                    return Err(err(
                        ErrorKind::InvalidInput,
                        format!("unknown value reference {vr}"),
                    ));
                }
            }
        }
        let mut us = Vec::new();
        for &vr in unknowns {
            match table.by_vr(vr).map(|v| (v, v.binding)) {
                Some((_, Binding::Output(o))) => us.push(o),
                Some((v, _)) => {
                    return Err(err(
                        ErrorKind::InvalidInput,
                        format!("`{}` is not an output", v.name),
                    ));
                }
                None => {
                    return Err(err(
                        ErrorKind::InvalidInput,
                        format!("unknown value reference {vr}"),
                    ));
                }
            }
        }
        let modes = self.config.motion.map(|m| m.mode == MotionMode::Input);
        let jac = self.sim()?.force_acceleration_jacobian();
        Ok(us
            .iter()
            .map(|o| {
                ks.iter()
                    .zip(seed)
                    .map(|(&j, s)| o.acceleration_derivative(&jac, j, modes[j]) * s)
                    .sum()
            })
            .collect())
    }

    /// FMI 3 `GetVariableDependencies`: the value references `vr` depends on directly.
    pub fn dependencies(&self, vr: u32) -> Result<Vec<u32>> {
        let t = Table::get();
        let v = t.by_vr(vr).ok_or_else(|| {
            err(
                ErrorKind::InvalidInput,
                format!("unknown value reference {vr}"),
            )
        })?;
        Ok(match v.binding {
            Binding::Output(o) => {
                let mut d: Vec<u32> = o
                    .direct_dependencies()
                    .into_iter()
                    .map(|f| t.input(f).vr)
                    .collect();
                d.sort_unstable();
                d
            }
            _ if v.causality == Causality::Output => Vec::new(),
            _ => Vec::new(),
        })
    }

    /// `GetFMUstate`.
    pub fn snapshot(&mut self) -> Result<Snapshot> {
        if self.sim.is_some() {
            self.ensure_sim()?;
        }
        Ok(Snapshot {
            mode: self.mode,
            config: self.config.clone(),
            inputs: self.inputs,
            start_time: self.start_time,
            stop_time: self.stop_time,
            time: self.time,
            sim: if self.sim_stale {
                None
            } else {
                self.sim.clone()
            },
            blob: None,
        })
    }

    /// `SetFMUstate`.
    pub fn restore(&mut self, s: &Snapshot) -> Result<()> {
        self.mode = s.mode;
        self.config = s.config.clone();
        self.inputs = s.inputs;
        self.pending_inputs = false;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.time = s.time;
        self.sim_stale = s.sim.is_none();
        self.sim = s.sim.clone();
        Ok(())
    }

    /// The serialized form of a snapshot (computed once and kept in the snapshot).
    pub fn serialize<'a>(&self, s: &'a mut Snapshot) -> &'a [u8] {
        if s.blob.is_none() {
            s.blob = Some(encode(s));
        }
        s.blob.as_deref().expect("set above")
    }

    /// `DeSerializeFMUstate`: check and decode a blob into a snapshot for this instance.
    pub fn deserialize(&self, blob: &[u8]) -> Result<Snapshot> {
        let mut s = decode(blob)?;
        if let Some(state) = s.blob.take() {
            // The blob of the simulation: rebuild a simulation of the saved configuration and
            // restore into it.
            let resolved = resolve(&s.config, self.resources.as_deref())?;
            // Always into a new simulation, so that the result cannot depend on what this
            // instance did before (the same as restoring in a fresh process).
            let mut sim = Simulation::new(resolved)?;
            sim.restore_state(&state)?;
            s.sim = Some(sim);
        }
        Ok(s)
    }
}

/// The configuration with `section.offsets_file` resolved against the resources folder; with
/// `section.shape = offsets` the file must exist.
fn resolve(config: &Config, resources: Option<&Path>) -> Result<Config> {
    let mut c = config.clone();
    if let Some(p) = c.section.offsets_file.clone() {
        let full = match (resources, p.is_relative()) {
            (Some(r), true) => r.join(&p),
            _ => p.clone(),
        };
        if c.section.shape == SectionShape::Offsets && !full.is_file() {
            return Err(err(
                ErrorKind::Offsets,
                format!(
                    "parameter `section.offsets_file` = {:?}: no such file {} (a relative path resolves in the resources folder {})",
                    p,
                    full.display(),
                    resources
                        .map(|r| r.display().to_string())
                        .unwrap_or_else(|| "(none given)".into())
                ),
            ));
        }
        c.section.offsets_file = Some(full);
    }
    Ok(c)
}

fn token_hash() -> u64 {
    fnv1a(Table::get().token().as_bytes(), 0xcbf2_9ce4_8422_2325)
}

fn put_f64(v: &mut Vec<u8>, x: f64) {
    v.extend_from_slice(&x.to_le_bytes());
}

fn encode(s: &Snapshot) -> Vec<u8> {
    let mut v = Vec::new();
    v.extend_from_slice(STATE_MAGIC);
    v.extend_from_slice(&STATE_VERSION.to_le_bytes());
    v.extend_from_slice(&token_hash().to_le_bytes());
    v.push(s.mode as u8);
    put_f64(&mut v, s.start_time);
    v.push(u8::from(s.stop_time.is_some()));
    put_f64(&mut v, s.stop_time.unwrap_or(0.0));
    put_f64(&mut v, s.time);
    for var in &Table::get().variables {
        if let Binding::Param(p) = var.binding {
            match p.get(&s.config) {
                Value::Real(x) => put_f64(&mut v, x),
                Value::Integer(i) => v.extend_from_slice(&i.to_le_bytes()),
                Value::Boolean(b) => v.push(u8::from(b)),
                Value::String(t) => {
                    v.extend_from_slice(&(t.len() as u64).to_le_bytes());
                    v.extend_from_slice(t.as_bytes());
                }
            }
        }
    }
    let i = &s.inputs;
    for x in i
        .position
        .iter()
        .chain(&i.velocity)
        .chain(&i.acceleration)
        .chain(&i.external)
    {
        put_f64(&mut v, *x);
    }
    match &s.sim {
        Some(sim) => {
            let b = sim.save_state();
            v.push(1);
            v.extend_from_slice(&(b.len() as u64).to_le_bytes());
            v.extend_from_slice(&b);
        }
        None => v.push(0),
    }
    let sum = fnv1a(&v, 0xcbf2_9ce4_8422_2325);
    v.extend_from_slice(&sum.to_le_bytes());
    v
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

fn bad(m: impl Into<String>) -> Error {
    err(
        ErrorKind::State,
        format!("serialized FMU state rejected: {}", m.into()),
    )
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8]> {
        if self.b.len() - self.at < n {
            return Err(bad("truncated"));
        }
        let s = &self.b[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8> {
        Ok(self.take(1)?[0])
    }
    fn u64(&mut self) -> Result<u64> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    fn f64(&mut self) -> Result<f64> {
        Ok(f64::from_bits(self.u64()?))
    }
}

fn decode(blob: &[u8]) -> Result<Snapshot> {
    if blob.len() < 8 + 4 + 8 + 8 || &blob[..8] != STATE_MAGIC {
        return Err(bad("not an accpot FMU state (bad magic or too short)"));
    }
    let (body, sum) = blob.split_at(blob.len() - 8);
    if fnv1a(body, 0xcbf2_9ce4_8422_2325) != u64::from_le_bytes(sum.try_into().expect("8 bytes")) {
        return Err(bad("checksum mismatch (corrupt or truncated)"));
    }
    let mut r = Reader { b: body, at: 8 };
    let version = u32::from_le_bytes(r.take(4)?.try_into().expect("4 bytes"));
    if version != STATE_VERSION {
        return Err(bad(format!(
            "format version {version}, this binary reads version {STATE_VERSION}"
        )));
    }
    if r.u64()? != token_hash() {
        return Err(bad(
            "written by a different model or version of accpot (instantiation token differs)",
        ));
    }
    let mode = match r.u8()? {
        1 => Mode::Instantiated,
        2 => Mode::InitializationMode,
        4 => Mode::StepMode,
        8 => Mode::Terminated,
        m => return Err(bad(format!("invalid mode {m}"))),
    };
    let start_time = r.f64()?;
    let has_stop = r.u8()? == 1;
    let stop = r.f64()?;
    let time = r.f64()?;
    let mut config = Config::default();
    for var in &Table::get().variables {
        if let Binding::Param(p) = var.binding {
            let value = match p.get(&config) {
                Value::Real(_) => Value::Real(r.f64()?),
                Value::Integer(_) => Value::Integer(r.u64()? as i64),
                Value::Boolean(_) => Value::Boolean(r.u8()? != 0),
                Value::String(_) => {
                    let n = r.u64()? as usize;
                    let t = std::str::from_utf8(r.take(n)?)
                        .map_err(|_| bad("a string parameter is not UTF-8"))?;
                    Value::String(t.to_string())
                }
            };
            Param::set(p, &mut config, &var.name, value)
                .map_err(|e| bad(e.message().to_string()))?;
        }
    }
    let mut inputs = Inputs::default();
    for k in 0..12 {
        let x = r.f64()?;
        let a = match k / 3 {
            0 => &mut inputs.position,
            1 => &mut inputs.velocity,
            2 => &mut inputs.acceleration,
            _ => &mut inputs.external,
        };
        a[k % 3] = x;
    }
    let sim_blob = match r.u8()? {
        0 => None,
        1 => {
            let n = r.u64()? as usize;
            Some(r.take(n)?.to_vec())
        }
        _ => return Err(bad("invalid simulation flag")),
    };
    if r.at != body.len() {
        return Err(bad("trailing bytes"));
    }
    Ok(Snapshot {
        mode,
        config,
        inputs,
        start_time,
        stop_time: has_stop.then_some(stop),
        time,
        sim: None,
        blob: sim_blob,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};

    fn instance() -> (Instance, Arc<Mutex<Vec<String>>>) {
        let log = Arc::new(Mutex::new(Vec::new()));
        let l = log.clone();
        let logger: Logger = Box::new(move |_, _, m| l.lock().unwrap().push(m.to_string()));
        let i = Instance::new("t", &Table::get().token(), None, logger, false).unwrap();
        (i, log)
    }

    #[test]
    fn wrong_token_is_rejected() {
        let r = Instance::new("t", "{nope}", None, Box::new(|_, _, _| {}), false);
        assert!(r.err().unwrap().message().contains("mismatch"));
    }

    #[test]
    fn calls_out_of_order_fail_and_are_logged() {
        let (mut i, log) = instance();
        assert!(
            i.call("fmi2DoStep", Call::DoStep, |i| i.do_step(0.0, 0.1))
                .is_none()
        );
        assert!(log.lock().unwrap()[0].contains("not allowed in Instantiated"));
        assert_eq!(i.mode(), Mode::Instantiated);
    }

    #[test]
    fn a_panic_poisons_the_instance() {
        let (mut i, log) = instance();
        i.call("x", Call::EnterInitializationMode, |i| {
            i.enter_initialization_mode()
        })
        .unwrap();
        i.call("x", Call::ExitInitializationMode, |i| {
            i.exit_initialization_mode()
        })
        .unwrap();
        i.panic_on_next_step();
        assert!(
            i.call("fmi2DoStep", Call::DoStep, |i| i.do_step(0.0, 0.1))
                .is_none()
        );
        assert_eq!(i.mode(), Mode::Poisoned);
        assert!(log.lock().unwrap().last().unwrap().contains("panic caught"));
        assert!(
            i.call("fmi2GetReal", Call::Get, |i| i.get(&[2000], Access::Real))
                .is_none()
        );
        assert!(i.call("fmi2Reset", Call::Reset, |i| i.reset()).is_some());
    }

    /// An enumeration's Integer twin and the enumeration are one setting: set through either,
    /// read the same through both; a number outside the items is refused naming the twin.
    #[test]
    fn an_item_number_sets_its_enumeration() {
        let (mut i, _) = instance();
        let t = Table::get();
        let vr = |n: &str| t.by_name(n).unwrap().vr;
        let (mode, number) = (vr("motion.heave.mode"), vr("motion.heave.mode_number"));
        let read = |i: &mut Instance| i.get(&[mode, number], Access::Fmi2Integer).unwrap();
        i.set(&[number], vec![Value::Integer(4)], Access::Fmi2Integer)
            .unwrap();
        assert_eq!(i.config.motion[1].mode, crate::config::MotionMode::Free);
        assert_eq!(read(&mut i), vec![Value::Integer(4); 2]);
        i.set(&[mode], vec![Value::Integer(3)], Access::Fmi2Integer)
            .unwrap();
        assert_eq!(read(&mut i), vec![Value::Integer(3); 2]);
        let e = i
            .set(&[number], vec![Value::Integer(5)], Access::Fmi2Integer)
            .unwrap_err();
        assert!(e.message().contains("motion.heave.mode_number"), "{e}");
        assert_eq!(read(&mut i), vec![Value::Integer(3); 2]);
    }

    #[test]
    fn corrupt_blobs_are_rejected() {
        let (mut i, _) = instance();
        let mut s = i.snapshot().unwrap();
        let blob = i.serialize(&mut s).to_vec();
        assert!(i.deserialize(&blob).is_ok());
        for cut in [0, 7, 20, blob.len() - 1] {
            assert_eq!(
                i.deserialize(&blob[..cut]).unwrap_err().kind(),
                ErrorKind::State
            );
        }
        let mut flipped = blob.clone();
        flipped[30] ^= 1;
        assert!(
            i.deserialize(&flipped)
                .unwrap_err()
                .message()
                .contains("checksum")
        );
    }
}
