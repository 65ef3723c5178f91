//! The exponential integral of a complex argument, for the frequency-domain references of the
//! tests (`ursell.rs`, `frank.rs`).
#![allow(dead_code)]

use nalgebra::Complex;

/// Euler's constant.
const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

/// E1(z) by its power series (principal branch; `z` with a negative zero imaginary part lies on
/// the lower side of the cut), accurate for |z| up to about 15.
pub fn e1(z: Complex<f64>) -> Complex<f64> {
    let mut sum = Complex::new(0.0, 0.0);
    let mut term = Complex::new(1.0, 0.0);
    for n in 1..300 {
        term = -term * z / n as f64;
        let add = term / n as f64;
        sum += add;
        if add.norm() < 1e-18 * sum.norm().max(1.0) {
            break;
        }
    }
    -EULER_GAMMA - z.ln() - sum
}
