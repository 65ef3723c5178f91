//! The configuration of a forced-motion run shared by the accuracy tests: the default settings,
//! `shape`, every degree of freedom fixed but `dof`, forced harmonically at `sigma` with 0.1 m
//! (sway, heave) or 1 degree (roll).
#![allow(dead_code)]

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
