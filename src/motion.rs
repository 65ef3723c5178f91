//! Prescribed motion of each degree of freedom and the start-up ramp.
//!
//! Harmonic: `x(t) = x0 + r(t) A sin(sigma t + phase)` with the ramp
//! `r(t) = (1 - cos(pi t / T_r)) / 2` for `t < T_r` and 1 after; velocity and acceleration are
//! the exact derivatives of that product. Input: the host's position, velocity and acceleration
//! at the last communication point `t_in`, extrapolated with constant acceleration,
//! `x(t) = p + v (t - t_in) + a (t - t_in)^2 / 2`.

use crate::config::{DofMotion, MotionMode};
use crate::math::Real;

/// Position, velocity and acceleration of one degree of freedom.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DofState {
    /// Position \[m or rad].
    pub x: Real,
    /// Velocity.
    pub v: Real,
    /// Acceleration.
    pub a: Real,
}

/// The start-up ramp and its first two derivatives at `t` for a ramp of length `tr`.
pub fn ramp(t: Real, tr: Real) -> (Real, Real, Real) {
    if tr <= 0.0 || t >= tr {
        return (1.0, 0.0, 0.0);
    }
    if t <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let w = std::f64::consts::PI / tr;
    (
        0.5 * (1.0 - (w * t).cos()),
        0.5 * w * (w * t).sin(),
        0.5 * w * w * (w * t).cos(),
    )
}

/// The prescribed state of a harmonic or fixed degree of freedom at `t`.
pub fn prescribed(m: &DofMotion, t: Real, ramp_time: Real) -> DofState {
    match m.mode {
        MotionMode::Harmonic => {
            let (r, r1, r2) = ramp(t, ramp_time);
            let w = m.frequency;
            let (s, c) = (w * t + m.phase).sin_cos();
            let a = m.amplitude;
            DofState {
                x: m.initial_position + r * a * s,
                v: r1 * a * s + r * a * w * c,
                a: r2 * a * s + 2.0 * r1 * a * w * c - r * a * w * w * s,
            }
        }
        _ => DofState {
            x: m.initial_position,
            v: 0.0,
            a: 0.0,
        },
    }
}

/// Constant-acceleration extrapolation of a host-supplied state from `t_in` to `t`.
pub fn extrapolate(p: Real, v: Real, a: Real, t_in: Real, t: Real) -> DofState {
    let tau = t - t_in;
    DofState {
        x: p + v * tau + 0.5 * a * tau * tau,
        v: v + a * tau,
        a,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn harmonic_derivatives_are_consistent() {
        let m = DofMotion {
            mode: MotionMode::Harmonic,
            amplitude: 0.7,
            frequency: 1.3,
            phase: 0.4,
            ..Default::default()
        };
        let tr = 5.0;
        for t in [0.3, 2.0, 4.9, 7.0] {
            let h = 1e-5;
            let s0 = prescribed(&m, t - h, tr);
            let s1 = prescribed(&m, t + h, tr);
            let s = prescribed(&m, t, tr);
            assert!(((s1.x - s0.x) / (2.0 * h) - s.v).abs() < 1e-8);
            assert!(((s1.v - s0.v) / (2.0 * h) - s.a).abs() < 1e-8);
        }
        assert_eq!(prescribed(&m, 0.0, tr).x, 0.0);
    }
}
