//! Numeric types and small helpers used everywhere.
//!
//! Points and vectors live in the (y, z) plane: y horizontal, z up (see `docs/conventions.md`).

/// The floating-point type of the crate.
pub type Real = f64;

/// A point or vector in the (y, z) plane.
pub type Vec2 = nalgebra::Vector2<Real>;

/// A 3x3 matrix over the degrees of freedom (sway, heave, roll).
pub type Mat3 = nalgebra::Matrix3<Real>;

/// A 3-vector over the degrees of freedom (sway, heave, roll).
pub type Vec3 = nalgebra::Vector3<Real>;

/// The 2D cross product `a_y b_z - a_z b_y` (the x component of `a x b`).
#[inline]
pub fn cross(a: Vec2, b: Vec2) -> Real {
    a.x * b.y - a.y * b.x
}

/// `e_x x a`: `a` turned by +90 degrees (from +y towards +z).
#[inline]
pub fn rot90(a: Vec2) -> Vec2 {
    Vec2::new(-a.y, a.x)
}

/// `a` turned by `angle` (positive from +y towards +z).
#[inline]
pub fn rotate(a: Vec2, angle: Real) -> Vec2 {
    let (s, c) = angle.sin_cos();
    Vec2::new(c * a.x - s * a.y, s * a.x + c * a.y)
}

/// Gauss-Legendre nodes and weights on \[0, 1] for `n` points (n in 1..=16 precomputed by
/// Newton iteration on the Legendre polynomial).
pub fn gauss_legendre(n: usize) -> (Vec<Real>, Vec<Real>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    let m = n.div_ceil(2);
    for i in 0..m {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let mut p1 = 1.0;
            let mut p2 = 0.0;
            for j in 0..n {
                let p3 = p2;
                p2 = p1;
                p1 = ((2 * j + 1) as f64 * z * p2 - j as f64 * p3) / (j + 1) as f64;
            }
            dp = n as f64 * (z * p1 - p2) / (z * z - 1.0);
            let z1 = z;
            z = z1 - p1 / dp;
            if (z - z1).abs() < 1e-15 {
                break;
            }
        }
        x[i] = 0.5 * (1.0 - z);
        x[n - 1 - i] = 0.5 * (1.0 + z);
        w[i] = 1.0 / ((1.0 - z * z) * dp * dp);
        w[n - 1 - i] = w[i];
    }
    (x, w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_integrates_polynomials_exactly() {
        for n in 1..=12 {
            let (x, w) = gauss_legendre(n);
            for p in 0..(2 * n) {
                let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(p as i32)).sum();
                assert!((q - 1.0 / (p as f64 + 1.0)).abs() < 1e-14, "n={n} p={p}");
            }
        }
    }
}
