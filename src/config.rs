//! Every parameter of a simulation, with its meaning, unit, default and valid range.
//!
//! The names in the doc comments (`section.radius`, `motion.heave.amplitude`, ...) are the FMU's
//! parameter names and the CLI's option names; the conventions are in `docs/conventions.md`.
//! [`Config::validate`] checks every value and names the offending parameter and its valid range.

use crate::error::{Error, ErrorKind, Result};
use std::path::PathBuf;

/// The three rigid-body degrees of freedom of the section, in this order everywhere.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Dof {
    /// Horizontal translation of the body origin along +y \[m].
    Sway = 0,
    /// Vertical translation of the body origin along +z \[m].
    Heave = 1,
    /// Rotation about the x axis through the body origin, positive turning +y towards +z \[rad].
    Roll = 2,
}

impl Dof {
    /// All degrees of freedom in index order.
    pub const ALL: [Dof; 3] = [Dof::Sway, Dof::Heave, Dof::Roll];

    /// Index 0, 1, 2.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The lower-case name used in parameter and output names.
    pub fn name(self) -> &'static str {
        match self {
            Dof::Sway => "sway",
            Dof::Heave => "heave",
            Dof::Roll => "roll",
        }
    }

    /// Parse a lower-case name.
    pub fn parse(s: &str) -> Option<Dof> {
        Dof::ALL.into_iter().find(|d| d.name() == s)
    }
}

/// The shape of the section.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SectionShape {
    /// Circle of `section.radius`, centre `section.submergence` below calm water.
    Circle,
    /// Rectangle of `section.beam` by `section.draft` (freeboard equal to the draft).
    Box,
    /// Closed contour read from `section.offsets_file`.
    Offsets,
}

impl SectionShape {
    /// Names as used by the FMU enumeration and the CLI.
    pub const NAMES: [&'static str; 3] = ["circle", "box", "offsets"];

    /// Parse a name.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "circle" => Some(Self::Circle),
            "box" => Some(Self::Box),
            "offsets" => Some(Self::Offsets),
            _ => None,
        }
    }

    /// The name.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

/// Index of `s` among enumeration item `names`, with `-` read as `_` (CLI spelling).
fn name_index(names: &[&str], s: &str) -> Option<usize> {
    let s = s.replace('-', "_");
    names.iter().position(|n| *n == s)
}

/// How phi_t on the body is obtained (paper Sects. 2.3, 3.1-3.4 and 4.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Formulation {
    /// Bandyk & Beck, body condition eq. (18), with the impulsive/memory split.
    Bandyk,
    /// Wu & Eatock Taylor, eq. (29).
    Wu,
    /// Kang, eq. (32), BVP for the body-frame time derivative.
    Kang,
    /// Tanizawa, eq. (34), needs the local radius of curvature.
    Tanizawa,
    /// Cointe et al. / van Daalen, curvilinear eq. (36).
    Cointe,
    /// First-order backward differencing of phi in time with the moving-node correction.
    BackwardDifference,
}

impl Formulation {
    /// Names as used by the FMU enumeration; the CLI also accepts `backward-difference`.
    pub const NAMES: [&'static str; 6] = [
        "bandyk",
        "wu",
        "kang",
        "tanizawa",
        "cointe",
        "backward_difference",
    ];

    /// All formulations in enumeration order.
    pub const ALL: [Formulation; 6] = [
        Self::Bandyk,
        Self::Wu,
        Self::Kang,
        Self::Tanizawa,
        Self::Cointe,
        Self::BackwardDifference,
    ];

    /// Parse a name (`backward-difference` and `backward_difference` are both accepted).
    pub fn parse(s: &str) -> Option<Self> {
        name_index(&Self::NAMES, s).map(|i| Self::ALL[i])
    }

    /// The name.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

/// How the body's wetted surface meets the free surface (`mesh.waterline`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Waterline {
    /// The contour is cut exactly at z = 0 every evaluation, with a fixed number of panels per
    /// smooth piece: the wetted surface changes continuously with the motion.
    Exact,
    /// The paper's fixed-panel technique (Sect. 4.3): panels fixed to the body, each part of the
    /// problem while its middle is below z = 0; the wetted surface changes by whole panels.
    FixedPanels,
}

impl Waterline {
    /// Names as used by the FMU enumeration and the CLI.
    pub const NAMES: [&'static str; 2] = ["exact", "fixed_panels"];

    /// All treatments in enumeration order.
    pub const ALL: [Waterline; 2] = [Self::Exact, Self::FixedPanels];

    /// Parse a name (`fixed-panels` and `fixed_panels` are both accepted).
    pub fn parse(s: &str) -> Option<Self> {
        name_index(&Self::NAMES, s).map(|i| Self::ALL[i])
    }

    /// The name.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

/// How one degree of freedom moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionMode {
    /// Held at `initial_position`.
    Fixed,
    /// `x(t) = initial_position + r(t) A sin(sigma t + phase)`, `r` the start-up ramp.
    Harmonic,
    /// Position, velocity and acceleration supplied by the host (`input.<dof>.*`).
    Input,
    /// Solved from the coupled equations of motion.
    Free,
}

impl MotionMode {
    /// Names as used by the FMU enumeration and the CLI.
    pub const NAMES: [&'static str; 4] = ["fixed", "harmonic", "input", "free"];

    /// All modes in enumeration order.
    pub const ALL: [MotionMode; 4] = [Self::Fixed, Self::Harmonic, Self::Input, Self::Free];

    /// Parse a name.
    pub fn parse(s: &str) -> Option<Self> {
        Self::NAMES
            .iter()
            .position(|n| *n == s)
            .map(|i| Self::ALL[i])
    }

    /// The name.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

/// The section (`section.*`).
#[derive(Debug, Clone, PartialEq)]
pub struct SectionParams {
    /// `section.shape`; default circle.
    pub shape: SectionShape,
    /// `section.radius` \[m], circle radius; default 10; range (0, 1e4].
    pub radius: f64,
    /// `section.beam` \[m], box beam; default 20; range (0, 1e4].
    pub beam: f64,
    /// `section.draft` \[m], box draft; default 10; range (0, 1e4].
    pub draft: f64,
    /// `section.submergence` \[m], depth of the circle's centre below calm water (0 is
    /// half-submerged); default 0; range \[0, 1e4] with the free surface, ignored without.
    pub submergence: f64,
    /// `section.offsets_file`: path of the offsets file (see `docs/offsets.md`); default none.
    pub offsets_file: Option<PathBuf>,
}

/// The fluid (`fluid.*`).
#[derive(Debug, Clone, PartialEq)]
pub struct FluidParams {
    /// `fluid.density` \[kg/m3]; default 1025; range (0, 1e5].
    pub density: f64,
    /// `fluid.gravity` \[m/s2]; default 9.81; range (0, 1e3].
    pub gravity: f64,
    /// `fluid.free_surface`: linearised free surface on z = 0 (true) or unbounded fluid (false);
    /// default true.
    pub free_surface: bool,
}

/// The discretisation (`mesh.*`).
#[derive(Debug, Clone, PartialEq)]
pub struct MeshParams {
    /// `mesh.body_panels`: panels on the whole section contour (about half are wetted for the
    /// half-submerged circle); default 150; range \[16, 4000].
    pub body_panels: usize,
    /// `mesh.fs_nodes_per_wavelength`: free-surface nodes per wavelength of the shortest wave;
    /// default 25; range \[8, 400].
    pub fs_nodes_per_wavelength: f64,
    /// `mesh.fs_wavelengths`: length of the uniformly spaced free surface on each side, in
    /// wavelengths of the longest wave; default 8 (the paper's 4 leave the small heave damping of
    /// the box 1.8% high, docs/method.md); range \[0.5, 100].
    pub fs_wavelengths: f64,
    /// `mesh.beach_wavelengths`: length of the stretched, damped outer free surface (the beach)
    /// on each side, in wavelengths of the longest wave; default 8; range \[0.5, 100].
    pub beach_wavelengths: f64,
    /// `mesh.far_field_wavelengths`: length of the coarse, fully damped far field beyond the
    /// beach on each side (spacing growing by 1.2 per node, so it costs a few nodes), in
    /// wavelengths of the longest wave; it carries the body's non-radiating near field, which
    /// decays only algebraically; default 32; range \[0, 1000].
    pub far_field_wavelengths: f64,
    /// `mesh.beach_growth`: ratio of successive node spacings in the beach; default 1.04;
    /// range \[1, 1.5].
    pub beach_growth: f64,
    /// `mesh.beach_strength`: peak damping rate of the beach over the wave frequency;
    /// default 1; range \[0, 10].
    pub beach_strength: f64,
    /// `mesh.desingularisation`: height of each free-surface source above its node over the
    /// local node spacing; default 3; range \[0.1, 5].
    pub desingularisation: f64,
    /// `mesh.fs_refinement`: uniform spacing over the spacing next to the body; default 10;
    /// range \[1, 100].
    pub fs_refinement: f64,
    /// `mesh.fs_clearance` \[m]: distance from the waterline at rest to the first free-surface
    /// node (the near nodes then follow the moving waterline); 0 (the default) is a quarter of
    /// the spacing next to the body; range 0 or \[a tenth of the spacing next to the body, 1e3]
    /// (the lower bound is checked when the grid is laid out).
    pub fs_clearance: f64,
    /// `mesh.wave_frequency` \[rad/s]: frequency whose deep-water wavelength sizes the free
    /// surface; 0 (the default) takes the harmonic forcing frequencies (the highest for the node
    /// spacing, the lowest for the extent), or the heave natural frequency estimate when no degree
    /// of freedom is harmonic; range 0 or \[0.01, 100].
    pub wave_frequency: f64,
    /// `mesh.waterline`: exact (the default) or fixed_panels, see [`Waterline`].
    pub waterline: Waterline,
}

/// The time integration (`solver.*`).
#[derive(Debug, Clone, PartialEq)]
pub struct SolverParams {
    /// `solver.formulation`; default bandyk.
    pub formulation: Formulation,
    /// `solver.step` \[s], the largest internal time step; 0 (the default) takes 20 steps per
    /// period of the shortest wave the free surface is sized for (`mesh.wave_frequency` or the
    /// fastest forcing; in unbounded fluid the fastest forcing, or 0.05 s); range 0 or (0, 1e3],
    /// and on a free surface at least 5 steps per that period.
    pub step: f64,
}

/// The motion of one degree of freedom (`motion.<dof>.*`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DofMotion {
    /// `motion.<dof>.mode`; default fixed (heave: harmonic).
    pub mode: MotionMode,
    /// `motion.<dof>.amplitude` \[m or rad]; default 0 (heave 0.1); range \[0, 1e3].
    pub amplitude: f64,
    /// `motion.<dof>.frequency` sigma \[rad/s]; default 1.6; range \[1e-3, 1e3].
    pub frequency: f64,
    /// `motion.<dof>.phase` \[rad]; default 0; any finite value.
    pub phase: f64,
    /// `motion.<dof>.initial_position` \[m or rad]; default 0; any finite value.
    pub initial_position: f64,
    /// `motion.<dof>.initial_velocity` \[m/s or rad/s] of a free degree of freedom; default 0.
    pub initial_velocity: f64,
}

impl Default for DofMotion {
    fn default() -> Self {
        Self {
            mode: MotionMode::Fixed,
            amplitude: 0.0,
            frequency: 1.6,
            phase: 0.0,
            initial_position: 0.0,
            initial_velocity: 0.0,
        }
    }
}

/// The rigid body (`body.*`), used by free degrees of freedom.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyParams {
    /// `body.mass` \[kg/m]; 0 (the default) is the displaced mass rho A; range 0 or (0, 1e12].
    pub mass: f64,
    /// `body.inertia` \[kg m2/m] about the centre of gravity; 0 (the default) is that of a uniform
    /// lamina of the submerged area's radius of gyration, m (B^2 + 4 T^2)/12... see the docs;
    /// range 0 or (0, 1e15].
    pub inertia: f64,
    /// `body.cog_y` \[m], centre of gravity in body axes; default 0.
    pub cog_y: f64,
    /// `body.cog_z` \[m], centre of gravity in body axes; default 0.
    pub cog_z: f64,
}

impl Default for BodyParams {
    fn default() -> Self {
        Self {
            mass: 0.0,
            inertia: 0.0,
            cog_y: 0.0,
            cog_z: 0.0,
        }
    }
}

/// Number of wave probes.
pub const PROBES: usize = 4;

/// Every parameter of a simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// The section.
    pub section: SectionParams,
    /// The fluid.
    pub fluid: FluidParams,
    /// The discretisation.
    pub mesh: MeshParams,
    /// The time integration.
    pub solver: SolverParams,
    /// Motion per degree of freedom, indexed by [`Dof::index`].
    pub motion: [DofMotion; 3],
    /// `motion.ramp_time` \[s]: length of the start-up ramp of harmonic motions; a negative value
    /// (the default, -1) is two periods of the slowest harmonic motion; range \[-1, 1e6].
    pub ramp_time: f64,
    /// The rigid body.
    pub body: BodyParams,
    /// `probe.<k>.y` \[m]: earth-fixed y positions of the wave probes; defaults 15, 30, 60, 120.
    pub probes: [f64; PROBES],
}

impl Default for Config {
    /// The paper's forced heave of the half-submerged circle R = 10 m, 0.1 m at 1.6 rad/s.
    fn default() -> Self {
        let mut motion = [DofMotion::default(); 3];
        motion[Dof::Heave.index()].mode = MotionMode::Harmonic;
        motion[Dof::Heave.index()].amplitude = 0.1;
        Self {
            section: SectionParams {
                shape: SectionShape::Circle,
                radius: 10.0,
                beam: 20.0,
                draft: 10.0,
                submergence: 0.0,
                offsets_file: None,
            },
            fluid: FluidParams {
                density: 1025.0,
                gravity: 9.81,
                free_surface: true,
            },
            mesh: MeshParams {
                body_panels: 150,
                fs_nodes_per_wavelength: 25.0,
                fs_wavelengths: 8.0,
                beach_wavelengths: 8.0,
                far_field_wavelengths: 32.0,
                beach_growth: 1.04,
                beach_strength: 1.0,
                desingularisation: 3.0,
                fs_refinement: 10.0,
                fs_clearance: 0.0,
                wave_frequency: 0.0,
                waterline: Waterline::Exact,
            },
            solver: SolverParams {
                formulation: Formulation::Bandyk,
                step: 0.0,
            },
            motion,
            ramp_time: -1.0,
            body: BodyParams::default(),
            probes: [15.0, 30.0, 60.0, 120.0],
        }
    }
}

fn check_range(name: &str, v: f64, lo: f64, hi: f64, lo_open: bool) -> Result<()> {
    let lo_ok = if lo_open { v > lo } else { v >= lo };
    if !v.is_finite() || !lo_ok || v > hi {
        let l = if lo_open { "(" } else { "[" };
        return Err(Error::parameter(
            name,
            v,
            &format!("must be a finite number in {l}{lo}, {hi}]"),
        ));
    }
    Ok(())
}

fn check_finite(name: &str, v: f64) -> Result<()> {
    if !v.is_finite() {
        return Err(Error::parameter(name, v, "must be a finite number"));
    }
    Ok(())
}

impl Config {
    /// Check every parameter; the error names the first offending one and its valid range.
    pub fn validate(&self) -> Result<()> {
        let s = &self.section;
        match s.shape {
            SectionShape::Circle => check_range("section.radius", s.radius, 0.0, 1e4, true)?,
            SectionShape::Box => {
                check_range("section.beam", s.beam, 0.0, 1e4, true)?;
                check_range("section.draft", s.draft, 0.0, 1e4, true)?;
            }
            SectionShape::Offsets => {
                if s.offsets_file.is_none() {
                    return Err(Error::new(
                        ErrorKind::InvalidParameter,
                        "parameter `section.offsets_file` is empty: section.shape = offsets needs a file",
                    ));
                }
            }
        }
        check_range("section.submergence", s.submergence, 0.0, 1e4, false)?;
        if s.shape == SectionShape::Circle
            && self.fluid.free_surface
            && s.submergence > 0.0
            && s.submergence < s.radius
        {
            // A partly submerged circle with its centre below the waterline is allowed; nothing to do.
        }
        let f = &self.fluid;
        check_range("fluid.density", f.density, 0.0, 1e5, true)?;
        check_range("fluid.gravity", f.gravity, 0.0, 1e3, true)?;
        let m = &self.mesh;
        if !(16..=4000).contains(&m.body_panels) {
            return Err(Error::parameter(
                "mesh.body_panels",
                m.body_panels,
                "must be an integer in [16, 4000]",
            ));
        }
        check_range(
            "mesh.fs_nodes_per_wavelength",
            m.fs_nodes_per_wavelength,
            8.0,
            400.0,
            false,
        )?;
        check_range("mesh.fs_wavelengths", m.fs_wavelengths, 0.5, 100.0, false)?;
        check_range(
            "mesh.beach_wavelengths",
            m.beach_wavelengths,
            0.5,
            100.0,
            false,
        )?;
        check_range(
            "mesh.far_field_wavelengths",
            m.far_field_wavelengths,
            0.0,
            1000.0,
            false,
        )?;
        check_range("mesh.beach_growth", m.beach_growth, 1.0, 1.5, false)?;
        check_range("mesh.beach_strength", m.beach_strength, 0.0, 10.0, false)?;
        check_range(
            "mesh.desingularisation",
            m.desingularisation,
            0.1,
            5.0,
            false,
        )?;
        check_range("mesh.fs_refinement", m.fs_refinement, 1.0, 100.0, false)?;
        if m.fs_clearance != 0.0 {
            check_range("mesh.fs_clearance", m.fs_clearance, 0.0, 1e3, true)?;
        }
        if m.wave_frequency != 0.0 {
            check_range("mesh.wave_frequency", m.wave_frequency, 0.01, 100.0, false)?;
        }
        check_range("solver.step", self.solver.step, 0.0, 1e3, false)?;
        for d in Dof::ALL {
            let mo = &self.motion[d.index()];
            let n = d.name();
            check_range(
                &format!("motion.{n}.amplitude"),
                mo.amplitude,
                0.0,
                1e3,
                false,
            )?;
            check_range(
                &format!("motion.{n}.frequency"),
                mo.frequency,
                1e-3,
                1e3,
                false,
            )?;
            check_finite(&format!("motion.{n}.phase"), mo.phase)?;
            check_finite(&format!("motion.{n}.initial_position"), mo.initial_position)?;
            check_finite(&format!("motion.{n}.initial_velocity"), mo.initial_velocity)?;
        }
        check_range("motion.ramp_time", self.ramp_time, -1.0, 1e6, false)?;
        let b = &self.body;
        if b.mass != 0.0 {
            check_range("body.mass", b.mass, 0.0, 1e12, true)?;
        }
        if b.inertia != 0.0 {
            check_range("body.inertia", b.inertia, 0.0, 1e15, true)?;
        }
        check_finite("body.cog_y", b.cog_y)?;
        check_finite("body.cog_z", b.cog_z)?;
        for (k, p) in self.probes.iter().enumerate() {
            check_finite(&format!("probe.{}.y", k + 1), *p)?;
        }
        Ok(())
    }

    /// The frequencies \[rad/s] of the harmonic motions with a positive amplitude.
    pub fn harmonic_frequencies(&self) -> impl Iterator<Item = f64> + '_ {
        self.motion
            .iter()
            .filter(|m| m.mode == MotionMode::Harmonic && m.amplitude > 0.0)
            .map(|m| m.frequency)
    }

    /// The start-up ramp length in seconds, resolving the automatic default.
    pub fn ramp_duration(&self) -> f64 {
        if self.ramp_time >= 0.0 {
            return self.ramp_time;
        }
        let slowest = self.harmonic_frequencies().fold(f64::INFINITY, f64::min);
        if slowest.is_finite() {
            2.0 * 2.0 * std::f64::consts::PI / slowest
        } else {
            0.0
        }
    }
}
