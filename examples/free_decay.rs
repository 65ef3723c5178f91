//! Free heave decay of the half-submerged circle released from an offset: prints the motion.
//!
//!     cargo run --release --example free_decay [-- OFFSET]
#[macro_use]
#[path = "support/out.rs"]
mod out;

use accpot::{Config, MotionMode};
fn main() {
    let offset: f64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(0.2);
    let mut c = Config::default();
    c.motion[1].mode = MotionMode::Free;
    c.motion[1].initial_position = offset;
    c.solver.step = 0.05;
    let mut s = accpot::Simulation::new(c).unwrap();
    outln!("time,heave,velocity,acceleration,force");
    for k in 1..=800 {
        s.step_to(k as f64 * 0.05).unwrap();
        let o = s.outputs();
        if k % 4 == 0 {
            outln!(
                "{:.3},{:.6},{:.6},{:.6},{:.3}",
                o.time,
                o.position[1],
                o.velocity[1],
                o.acceleration[1],
                o.force_total[1]
            );
        }
    }
}
