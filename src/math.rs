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

/// `dst = alpha lhs rhs` (`Accum::Replace`) or `dst += alpha lhs rhs` (`Accum::Add`), on the
/// calling thread: faer's product, except for one column of a non-empty matrix with unit row
/// strides, which goes to `column_axpys`: faer's matrix-vector path took 1.25 to 2 times as long
/// on the operators of a step held in cache (73 x 165 to 180 x 180), and the same when they
/// stream from memory.
pub fn product_into(
    mut dst: faer::MatMut<'_, Real>,
    accum: faer::Accum,
    lhs: faer::MatRef<'_, Real>,
    rhs: faer::MatRef<'_, Real>,
    alpha: Real,
) {
    if rhs.ncols() == 1
        && lhs.nrows() > 0
        && lhs.ncols() > 0
        && lhs.row_stride() == 1
        && rhs.row_stride() == 1
        && dst.row_stride() == 1
    {
        let x = rhs.col(0).try_as_col_major().expect("unit stride");
        let y = dst
            .as_mut()
            .col_mut(0)
            .try_as_col_major_mut()
            .expect("unit stride");
        column_axpys(
            lhs,
            x.as_slice(),
            y.as_slice_mut(),
            alpha,
            matches!(accum, faer::Accum::Add),
        );
    } else {
        faer::linalg::matmul::matmul(dst, accum, lhs, rhs, alpha, faer::Par::Seq);
    }
}

/// `y = alpha a x` (or `y += alpha a x` with `add`) for a column-major `a` with unit row stride:
/// four columns at a time added into `y` (each element of `a` read once), compiled for the widest
/// SIMD instruction set of the machine.
fn column_axpys(a: faer::MatRef<'_, Real>, x: &[Real], y: &mut [Real], alpha: Real, add: bool) {
    use faer::traits::pulp::{Arch, Simd, WithSimd};
    struct Op<'a> {
        a: faer::MatRef<'a, Real>,
        x: &'a [Real],
        y: &'a mut [Real],
        alpha: Real,
        add: bool,
    }
    impl WithSimd for Op<'_> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: Simd>(self, _: S) {
            let m = self.y.len();
            let n = self.x.len();
            let y = &mut self.y[..m];
            if !self.add {
                y.fill(0.0);
            }
            let a = self.a;
            let col = |j: usize| &a.col(j).try_as_col_major().expect("unit stride").as_slice()[..m];
            let xs = |j: usize| self.alpha * self.x[j];
            let mut j = 0;
            while j + 4 <= n {
                let (c0, c1, c2, c3) = (col(j), col(j + 1), col(j + 2), col(j + 3));
                let (x0, x1, x2, x3) = (xs(j), xs(j + 1), xs(j + 2), xs(j + 3));
                for i in 0..m {
                    y[i] += c0[i] * x0 + c1[i] * x1 + c2[i] * x2 + c3[i] * x3;
                }
                j += 4;
            }
            for j in j..n {
                let (c, xj) = (col(j), xs(j));
                for i in 0..m {
                    y[i] += c[i] * xj;
                }
            }
        }
    }
    assert_eq!(a.nrows(), y.len());
    assert_eq!(a.ncols(), x.len());
    Arch::new().dispatch(Op {
        a,
        x,
        y,
        alpha,
        add,
    });
}

/// Whether every value is finite: a test of the exponent bits of all of them, without an early
/// exit, in a loop that vectorises (for the influence matrices of every step).
pub fn all_finite(v: &[Real]) -> bool {
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    v.iter().fold(0, |bad, x| {
        bad | u64::from(x.to_bits() & EXPONENT == EXPONENT)
    }) == 0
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

    #[test]
    fn all_finite_finds_every_non_finite_value() {
        let mut v: Vec<Real> = (0..37).map(|i| (i as Real - 18.0) * 1e300).collect();
        v.extend([Real::MAX, -Real::MAX, Real::MIN_POSITIVE, 1e-310, 0.0, -0.0]);
        assert!(all_finite(&v));
        assert!(all_finite(&[]));
        for bad in [Real::INFINITY, Real::NEG_INFINITY, Real::NAN, -Real::NAN] {
            for at in [0, 17, v.len() - 1] {
                let mut w = v.clone();
                w[at] = bad;
                assert!(!all_finite(&w), "{bad} at {at}");
            }
        }
    }

    #[test]
    fn product_into_matches_faer() {
        use faer::{Accum, Mat};
        for (m, n) in [(0, 5), (7, 0), (7, 1), (9, 5), (33, 18)] {
            let a = Mat::<Real>::from_fn(m, n, |i, j| ((3 * i + 7 * j) as Real).sin());
            let x = Mat::<Real>::from_fn(n, 1, |i, _| (i as Real).cos());
            for accum in [Accum::Replace, Accum::Add] {
                let mut ours = Mat::<Real>::from_fn(m, 1, |i, _| i as Real);
                let mut theirs = ours.clone();
                product_into(ours.as_mut(), accum, a.as_ref(), x.as_ref(), -0.5);
                faer::linalg::matmul::matmul(
                    theirs.as_mut(),
                    accum,
                    a.as_ref(),
                    x.as_ref(),
                    -0.5,
                    faer::Par::Seq,
                );
                for i in 0..m {
                    assert!(
                        (ours[(i, 0)] - theirs[(i, 0)]).abs()
                            <= 1e-14 * (1.0 + theirs[(i, 0)].abs())
                    );
                }
            }
        }
    }
}
