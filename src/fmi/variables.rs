//! The variable table: every parameter, input and output of the FMU, once.
//!
//! The table gives each variable its name, value reference, type, causality, variability, unit,
//! range and start value, and binds it to a field of [`Config`], [`Inputs`] or [`Outputs`]. The
//! model descriptions of both FMI versions, the instantiation token, the FMI getters and setters
//! and the native C API's set-parameter-by-name are all generated from it.
//!
//! Value references are unique across all types: 0 is `time` (FMI 3 only), parameters start at
//! 100, inputs at 1000, outputs at 2000, each block in table order.

use crate::config::{Config, Dof, Formulation, MotionMode, PROBES, SectionShape, Waterline};
use crate::error::{Error, ErrorKind, Result};
use crate::sim::{Inputs, Outputs};
use std::path::PathBuf;
use std::sync::OnceLock;

/// A unit with its SI base-unit exponents and the FMI 3 type that carries it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Unit {
    /// Unit name as written in `modelDescription.xml`.
    pub name: &'static str,
    /// Name of the FMI 3 `Float64Type` (and its quantity) that carries this unit.
    pub type_name: &'static str,
    /// Exponent of kg.
    pub kg: i32,
    /// Exponent of m.
    pub m: i32,
    /// Exponent of s.
    pub s: i32,
    /// Exponent of rad.
    pub rad: i32,
}

const fn unit(
    name: &'static str,
    type_name: &'static str,
    kg: i32,
    m: i32,
    s: i32,
    rad: i32,
) -> Unit {
    Unit {
        name,
        type_name,
        kg,
        m,
        s,
        rad,
    }
}

/// Metre.
pub const M: Unit = unit("m", "Length", 0, 1, 0, 0);
/// Radian.
pub const RAD: Unit = unit("rad", "Angle", 0, 0, 0, 1);
/// Second.
pub const S: Unit = unit("s", "Time", 0, 0, 1, 0);
/// Metre per second.
pub const M_S: Unit = unit("m/s", "Velocity", 0, 1, -1, 0);
/// Radian per second (angular velocity and frequency).
pub const RAD_S: Unit = unit("rad/s", "AngularVelocity", 0, 0, -1, 1);
/// Metre per second squared.
pub const M_S2: Unit = unit("m/s2", "Acceleration", 0, 1, -2, 0);
/// Radian per second squared.
pub const RAD_S2: Unit = unit("rad/s2", "AngularAcceleration", 0, 0, -2, 1);
/// Kilogram per cubic metre.
pub const KG_M3: Unit = unit("kg/m3", "Density", 1, -3, 0, 0);
/// Kilogram per metre (mass per unit length).
pub const KG_M: Unit = unit("kg/m", "MassPerLength", 1, -1, 0, 0);
/// Kilogram (translation-rotation coupling of the added mass per unit length).
pub const KG: Unit = unit("kg", "MassCouplingPerLength", 1, 0, 0, 0);
/// Kilogram square metre per metre (moment of inertia per unit length).
pub const KG_M2_M: Unit = unit("kg.m2/m", "InertiaPerLength", 1, 1, 0, 0);
/// Newton per metre (force per unit length).
pub const N_M: Unit = unit("N/m", "ForcePerLength", 1, 0, -2, 0);
/// Newton metre per metre (moment per unit length).
pub const NM_M: Unit = unit("N.m/m", "MomentPerLength", 1, 1, -2, 0);

/// Every unit the table uses, in the order they are written.
pub const UNITS: [Unit; 13] = [
    M, RAD, S, M_S, RAD_S, M_S2, RAD_S2, KG_M3, KG_M, KG, KG_M2_M, N_M, NM_M,
];

fn dof_unit(d: usize, translation: Unit, rotation: Unit) -> Unit {
    if d == Dof::Roll.index() {
        rotation
    } else {
        translation
    }
}

/// An enumeration type of the model description.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EnumType {
    /// `section.shape`.
    Shape,
    /// `solver.formulation`.
    Formulation,
    /// `motion.<dof>.mode`.
    MotionMode,
    /// `mesh.waterline`.
    Waterline,
}

impl EnumType {
    /// All enumeration types.
    pub const ALL: [EnumType; 4] = [
        EnumType::Shape,
        EnumType::Formulation,
        EnumType::MotionMode,
        EnumType::Waterline,
    ];

    /// The type name in the model description.
    pub fn type_name(self) -> &'static str {
        match self {
            EnumType::Shape => "SectionShape",
            EnumType::Formulation => "Formulation",
            EnumType::MotionMode => "MotionMode",
            EnumType::Waterline => "Waterline",
        }
    }

    /// The item names; item `k` (0-based) has the value `k + 1`.
    pub fn items(self) -> &'static [&'static str] {
        match self {
            EnumType::Shape => &SectionShape::NAMES,
            EnumType::Formulation => &Formulation::NAMES,
            EnumType::MotionMode => &MotionMode::NAMES,
            EnumType::Waterline => &Waterline::NAMES,
        }
    }

    /// The value of an item name.
    pub fn value_of(self, name: &str) -> Option<i64> {
        let name = name.replace('-', "_");
        self.items()
            .iter()
            .position(|n| *n == name)
            .map(|k| k as i64 + 1)
    }
}

/// The type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// FMI 2 `Real`, FMI 3 `Float64`.
    Real,
    /// FMI 2 `Integer`, FMI 3 `Int32`.
    Integer,
    /// `Boolean`.
    Boolean,
    /// `String`.
    String,
    /// `Enumeration` (FMI 2 Integer access, FMI 3 Int64 access).
    Enumeration(EnumType),
}

/// Causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// The independent variable `time` (FMI 3 only).
    Independent,
    /// A parameter, set before or during initialization.
    Parameter,
    /// An input.
    Input,
    /// An output.
    Output,
}

impl Causality {
    /// The name in the model description.
    pub fn name(self) -> &'static str {
        match self {
            Causality::Independent => "independent",
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

/// A value of any variable type; enumerations are integers (1-based item values).
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// Real.
    Real(f64),
    /// Integer or enumeration.
    Integer(i64),
    /// Boolean.
    Boolean(bool),
    /// String.
    String(String),
}

/// A parameter: a field of [`Config`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum Param {
    Shape,
    Radius,
    Beam,
    Draft,
    Submergence,
    OffsetsFile,
    Density,
    Gravity,
    FreeSurface,
    BodyPanels,
    FsNodesPerWavelength,
    FsWavelengths,
    BeachWavelengths,
    FarFieldWavelengths,
    BeachGrowth,
    BeachStrength,
    Desingularisation,
    FsRefinement,
    FsClearance,
    WaveFrequency,
    Formulation,
    Step,
    Mode(usize),
    Amplitude(usize),
    Frequency(usize),
    Phase(usize),
    InitialPosition(usize),
    InitialVelocity(usize),
    RampTime,
    Mass,
    Inertia,
    CogY,
    CogZ,
    Probe(usize),
    Waterline,
}

fn enum_index(ty: EnumType, v: i64, n: usize) -> Option<usize> {
    let _ = ty;
    if v >= 1 && (v as usize) <= n {
        Some(v as usize - 1)
    } else {
        None
    }
}

impl Param {
    /// The value of this parameter in `c`.
    pub fn get(self, c: &Config) -> Value {
        use Value::{Boolean as B, Integer as I, Real as R};
        match self {
            Param::Shape => I(c.section.shape as i64 + 1),
            Param::Radius => R(c.section.radius),
            Param::Beam => R(c.section.beam),
            Param::Draft => R(c.section.draft),
            Param::Submergence => R(c.section.submergence),
            Param::OffsetsFile => Value::String(
                c.section
                    .offsets_file
                    .as_ref()
                    .map(|p| p.to_string_lossy().into_owned())
                    .unwrap_or_default(),
            ),
            Param::Density => R(c.fluid.density),
            Param::Gravity => R(c.fluid.gravity),
            Param::FreeSurface => B(c.fluid.free_surface),
            Param::BodyPanels => I(c.mesh.body_panels as i64),
            Param::FsNodesPerWavelength => R(c.mesh.fs_nodes_per_wavelength),
            Param::FsWavelengths => R(c.mesh.fs_wavelengths),
            Param::BeachWavelengths => R(c.mesh.beach_wavelengths),
            Param::FarFieldWavelengths => R(c.mesh.far_field_wavelengths),
            Param::BeachGrowth => R(c.mesh.beach_growth),
            Param::BeachStrength => R(c.mesh.beach_strength),
            Param::Desingularisation => R(c.mesh.desingularisation),
            Param::FsRefinement => R(c.mesh.fs_refinement),
            Param::FsClearance => R(c.mesh.fs_clearance),
            Param::WaveFrequency => R(c.mesh.wave_frequency),
            Param::Formulation => I(c.solver.formulation as i64 + 1),
            Param::Step => R(c.solver.step),
            Param::Mode(d) => I(c.motion[d].mode as i64 + 1),
            Param::Amplitude(d) => R(c.motion[d].amplitude),
            Param::Frequency(d) => R(c.motion[d].frequency),
            Param::Phase(d) => R(c.motion[d].phase),
            Param::InitialPosition(d) => R(c.motion[d].initial_position),
            Param::InitialVelocity(d) => R(c.motion[d].initial_velocity),
            Param::RampTime => R(c.ramp_time),
            Param::Mass => R(c.body.mass),
            Param::Inertia => R(c.body.inertia),
            Param::CogY => R(c.body.cog_y),
            Param::CogZ => R(c.body.cog_z),
            Param::Probe(k) => R(c.probes[k]),
            Param::Waterline => I(c.mesh.waterline as i64 + 1),
        }
    }

    /// Store `v` in `c`. The value must have the parameter's type; reals must be finite and
    /// enumeration values in range. Ranges are checked later by [`Config::validate`].
    pub fn set(self, c: &mut Config, name: &str, v: Value) -> Result<()> {
        let wrong = |v: &Value| {
            Error::new(
                ErrorKind::InvalidParameter,
                format!("parameter `{name}`: a value of the wrong type was given ({v:?})"),
            )
        };
        let real = |v: &Value| match *v {
            Value::Real(x) if x.is_finite() => Ok(x),
            Value::Real(x) => Err(Error::parameter(name, x, "must be a finite number")),
            _ => Err(wrong(v)),
        };
        let int = |v: &Value| match *v {
            Value::Integer(i) => Ok(i),
            _ => Err(wrong(v)),
        };
        let choice = |v: &Value, ty: EnumType| {
            let i = int(v)?;
            enum_index(ty, i, ty.items().len()).ok_or_else(|| {
                Error::parameter(
                    name,
                    i,
                    &format!(
                        "must be an item value 1..={} of {} ({})",
                        ty.items().len(),
                        ty.type_name(),
                        ty.items().join(", ")
                    ),
                )
            })
        };
        match self {
            Param::Shape => {
                c.section.shape = [
                    SectionShape::Circle,
                    SectionShape::Box,
                    SectionShape::Offsets,
                ][choice(&v, EnumType::Shape)?]
            }
            Param::Radius => c.section.radius = real(&v)?,
            Param::Beam => c.section.beam = real(&v)?,
            Param::Draft => c.section.draft = real(&v)?,
            Param::Submergence => c.section.submergence = real(&v)?,
            Param::OffsetsFile => match v {
                Value::String(s) if s.is_empty() => c.section.offsets_file = None,
                Value::String(s) => c.section.offsets_file = Some(PathBuf::from(s)),
                _ => return Err(wrong(&v)),
            },
            Param::Density => c.fluid.density = real(&v)?,
            Param::Gravity => c.fluid.gravity = real(&v)?,
            Param::FreeSurface => match v {
                Value::Boolean(b) => c.fluid.free_surface = b,
                _ => return Err(wrong(&v)),
            },
            Param::BodyPanels => {
                let i = int(&v)?;
                c.mesh.body_panels = usize::try_from(i)
                    .map_err(|_| Error::parameter(name, i, "must be an integer in [16, 4000]"))?;
            }
            Param::FsNodesPerWavelength => c.mesh.fs_nodes_per_wavelength = real(&v)?,
            Param::FsWavelengths => c.mesh.fs_wavelengths = real(&v)?,
            Param::BeachWavelengths => c.mesh.beach_wavelengths = real(&v)?,
            Param::FarFieldWavelengths => c.mesh.far_field_wavelengths = real(&v)?,
            Param::BeachGrowth => c.mesh.beach_growth = real(&v)?,
            Param::BeachStrength => c.mesh.beach_strength = real(&v)?,
            Param::Desingularisation => c.mesh.desingularisation = real(&v)?,
            Param::FsRefinement => c.mesh.fs_refinement = real(&v)?,
            Param::FsClearance => c.mesh.fs_clearance = real(&v)?,
            Param::WaveFrequency => c.mesh.wave_frequency = real(&v)?,
            Param::Formulation => {
                c.solver.formulation = Formulation::ALL[choice(&v, EnumType::Formulation)?]
            }
            Param::Step => c.solver.step = real(&v)?,
            Param::Mode(d) => c.motion[d].mode = MotionMode::ALL[choice(&v, EnumType::MotionMode)?],
            Param::Amplitude(d) => c.motion[d].amplitude = real(&v)?,
            Param::Frequency(d) => c.motion[d].frequency = real(&v)?,
            Param::Phase(d) => c.motion[d].phase = real(&v)?,
            Param::InitialPosition(d) => c.motion[d].initial_position = real(&v)?,
            Param::InitialVelocity(d) => c.motion[d].initial_velocity = real(&v)?,
            Param::RampTime => c.ramp_time = real(&v)?,
            Param::Mass => c.body.mass = real(&v)?,
            Param::Inertia => c.body.inertia = real(&v)?,
            Param::CogY => c.body.cog_y = real(&v)?,
            Param::CogZ => c.body.cog_z = real(&v)?,
            Param::Probe(k) => c.probes[k] = real(&v)?,
            Param::Waterline => c.mesh.waterline = Waterline::ALL[choice(&v, EnumType::Waterline)?],
        }
        Ok(())
    }
}

/// An input: a field of [`Inputs`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputField {
    /// `input.<dof>.position`.
    Position(usize),
    /// `input.<dof>.velocity`.
    Velocity(usize),
    /// `input.<dof>.acceleration`.
    Acceleration(usize),
    /// `input.sway.force`, `input.heave.force`, `input.roll.moment`.
    External(usize),
}

impl InputField {
    /// The value in `i`.
    pub fn get(self, i: &Inputs) -> f64 {
        match self {
            InputField::Position(d) => i.position[d],
            InputField::Velocity(d) => i.velocity[d],
            InputField::Acceleration(d) => i.acceleration[d],
            InputField::External(d) => i.external[d],
        }
    }

    /// Store `v` in `i`.
    pub fn set(self, i: &mut Inputs, v: f64) {
        match self {
            InputField::Position(d) => i.position[d] = v,
            InputField::Velocity(d) => i.velocity[d] = v,
            InputField::Acceleration(d) => i.acceleration[d] = v,
            InputField::External(d) => i.external[d] = v,
        }
    }
}

/// An output: a field of [`Outputs`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum OutputField {
    Total(usize),
    PhiT(usize),
    VelocitySquared(usize),
    Hydrostatic(usize),
    Memory(usize),
    AddedMass(usize, usize),
    Position(usize),
    Velocity(usize),
    Acceleration(usize),
    Elevation(usize),
}

impl OutputField {
    /// The value in `o`.
    pub fn get(self, o: &Outputs) -> f64 {
        match self {
            OutputField::Total(d) => o.force_total[d],
            OutputField::PhiT(d) => o.force_phi_t[d],
            OutputField::VelocitySquared(d) => o.force_velocity_squared[d],
            OutputField::Hydrostatic(d) => o.force_hydrostatic[d],
            OutputField::Memory(d) => o.force_memory[d],
            OutputField::AddedMass(i, j) => o.impulsive_added_mass[i][j],
            OutputField::Position(d) => o.position[d],
            OutputField::Velocity(d) => o.velocity[d],
            OutputField::Acceleration(d) => o.acceleration[d],
            OutputField::Elevation(k) => o.probe_elevation[k],
        }
    }

    /// The inputs this output depends on directly (within the same communication point), over
    /// all motion modes: in `input` mode the positions set the geometry, the velocities the
    /// `|grad phi|^2` term and the body boundary condition, the accelerations the impulsive part;
    /// in `free` mode the external loads enter the coupled equations of motion.
    pub fn direct_dependencies(self) -> Vec<InputField> {
        let all_dofs = |f: fn(usize) -> InputField| (0..3).map(f).collect::<Vec<_>>();
        let mut deps = Vec::new();
        match self {
            OutputField::Total(_) | OutputField::PhiT(_) | OutputField::Acceleration(_) => {
                deps.extend(all_dofs(InputField::Position));
                deps.extend(all_dofs(InputField::Velocity));
                deps.extend(all_dofs(InputField::Acceleration));
                deps.extend(all_dofs(InputField::External));
            }
            OutputField::VelocitySquared(_) | OutputField::Memory(_) => {
                deps.extend(all_dofs(InputField::Position));
                deps.extend(all_dofs(InputField::Velocity));
            }
            OutputField::Hydrostatic(_) | OutputField::AddedMass(..) => {
                deps.extend(all_dofs(InputField::Position));
            }
            OutputField::Position(d) => deps.push(InputField::Position(d)),
            OutputField::Velocity(d) => deps.push(InputField::Velocity(d)),
            OutputField::Elevation(_) => {}
        }
        deps
    }

    /// The derivative of this output with respect to `input.<j>.acceleration`, given the
    /// force/acceleration Jacobian of the simulation and whether dof `j` is in input mode.
    pub fn acceleration_derivative(self, jac: &[[f64; 3]; 3], j: usize, input_mode: bool) -> f64 {
        match self {
            OutputField::Total(i) | OutputField::PhiT(i) => jac[i][j],
            OutputField::Acceleration(i) if i == j && input_mode => 1.0,
            _ => 0.0,
        }
    }
}

/// What a variable is bound to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Binding {
    /// The independent variable (FMI 3 `time`).
    Time,
    /// A parameter.
    Param(Param),
    /// An enumeration parameter read and written as its item number through an Integer
    /// variable, for masters that skip enumeration variables (libcosim, Ecos): the same setting
    /// as the enumeration variable of [`Param`], under a second name.
    ItemNumber(Param),
    /// An input.
    Input(InputField),
    /// An output.
    Output(OutputField),
}

/// One variable of the FMU.
#[derive(Debug, Clone)]
pub struct Variable {
    /// The name, e.g. `force.heave.total`.
    pub name: String,
    /// The value reference.
    pub vr: u32,
    /// The type.
    pub kind: Kind,
    /// The causality; the variability and initial follow from it (parameters fixed and exact,
    /// inputs and outputs continuous, outputs calculated).
    pub causality: Causality,
    /// The unit, if the variable has one.
    pub unit: Option<Unit>,
    /// The smallest allowed value (parameters).
    pub min: Option<f64>,
    /// The largest allowed value (parameters).
    pub max: Option<f64>,
    /// A one-line description.
    pub description: String,
    /// What it is bound to.
    pub binding: Binding,
}

impl Variable {
    /// The start value: parameters from [`Config::default`], inputs 0, outputs and time none.
    pub fn start(&self) -> Option<Value> {
        match self.binding {
            Binding::Param(p) | Binding::ItemNumber(p) => Some(p.get(&Config::default())),
            Binding::Input(_) => Some(Value::Real(0.0)),
            _ => None,
        }
    }

    /// The variability in the model description.
    pub fn variability(&self) -> &'static str {
        match (self.causality, self.kind) {
            (Causality::Parameter, _) => "fixed",
            (_, Kind::Real) => "continuous",
            _ => "discrete",
        }
    }
}

/// The variable table.
#[derive(Debug)]
pub struct Table {
    /// All variables; index 0 is `time`.
    pub variables: Vec<Variable>,
}

/// The first parameter value reference.
pub const VR_PARAMETERS: u32 = 100;
/// The first input value reference.
pub const VR_INPUTS: u32 = 1000;
/// The first output value reference.
pub const VR_OUTPUTS: u32 = 2000;

struct Builder {
    vars: Vec<Variable>,
    next: [u32; 3],
}

impl Builder {
    #[allow(clippy::too_many_arguments)]
    fn add(
        &mut self,
        name: String,
        kind: Kind,
        causality: Causality,
        unit: Option<Unit>,
        range: (Option<f64>, Option<f64>),
        description: String,
        binding: Binding,
    ) {
        let block = match causality {
            Causality::Parameter => 0,
            Causality::Input => 1,
            Causality::Output => 2,
            Causality::Independent => unreachable!("time is added by hand"),
        };
        let vr = self.next[block];
        self.next[block] += 1;
        self.vars.push(Variable {
            name,
            vr,
            kind,
            causality,
            unit,
            min: range.0,
            max: range.1,
            description,
            binding,
        });
    }

    fn param(
        &mut self,
        name: &str,
        kind: Kind,
        unit: Option<Unit>,
        range: (f64, f64),
        d: &str,
        p: Param,
    ) {
        let r = |x: f64| if x.is_finite() { Some(x) } else { None };
        self.add(
            name.into(),
            kind,
            Causality::Parameter,
            unit,
            (r(range.0), r(range.1)),
            d.into(),
            Binding::Param(p),
        );
    }
}

const ANY: (f64, f64) = (f64::NEG_INFINITY, f64::INFINITY);

fn build() -> Table {
    let mut b = Builder {
        vars: vec![Variable {
            name: "time".into(),
            vr: 0,
            kind: Kind::Real,
            causality: Causality::Independent,
            unit: Some(S),
            min: None,
            max: None,
            description: "Simulation time".into(),
            binding: Binding::Time,
        }],
        next: [VR_PARAMETERS, VR_INPUTS, VR_OUTPUTS],
    };
    use Kind::{Boolean, Enumeration, Integer, Real};
    let sh = Enumeration(EnumType::Shape);
    b.param(
        "section.shape",
        sh,
        None,
        ANY,
        "Shape of the section: circle, box or offsets",
        Param::Shape,
    );
    b.param(
        "section.radius",
        Real,
        Some(M),
        (0.0, 1e4),
        "Circle radius",
        Param::Radius,
    );
    b.param(
        "section.beam",
        Real,
        Some(M),
        (0.0, 1e4),
        "Box beam",
        Param::Beam,
    );
    b.param(
        "section.draft",
        Real,
        Some(M),
        (0.0, 1e4),
        "Box draft",
        Param::Draft,
    );
    b.param(
        "section.submergence",
        Real,
        Some(M),
        (0.0, 1e4),
        "Depth of the circle's centre below calm water (0 is half-submerged)",
        Param::Submergence,
    );
    b.param(
        "section.offsets_file",
        Kind::String,
        None,
        ANY,
        "Offsets file (one 'y z' pair per line, m, body axes); a relative path resolves in the FMU's resources folder",
        Param::OffsetsFile,
    );
    b.param(
        "fluid.density",
        Real,
        Some(KG_M3),
        (0.0, 1e5),
        "Fluid density",
        Param::Density,
    );
    b.param(
        "fluid.gravity",
        Real,
        Some(M_S2),
        (0.0, 1e3),
        "Acceleration of gravity",
        Param::Gravity,
    );
    b.param(
        "fluid.free_surface",
        Boolean,
        None,
        ANY,
        "Linearised free surface on z = 0 (true) or unbounded fluid (false)",
        Param::FreeSurface,
    );
    b.param(
        "mesh.body_panels",
        Integer,
        None,
        (16.0, 4000.0),
        "Panels on the whole section contour",
        Param::BodyPanels,
    );
    b.param(
        "mesh.fs_nodes_per_wavelength",
        Real,
        None,
        (8.0, 400.0),
        "Free-surface nodes per wavelength of the shortest wave",
        Param::FsNodesPerWavelength,
    );
    b.param(
        "mesh.fs_wavelengths",
        Real,
        None,
        (0.5, 100.0),
        "Length of the uniform free surface on each side, in longest wavelengths",
        Param::FsWavelengths,
    );
    b.param(
        "mesh.beach_wavelengths",
        Real,
        None,
        (0.5, 100.0),
        "Length of the damping beach on each side, in longest wavelengths",
        Param::BeachWavelengths,
    );
    b.param(
        "mesh.beach_growth",
        Real,
        None,
        (1.0, 1.5),
        "Ratio of successive node spacings in the beach",
        Param::BeachGrowth,
    );
    b.param(
        "mesh.beach_strength",
        Real,
        None,
        (0.0, 10.0),
        "Peak damping rate of the beach over the wave frequency",
        Param::BeachStrength,
    );
    b.param(
        "mesh.desingularisation",
        Real,
        None,
        (0.1, 5.0),
        "Height of the free-surface sources above their nodes over the node spacing",
        Param::Desingularisation,
    );
    b.param(
        "mesh.fs_refinement",
        Real,
        None,
        (1.0, 100.0),
        "Uniform free-surface spacing over the spacing next to the body",
        Param::FsRefinement,
    );
    b.param(
        "mesh.fs_clearance",
        Real,
        Some(M),
        (0.0, 1e3),
        "Distance from the waterline at rest to the first free-surface node; 0 = a quarter of the spacing next to the body; else at least a tenth of that spacing",
        Param::FsClearance,
    );
    b.param(
        "mesh.wave_frequency",
        Real,
        Some(RAD_S),
        (0.0, 100.0),
        "Frequency that sizes the free surface; 0 = automatic, else [0.01, 100]",
        Param::WaveFrequency,
    );
    b.param(
        "solver.formulation",
        Enumeration(EnumType::Formulation),
        None,
        ANY,
        "How phi_t on the body is obtained",
        Param::Formulation,
    );
    b.param(
        "solver.step",
        Real,
        Some(S),
        (0.0, 1e3),
        "Largest internal time step; 0 = automatic (20 steps per period of the shortest wave the free surface is sized for), else at least 5 steps per that period",
        Param::Step,
    );
    for d in Dof::ALL {
        let (i, n) = (d.index(), d.name());
        let pos = dof_unit(i, M, RAD);
        let vel = dof_unit(i, M_S, RAD_S);
        b.param(
            &format!("motion.{n}.mode"),
            Enumeration(EnumType::MotionMode),
            None,
            ANY,
            &format!("Motion of {n}: fixed, harmonic, input or free"),
            Param::Mode(i),
        );
        b.param(
            &format!("motion.{n}.amplitude"),
            Real,
            Some(pos),
            (0.0, 1e3),
            &format!("Amplitude of the harmonic {n} motion"),
            Param::Amplitude(i),
        );
        b.param(
            &format!("motion.{n}.frequency"),
            Real,
            Some(RAD_S),
            (1e-3, 1e3),
            &format!("Circular frequency of the harmonic {n} motion"),
            Param::Frequency(i),
        );
        b.param(
            &format!("motion.{n}.phase"),
            Real,
            Some(RAD),
            ANY,
            &format!("Phase of the harmonic {n} motion"),
            Param::Phase(i),
        );
        b.param(
            &format!("motion.{n}.initial_position"),
            Real,
            Some(pos),
            ANY,
            &format!("Initial (mean) {n} position"),
            Param::InitialPosition(i),
        );
        b.param(
            &format!("motion.{n}.initial_velocity"),
            Real,
            Some(vel),
            ANY,
            &format!("Initial {n} velocity of a free body"),
            Param::InitialVelocity(i),
        );
    }
    b.param(
        "motion.ramp_time",
        Real,
        Some(S),
        (-1.0, 1e6),
        "Start-up ramp of harmonic motions; negative = two periods of the slowest",
        Param::RampTime,
    );
    b.param(
        "body.mass",
        Real,
        Some(KG_M),
        (0.0, 1e12),
        "Body mass per unit length; 0 = displaced mass",
        Param::Mass,
    );
    b.param(
        "body.inertia",
        Real,
        Some(KG_M2_M),
        (0.0, 1e15),
        "Roll moment of inertia per unit length about the centre of gravity; 0 = automatic",
        Param::Inertia,
    );
    b.param(
        "body.cog_y",
        Real,
        Some(M),
        ANY,
        "Centre of gravity y, body axes",
        Param::CogY,
    );
    b.param(
        "body.cog_z",
        Real,
        Some(M),
        ANY,
        "Centre of gravity z, body axes",
        Param::CogZ,
    );
    for k in 0..PROBES {
        b.param(
            &format!("probe.{}.y", k + 1),
            Real,
            Some(M),
            ANY,
            &format!("Earth-fixed y of wave probe {}", k + 1),
            Param::Probe(k),
        );
    }
    // Parameters added after the first release go last, so that earlier value references stay.
    b.param(
        "mesh.far_field_wavelengths",
        Real,
        None,
        (0.0, 1000.0),
        "Length of the coarse, fully damped far field beyond the beach, in longest wavelengths",
        Param::FarFieldWavelengths,
    );
    b.param(
        "mesh.waterline",
        Enumeration(EnumType::Waterline),
        None,
        ANY,
        "Wetted surface at the waterline: exact (cut at z = 0, the default) or fixed_panels (panels fixed to the body, switched on while their middle is below z = 0; forces jump when one switches)",
        Param::Waterline,
    );
    // Every enumeration parameter again as an Integer of its item number: libcosim and Ecos
    // skip enumeration variables, and without these their users could not choose the shape,
    // the formulation, the motion modes or the waterline.
    let mut enumerations = vec![
        ("section.shape".to_string(), EnumType::Shape, Param::Shape),
        (
            "solver.formulation".to_string(),
            EnumType::Formulation,
            Param::Formulation,
        ),
    ];
    for d in Dof::ALL {
        let name = format!("motion.{}.mode", d.name());
        enumerations.push((name, EnumType::MotionMode, Param::Mode(d.index())));
    }
    enumerations.push((
        "mesh.waterline".into(),
        EnumType::Waterline,
        Param::Waterline,
    ));
    for (name, ty, p) in enumerations {
        let items: Vec<String> = ty
            .items()
            .iter()
            .enumerate()
            .map(|(k, item)| format!("{} {item}", k + 1))
            .collect();
        b.add(
            format!("{name}_number"),
            Integer,
            Causality::Parameter,
            None,
            (Some(1.0), Some(ty.items().len() as f64)),
            format!(
                "{name} by its item number ({}), for masters that skip enumerations (libcosim, Ecos): the same parameter",
                items.join(", ")
            ),
            Binding::ItemNumber(p),
        );
    }

    let none = (None, None);
    for d in Dof::ALL {
        let (i, n) = (d.index(), d.name());
        for (what, unit, f) in [
            (
                "position",
                dof_unit(i, M, RAD),
                InputField::Position as fn(usize) -> InputField,
            ),
            ("velocity", dof_unit(i, M_S, RAD_S), InputField::Velocity),
            (
                "acceleration",
                dof_unit(i, M_S2, RAD_S2),
                InputField::Acceleration,
            ),
        ] {
            b.add(
                format!("input.{n}.{what}"),
                Real,
                Causality::Input,
                Some(unit),
                none,
                format!("Prescribed {n} {what} (used in input mode)"),
                Binding::Input(f(i)),
            );
        }
    }
    for (name, unit, i) in [
        ("input.sway.force", N_M, 0),
        ("input.heave.force", N_M, 1),
        ("input.roll.moment", NM_M, 2),
    ] {
        b.add(
            name.into(),
            Real,
            Causality::Input,
            Some(unit),
            none,
            "External load on a free body, earth-fixed axes, per unit length".into(),
            Binding::Input(InputField::External(i)),
        );
    }

    for d in Dof::ALL {
        let (i, n) = (d.index(), d.name());
        let fu = dof_unit(i, N_M, NM_M);
        for (what, desc, f) in [
            (
                "total",
                "Total pressure force",
                OutputField::Total as fn(usize) -> OutputField,
            ),
            ("phi_t", "Force from -rho phi_t", OutputField::PhiT),
            (
                "velocity_squared",
                "Force from -rho |grad phi|^2/2",
                OutputField::VelocitySquared,
            ),
            (
                "hydrostatic",
                "Force from -rho g z",
                OutputField::Hydrostatic,
            ),
            (
                "memory",
                "Memory force F* (all but the impulsive part)",
                OutputField::Memory,
            ),
        ] {
            b.add(
                format!("force.{n}.{what}"),
                Real,
                Causality::Output,
                Some(fu),
                none,
                format!("{desc}, {n}, per unit length"),
                Binding::Output(f(i)),
            );
        }
    }
    for r in Dof::ALL {
        for c in Dof::ALL {
            let rot = [r, c].iter().filter(|d| **d == Dof::Roll).count();
            let unit = match rot {
                0 => KG_M,
                1 => KG,
                _ => KG_M2_M,
            };
            b.add(
                format!("impulsive_added_mass.{}_{}", r.name(), c.name()),
                Real,
                Causality::Output,
                Some(unit),
                none,
                format!(
                    "Impulsive added mass M*: {} force per unit {} acceleration",
                    r.name(),
                    c.name()
                ),
                Binding::Output(OutputField::AddedMass(r.index(), c.index())),
            );
        }
    }
    for d in Dof::ALL {
        let (i, n) = (d.index(), d.name());
        for (what, unit, f) in [
            (
                "position",
                dof_unit(i, M, RAD),
                OutputField::Position as fn(usize) -> OutputField,
            ),
            ("velocity", dof_unit(i, M_S, RAD_S), OutputField::Velocity),
            (
                "acceleration",
                dof_unit(i, M_S2, RAD_S2),
                OutputField::Acceleration,
            ),
        ] {
            b.add(
                format!("body.{n}.{what}"),
                Real,
                Causality::Output,
                Some(unit),
                none,
                format!("Body {n} {what}"),
                Binding::Output(f(i)),
            );
        }
    }
    for k in 0..PROBES {
        b.add(
            format!("wave.{}.elevation", k + 1),
            Real,
            Causality::Output,
            Some(M),
            none,
            format!("Free-surface elevation at probe {}", k + 1),
            Binding::Output(OutputField::Elevation(k)),
        );
    }
    Table { variables: b.vars }
}

impl Table {
    /// The table (built once; immutable).
    pub fn get() -> &'static Table {
        static TABLE: OnceLock<Table> = OnceLock::new();
        TABLE.get_or_init(build)
    }

    /// The variable with value reference `vr`.
    pub fn by_vr(&self, vr: u32) -> Option<&Variable> {
        let i = self.variables.binary_search_by_key(&vr, |v| v.vr).ok()?;
        Some(&self.variables[i])
    }

    /// The variable named `name`.
    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The variable bound to input `f`.
    pub fn input(&self, f: InputField) -> &Variable {
        self.variables
            .iter()
            .find(|v| v.binding == Binding::Input(f))
            .expect("every input field is in the table")
    }

    /// The instantiation token (FMI 2 GUID): a digest of the crate version and of every
    /// variable's name, value reference, type, causality, unit, range and start value.
    pub fn token(&self) -> String {
        let mut text = format!("accpot {}\n", env!("CARGO_PKG_VERSION"));
        for v in &self.variables {
            text.push_str(&format!(
                "{}|{}|{:?}|{}|{:?}|{:?}|{:?}|{:?}\n",
                v.name,
                v.vr,
                v.kind,
                v.causality.name(),
                v.unit.map(|u| u.name),
                v.min,
                v.max,
                v.start()
            ));
        }
        let a = fnv1a(text.as_bytes(), 0xcbf2_9ce4_8422_2325);
        let b = fnv1a(text.as_bytes(), 0x6c62_272e_07bb_0142);
        format!(
            "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
            a >> 32,
            (a >> 16) & 0xffff,
            a & 0xffff,
            b >> 48,
            b & 0xffff_ffff_ffff
        )
    }
}

/// FNV-1a, 64 bit, from the given offset basis.
pub fn fnv1a(bytes: &[u8], basis: u64) -> u64 {
    bytes.iter().fold(basis, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_are_unique_and_sorted() {
        let t = Table::get();
        for w in t.variables.windows(2) {
            assert!(w[0].vr < w[1].vr, "{} and {}", w[0].name, w[1].name);
        }
        let mut names: Vec<_> = t.variables.iter().map(|v| v.name.as_str()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), t.variables.len());
    }

    #[test]
    fn every_parameter_round_trips_its_default() {
        let t = Table::get();
        let mut c = Config::default();
        for v in &t.variables {
            if let Binding::Param(p) = v.binding {
                let start = v.start().unwrap();
                p.set(&mut c, &v.name, start.clone()).unwrap();
                assert_eq!(p.get(&c), start, "{}", v.name);
            }
        }
        assert_eq!(c, Config::default());
    }

    /// Every leaf of `Config` is a parameter of the table: a field added to the configuration
    /// without a variable fails here.
    #[test]
    fn every_config_field_is_a_parameter() {
        let text = format!("{:#?}", Config::default());
        let leaves = text
            .lines()
            .map(str::trim)
            .filter(|l| l.ends_with(',') && !l.ends_with("},") && !l.ends_with("],"))
            .count();
        let params = Table::get()
            .variables
            .iter()
            .filter(|v| matches!(v.binding, Binding::Param(_)))
            .count();
        assert_eq!(leaves, params, "{text}");
    }

    /// The declared ranges are those `Config::validate` enforces: just outside a bound is
    /// rejected, naming the parameter.
    #[test]
    fn values_beyond_the_declared_ranges_are_rejected_by_validate() {
        for v in &Table::get().variables {
            let Binding::Param(p) = v.binding else {
                continue;
            };
            for (bound, outside) in [(v.min, -1.0), (v.max, 1.0)] {
                let Some(b) = bound else { continue };
                let mut c = Config::default();
                if v.name == "section.beam" || v.name == "section.draft" {
                    c.section.shape = SectionShape::Box;
                }
                let x = b + outside * (1e-6 * b.abs()).max(1e-3);
                let value = match v.kind {
                    Kind::Integer => Value::Integer((b + outside) as i64),
                    _ => Value::Real(x),
                };
                if p.set(&mut c, &v.name, value).is_err() {
                    continue;
                }
                let e = c
                    .validate()
                    .expect_err(&format!("{} = {x} accepted", v.name));
                assert!(e.message().contains(&v.name), "{}: {e}", v.name);
            }
        }
    }

    #[test]
    fn default_start_values_lie_in_the_declared_ranges() {
        for v in &Table::get().variables {
            let x = match v.start() {
                Some(Value::Real(x)) => x,
                Some(Value::Integer(i)) => i as f64,
                _ => continue,
            };
            assert!(v.min.is_none_or(|m| x >= m), "{}", v.name);
            assert!(v.max.is_none_or(|m| x <= m), "{}", v.name);
        }
    }

    /// Each enumeration parameter has an Integer twin `<name>_number` bound to the same setting,
    /// with the item numbers as its range and the same start.
    #[test]
    fn every_enumeration_has_an_integer_twin_for_the_same_setting() {
        let t = Table::get();
        let mut twins = 0;
        for v in &t.variables {
            if let (Kind::Enumeration(e), Binding::Param(p)) = (v.kind, v.binding) {
                let twin = t
                    .by_name(&format!("{}_number", v.name))
                    .unwrap_or_else(|| panic!("no Integer twin of {}", v.name));
                assert_eq!(twin.kind, Kind::Integer, "{}", twin.name);
                assert_eq!(twin.binding, Binding::ItemNumber(p), "{}", twin.name);
                assert_eq!(twin.causality, Causality::Parameter, "{}", twin.name);
                assert_eq!(
                    (twin.min, twin.max),
                    (Some(1.0), Some(e.items().len() as f64))
                );
                assert_eq!(twin.start(), v.start(), "{}", twin.name);
                twins += 1;
            }
        }
        let bound = t
            .variables
            .iter()
            .filter(|v| matches!(v.binding, Binding::ItemNumber(_)))
            .count();
        assert_eq!(bound, twins);
        assert_eq!(twins, 6);
    }

    #[test]
    fn enumeration_values_are_checked() {
        let mut c = Config::default();
        let e = Param::Shape
            .set(&mut c, "section.shape", Value::Integer(4))
            .unwrap_err();
        assert!(e.message().contains("section.shape"), "{e}");
        Param::Shape
            .set(&mut c, "section.shape", Value::Integer(2))
            .unwrap();
        assert_eq!(c.section.shape, SectionShape::Box);
    }

    #[test]
    fn token_is_stable_and_guid_shaped() {
        let t = Table::get().token();
        assert_eq!(t, Table::get().token());
        assert_eq!(t.len(), 38);
        assert!(t.starts_with('{') && t.ends_with('}'));
    }
}
