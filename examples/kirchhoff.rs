//! Free tumbling of a rectangle (30 m x 20 m) in unbounded fluid, the Kirchhoff problem: prints
//! the motion, the drift of the energy `(1/2) U^T (M + M*) U`, and the hydrodynamic force of the
//! pressure integral against the force from the fluid's impulse that moves the body
//! (`accpot::forces::impulse_memory_force`, see docs/method.md). The two agree for the exact
//! potential; on the box the sharp corners make the second-derivative terms of eq. (18)
//! non-integrable and the pressure integral is off.
//!
//!     cargo run --release --example kirchhoff [-- V_SWAY V_HEAVE OMEGA STEPS]
#![allow(clippy::needless_range_loop)]

#[macro_use]
#[path = "support/out.rs"]
mod out;

use accpot::forces::impulse_memory_force;
use accpot::{Config, MotionMode, SectionShape, Simulation};
fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|x| x.parse().unwrap())
        .collect();
    let v = if a.len() >= 3 {
        [a[0], a[1], a[2]]
    } else {
        [0.5, 0.3, 0.05]
    };
    let steps = a.get(3).copied().unwrap_or(1000.0) as usize;
    let mut c = Config::default();
    c.section.shape = SectionShape::Box;
    c.section.beam = 30.0;
    c.fluid.free_surface = false;
    for i in 0..3 {
        c.motion[i].mode = MotionMode::Free;
        c.motion[i].amplitude = 0.0;
        c.motion[i].initial_velocity = v[i];
    }
    let mut s = Simulation::new(c).unwrap();
    let rb = s.rigid_body_properties();
    let energy = |s: &Simulation| {
        let o = s.outputs();
        let (m, _) = rb.mass_matrix(o.position[2]);
        let mut e = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                e += 0.5 * o.velocity[i] * (m[i][j] + o.impulsive_added_mass[i][j]) * o.velocity[j];
            }
        }
        e
    };
    let e0 = energy(&s);
    for k in 1..=steps {
        s.step_to(k as f64 * 0.05).unwrap();
        if k % (steps / 10).max(1) == 0 {
            let o = s.outputs();
            // The hydrodynamic force from the impulse: memory part minus M* dU/dt.
            let mut kf = impulse_memory_force(&o.impulsive_added_mass, o.velocity);
            for i in 0..3 {
                for j in 0..3 {
                    kf[i] -= o.impulsive_added_mass[i][j] * o.acceleration[j];
                }
            }
            outln!(
                "t {:6.2} pos [{:8.4} {:8.4} {:7.4}] vel [{:8.5} {:8.5} {:8.5}] force: pressure [{:10.3e} {:10.3e} {:10.3e}] impulse [{:10.3e} {:10.3e} {:10.3e}] energy drift {:.3e}",
                o.time,
                o.position[0],
                o.position[1],
                o.position[2],
                o.velocity[0],
                o.velocity[1],
                o.velocity[2],
                o.force_total[0],
                o.force_total[1] - o.force_hydrostatic[1],
                o.force_total[2],
                kf[0],
                kf[1],
                kf[2],
                energy(&s) / e0 - 1.0
            );
        }
    }
}
