//! The configuration of a forced-motion run shared by the accuracy tests: the default settings,
//! `shape`, every degree of freedom fixed but `dof`, forced harmonically at `sigma` with 0.1 m
//! (sway, heave) or 1 degree (roll).
#![allow(dead_code)]

use accpot::analysis::forced_coefficients;
use accpot::{Config, Dof, MotionMode, SectionShape};

pub fn config(shape: SectionShape, dof: Dof, sigma: f64) -> Config {
    let mut c = Config::default();
    c.section.shape = shape;
    for m in c.motion.iter_mut() {
        m.mode = MotionMode::Fixed;
        m.amplitude = 0.0;
    }
    let m = &mut c.motion[dof.index()];
    m.mode = MotionMode::Harmonic;
    m.frequency = sigma;
    m.amplitude = if dof == Dof::Roll {
        1f64.to_radians()
    } else {
        0.1
    };
    c
}

/// The forced column of `dof` from a run of `c` (7 periods, 50 steps a period) over `rho`, as
/// column `dof` of an (added mass, damping) table, the other columns zero.
pub fn column(c: &Config, dof: Dof, rho: f64) -> ([[f64; 3]; 3], [[f64; 3]; 3]) {
    let r = forced_coefficients(c, dof, 7, 50).unwrap();
    let j = dof.index();
    let mut out = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
    for i in 0..3 {
        out.0[i][j] = r.added_mass[i] / rho;
        out.1[i][j] = r.damping[i] / rho;
    }
    out
}
