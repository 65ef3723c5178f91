//! The convergence cases of the paper's Figs. 3-11 (Sect. 4.2), sigma = 1.6 rad/s, shared by
//! `tests/formulations_convergence.rs` and `examples/convergence.rs`.
#![allow(dead_code)]

use accpot::analysis::{Coefficients, forced_coefficients};
use accpot::bench::PAPER_FS_WAVELENGTHS;
use accpot::{Config, Dof, Formulation, MotionMode, Result, SectionShape};
use std::f64::consts::PI;

/// Forcing frequency \[rad/s].
pub const SIGMA: f64 = 1.6;
/// Periods per run: a ramp of two periods, then the analysed last three.
pub const PERIODS: usize = 6;

/// One figure of the study.
#[derive(Debug, Clone, Copy)]
pub struct Case {
    /// Short name (file names).
    pub name: &'static str,
    /// The paper's figure.
    pub figure: usize,
    /// Title.
    pub title: &'static str,
    /// Section.
    pub shape: SectionShape,
    /// Free surface (false: unbounded fluid).
    pub free_surface: bool,
    /// The forced degree of freedom.
    pub forced: Dof,
    /// Amplitude of the forced motion \[m or rad].
    pub amplitude: f64,
    /// An added roll of 45 degrees at 0.6 sigma.
    pub added_roll: bool,
}

/// Figs. 3-11.
pub const CASES: [Case; 9] = [
    Case {
        name: "fig03_submerged_sway",
        figure: 3,
        title: "Forced sway of a circle in unbounded fluid",
        shape: SectionShape::Circle,
        free_surface: false,
        forced: Dof::Sway,
        amplitude: 0.1,
        added_roll: false,
    },
    Case {
        name: "fig04_submerged_sway_roll",
        figure: 4,
        title: "Forced sway with roll of a circle in unbounded fluid",
        shape: SectionShape::Circle,
        free_surface: false,
        forced: Dof::Sway,
        amplitude: 0.1,
        added_roll: true,
    },
    Case {
        name: "fig05_circle_sway",
        figure: 5,
        title: "Forced sway of a circle in a free surface",
        shape: SectionShape::Circle,
        free_surface: true,
        forced: Dof::Sway,
        amplitude: 0.1,
        added_roll: false,
    },
    Case {
        name: "fig06_circle_sway_roll",
        figure: 6,
        title: "Forced sway with roll of a circle in a free surface",
        shape: SectionShape::Circle,
        free_surface: true,
        forced: Dof::Sway,
        amplitude: 0.1,
        added_roll: true,
    },
    Case {
        name: "fig07_circle_heave",
        figure: 7,
        title: "Forced heave of a circle in a free surface",
        shape: SectionShape::Circle,
        free_surface: true,
        forced: Dof::Heave,
        amplitude: 0.1,
        added_roll: false,
    },
    Case {
        name: "fig08_circle_heave_roll",
        figure: 8,
        title: "Forced heave with roll of a circle in a free surface",
        shape: SectionShape::Circle,
        free_surface: true,
        forced: Dof::Heave,
        amplitude: 0.1,
        added_roll: true,
    },
    Case {
        name: "fig09_box_sway",
        figure: 9,
        title: "Forced sway of a box barge in a free surface",
        shape: SectionShape::Box,
        free_surface: true,
        forced: Dof::Sway,
        amplitude: 0.1,
        added_roll: false,
    },
    Case {
        name: "fig10_box_heave",
        figure: 10,
        title: "Forced heave of a box barge in a free surface",
        shape: SectionShape::Box,
        free_surface: true,
        forced: Dof::Heave,
        amplitude: 0.1,
        added_roll: false,
    },
    Case {
        name: "fig11_box_roll",
        figure: 11,
        title: "Forced roll of a box barge in a free surface",
        shape: SectionShape::Box,
        free_surface: true,
        forced: Dof::Roll,
        amplitude: PI / 180.0,
        added_roll: false,
    },
];

/// The mesh of the study: `body_panels` on the contour, `fs_nodes_per_wavelength`, and no
/// refinement next to the body (`mesh.fs_refinement = 1`) so that steps down to about T/10
/// are stable.
#[derive(Debug, Clone, Copy)]
pub struct Mesh {
    /// `mesh.body_panels`.
    pub body_panels: usize,
    /// `mesh.fs_nodes_per_wavelength`.
    pub fs_nodes_per_wavelength: f64,
}

/// The paper's resolution: about 150 panels, 25 nodes per wavelength over four wavelengths.
pub const PAPER_MESH: Mesh = Mesh {
    body_panels: 150,
    fs_nodes_per_wavelength: 25.0,
};

/// A coarse mesh for the tests.
pub const TEST_MESH: Mesh = Mesh {
    body_panels: 80,
    fs_nodes_per_wavelength: 16.0,
};

impl Case {
    /// The configuration of the case.
    pub fn config(&self, formulation: Formulation, mesh: Mesh) -> Config {
        let mut c = Config::default();
        c.section.shape = self.shape;
        c.fluid.free_surface = self.free_surface;
        c.mesh.body_panels = mesh.body_panels;
        c.mesh.fs_nodes_per_wavelength = mesh.fs_nodes_per_wavelength;
        c.mesh.fs_wavelengths = PAPER_FS_WAVELENGTHS;
        c.mesh.fs_refinement = 1.0;
        // The grid is sized by the forcing frequency, also when a slower roll is added.
        c.mesh.wave_frequency = SIGMA;
        c.solver.formulation = formulation;
        c.ramp_time = 2.0 * 2.0 * PI / SIGMA;
        for m in c.motion.iter_mut() {
            m.mode = MotionMode::Fixed;
            m.amplitude = 0.0;
        }
        let f = &mut c.motion[self.forced.index()];
        f.mode = MotionMode::Harmonic;
        f.amplitude = self.amplitude;
        f.frequency = SIGMA;
        if self.added_roll {
            let r = &mut c.motion[Dof::Roll.index()];
            r.mode = MotionMode::Harmonic;
            r.amplitude = PI / 4.0;
            r.frequency = 0.6 * SIGMA;
        }
        c
    }

    /// Run the case at `nt` steps per period.
    pub fn run(&self, formulation: Formulation, mesh: Mesh, nt: usize) -> Result<Coefficients> {
        forced_coefficients(&self.config(formulation, mesh), self.forced, PERIODS, nt)
    }
}
