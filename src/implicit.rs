//! The Newton iteration of the free-surface time step, stable at any step length.
//!
//! The free-surface state `y = (zeta, phi)` obeys `y' = L y + f(t)`, with
//! `L = [[-N, D], [-g I, -N]]` (`D` the discrete Dirichlet-to-Neumann map with the body condition
//! homogeneous, `N` the beach's damping rates) and `f` what the body's motion drives. The step is
//! the two-point Hermite rule
//!
//! ```text
//! y1 = y0 + h/2 (y0' + y1') + h^2/12 (y0'' - y1''),
//! ```
//!
//! whose `y1'` and `y1''` come from the body-exact boundary-value problems at the new time. A
//! fixed-point iteration of that rule (what the step does on grids above 1000 nodes) converges
//! only while `omega h` stays below about 2 for the fastest free-surface mode, which lives on the
//! finest spacing next to the body and sets a step far below what the waves need, and two such
//! corrections leave an error of 1e-4 to 1e-3 in the coefficients near that limit. Iterating
//! instead with the frozen Jacobian `J0 = I - h/2 L0 + h^2/12 L0^2` of the grid at the initial
//! pose,
//!
//! ```text
//! y^(k+1) = y^k + J0^-1 (H(y^k) - y^k),     H the Hermite rule's right-hand side,
//! ```
//!
//! converges at the rate of the change of `L` since the start, whatever `omega h`: the rule is
//! the (2,2) Pade approximant of the exponential, neutrally stable on the imaginary axis, so the
//! step is then limited by accuracy alone. `J0` is a function of the configuration and `h` only,
//! which keeps a restored run bit-identical to an uninterrupted one.

use crate::error::{Error, Result};
use crate::math::Real;
use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use std::sync::Arc;

/// The operator `L0` of the free surface at the initial pose.
#[derive(Debug)]
pub struct FrozenOperator {
    /// The Dirichlet-to-Neumann map, `d[(i, k)]` = `phi_z` at node `i` due to unit `phi` at `k`.
    d: Mat<Real>,
    nu: Vec<Real>,
    g: Real,
}

/// `J0 = I - h/2 L0 + h^2/12 L0^2` for one step length, in block form
/// `J0 = [[A, B], [C, A]]` with `A = diag(alpha) - h^2/12 g D`,
/// `B = -(h/2 D + h^2/12 (N D + D N))` and `C = diag(gamma)`, `gamma = g (h/2 + h^2/6 N)`: it is
/// solved through the node-sized Schur complement `S = B - A C^-1 A`,
///
/// ```text
/// x2 = S^-1 (r1 - A C^-1 r2),   x1 = C^-1 (r2 - A x2),
/// ```
///
/// with `E = S^-1 [I | -A C^-1]` formed once (an LU of S solved for those columns): a solve is
/// then two matrix-vector products (E, and D in `A x2`) instead of two products with `D` and two
/// triangular solves. `J0` only preconditions the iteration: the round-off of the explicit
/// inverse is corrected by the next correction, as any error of the iterate is.
pub struct FrozenJacobian {
    h: Real,
    op: Arc<FrozenOperator>,
    alpha: Vec<Real>,
    gamma: Vec<Real>,
    /// `E = S^-1 [I | -A C^-1]` (nodes x 2 nodes).
    e: Mat<Real>,
}

impl std::fmt::Debug for FrozenJacobian {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FrozenJacobian")
            .field("h", &self.h)
            .finish_non_exhaustive()
    }
}

impl FrozenOperator {
    /// From the Dirichlet-to-Neumann map `d` (nf x nf), the damping rates and gravity.
    pub fn new(d: Mat<Real>, nu: &[Real], g: Real) -> Self {
        assert_eq!(d.nrows(), nu.len());
        assert_eq!(d.ncols(), nu.len());
        Self {
            d,
            nu: nu.to_vec(),
            g,
        }
    }

    /// Number of free-surface nodes.
    pub fn len(&self) -> usize {
        self.nu.len()
    }

    /// True for an empty free surface.
    pub fn is_empty(&self) -> bool {
        self.nu.is_empty()
    }

    /// `D x`.
    fn d_times(&self, x: &[Real]) -> Vec<Real> {
        let n = self.len();
        let mut z = vec![0.0; n];
        matmul(
            MatMut::from_column_major_slice_mut(&mut z, n, 1),
            Accum::Replace,
            self.d.as_ref(),
            MatRef::from_column_major_slice(x, n, 1),
            1.0,
            Par::Seq,
        );
        z
    }

    /// `L0 y`.
    pub fn apply(&self, y: &[Vec<Real>; 2]) -> [Vec<Real>; 2] {
        let n = self.len();
        let mut z = self.d_times(&y[1]);
        let mut p = vec![0.0; n];
        for i in 0..n {
            z[i] -= self.nu[i] * y[0][i];
            p[i] = -self.g * y[0][i] - self.nu[i] * y[1][i];
        }
        [z, p]
    }
}

impl FrozenJacobian {
    /// Build and factorise `J0` for the step `h`.
    pub fn new(op: Arc<FrozenOperator>, h: Real) -> Result<Self> {
        let n = op.len();
        let (a, b) = (0.5 * h, h * h / 12.0);
        let g = op.g;
        let nu = &op.nu;
        let d = &op.d;
        let alpha: Vec<Real> = nu.iter().map(|v| 1.0 + a * v + b * v * v).collect();
        let gamma: Vec<Real> = nu.iter().map(|v| g * (a + 2.0 * b * v)).collect();
        // A and A C^-1 as matrices, then S = B - (A C^-1) A.
        let am = Mat::<Real>::from_fn(n, n, |i, k| {
            (if i == k { alpha[i] } else { 0.0 }) - b * g * d[(i, k)]
        });
        let ac = Mat::<Real>::from_fn(n, n, |i, k| am[(i, k)] / gamma[k]);
        let mut schur = Mat::<Real>::from_fn(n, n, |i, k| -(a + b * (nu[i] + nu[k])) * d[(i, k)]);
        matmul(
            schur.as_mut(),
            Accum::Add,
            ac.as_ref(),
            am.as_ref(),
            -1.0,
            Par::Seq,
        );
        let rhs = Mat::<Real>::from_fn(n, 2 * n, |i, k| {
            if k < n {
                if i == k { 1.0 } else { 0.0 }
            } else {
                -ac[(i, k - n)]
            }
        });
        let e = schur.partial_piv_lu().solve(rhs);
        let j = Self {
            h,
            op,
            alpha,
            gamma,
            e,
        };
        // A singular J0 (it is not for real, non-negative spectra of D) shows as non-finite output.
        let probe = j.solve(&[vec![1.0; n], vec![1.0; n]]);
        if probe.iter().flatten().any(|v| !v.is_finite()) {
            return Err(Error::numerical(format!(
                "the free-surface Newton matrix for the step {h} s is singular: reduce solver.step"
            )));
        }
        Ok(j)
    }

    /// The step length it was built for.
    pub fn step(&self) -> Real {
        self.h
    }

    /// `A x = alpha x - h^2/12 g D x`.
    fn a_times(&self, x: &[Real]) -> Vec<Real> {
        let c = self.h * self.h / 12.0 * self.op.g;
        let dx = self.op.d_times(x);
        (0..x.len())
            .map(|i| self.alpha[i] * x[i] - c * dx[i])
            .collect()
    }

    /// `J0^-1 r` for `r = (zeta part, phi part)`.
    pub fn solve(&self, r: &[Vec<Real>; 2]) -> [Vec<Real>; 2] {
        let n = r[0].len();
        let mut rr = Vec::with_capacity(2 * n);
        rr.extend_from_slice(&r[0]);
        rr.extend_from_slice(&r[1]);
        let mut x2 = vec![0.0; n];
        matmul(
            MatMut::from_column_major_slice_mut(&mut x2, n, 1),
            Accum::Replace,
            self.e.as_ref(),
            MatRef::from_column_major_slice(&rr, 2 * n, 1),
            1.0,
            Par::Seq,
        );
        let v = self.a_times(&x2);
        let x1 = (0..n).map(|i| (r[1][i] - v[i]) / self.gamma[i]).collect();
        [x1, x2]
    }
}

/// The frozen operator and the factorised Jacobians of the step lengths met so far (a few,
/// most recent first), shared between copies of a simulation.
#[derive(Debug, Clone)]
pub struct Newton {
    op: Arc<FrozenOperator>,
    jacobians: Vec<Arc<FrozenJacobian>>,
    built: usize,
}

/// Step lengths whose Jacobians are kept (equal internal steps of a few communication step
/// lengths).
const KEPT: usize = 4;

impl Newton {
    /// From the frozen operator.
    pub fn new(op: FrozenOperator) -> Self {
        Self {
            op: Arc::new(op),
            jacobians: Vec::new(),
            built: 0,
        }
    }

    /// How many Jacobians have been factorised.
    pub fn built(&self) -> usize {
        self.built
    }

    /// The frozen operator.
    pub fn operator(&self) -> &FrozenOperator {
        &self.op
    }

    /// The Jacobian for the step `h`, factorised on first use. It is built for `h` with the low
    /// 20 bits of its mantissa cleared (a relative change below 3e-10, nothing to a
    /// preconditioner): equal steps computed as differences of growing times differ in their last
    /// bits, and each would otherwise need its own factorisation. The rounding is a function of
    /// `h` alone, so the same steps give the same Jacobians in every run.
    pub fn jacobian(&mut self, h: Real) -> Result<Arc<FrozenJacobian>> {
        let h = Real::from_bits(h.to_bits() & !((1u64 << 20) - 1));
        if let Some(i) = self.jacobians.iter().position(|j| j.step() == h) {
            let j = self.jacobians.remove(i);
            self.jacobians.insert(0, j.clone());
            return Ok(j);
        }
        let j = Arc::new(FrozenJacobian::new(self.op.clone(), h)?);
        self.built += 1;
        self.jacobians.insert(0, j.clone());
        self.jacobians.truncate(KEPT);
        Ok(j)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a diagonal D (independent oscillators, omega^2 = g d) one Newton step from any start
    /// is the exact Hermite rule, and the rule is the (2,2) Pade approximant: |amplification| = 1
    /// without damping whatever omega h.
    #[test]
    fn frozen_jacobian_gives_the_pade_amplification() {
        let n = 3;
        let dv = [0.5, 4.0, 40.0];
        let d = Mat::<Real>::from_fn(n, n, |i, k| if i == k { dv[i] } else { 0.0 });
        let op = Arc::new(FrozenOperator::new(d, &[0.0; 3], 9.81));
        let h = 0.9;
        let j = FrozenJacobian::new(op.clone(), h).unwrap();
        // Hermite for y' = L y: J0 y1 = K0 y0 with K0 = I + h/2 L + h^2/12 L^2 = J0 + h L.
        let y0 = [vec![1.0, 0.3, -0.2], vec![0.1, -1.0, 0.5]];
        let ly = op.apply(&y0);
        let step = j.solve(&[
            ly[0].iter().map(|v| h * v).collect(),
            ly[1].iter().map(|v| h * v).collect(),
        ]);
        for i in 0..n {
            let w = (9.81 * dv[i]).sqrt();
            let (z0, p0) = (y0[0][i], y0[1][i]);
            let (z1, p1) = (z0 + step[0][i], p0 + step[1][i]);
            // zeta' = d phi, phi' = -g zeta conserve g zeta^2 + d phi^2, and so does the Pade rule.
            let e = |z: Real, p: Real| 9.81 * z * z + dv[i] * p * p;
            let r = e(z1, p1) / e(z0, p0);
            assert!(
                (r - 1.0).abs() < 1e-12,
                "mode {i}, omega h = {}: {r}",
                w * h
            );
        }
    }

    /// J0 against I - h/2 L + h^2/12 L^2 formed by products, with a beach and a full D.
    #[test]
    fn frozen_jacobian_matches_the_matrix_polynomial() {
        let n = 5;
        let d = Mat::<Real>::from_fn(n, n, |i, k| {
            1.0 / (1.0 + (i as Real - k as Real).abs()) + if i == k { 2.0 } else { 0.0 }
        });
        let nu = [0.0, 0.1, 0.3, 0.7, 1.2];
        let g = 9.81;
        let op = Arc::new(FrozenOperator::new(d.clone(), &nu, g));
        let h = 0.37;
        let l = Mat::<Real>::from_fn(2 * n, 2 * n, |r, c| {
            let (bi, i, bk, k) = (r / n, r % n, c / n, c % n);
            let id = if i == k { 1.0 } else { 0.0 };
            match (bi, bk) {
                (0, 0) | (1, 1) => -nu[i] * id,
                (0, 1) => d[(i, k)],
                _ => -g * id,
            }
        });
        let eye = Mat::<Real>::identity(2 * n, 2 * n);
        let j = &eye - &l * (0.5 * h) + (&l * &l) * (h * h / 12.0);
        let x = Mat::<Real>::from_fn(2 * n, 1, |r, _| (r as Real).sin() + 0.5);
        let jx = &j * &x;
        let r = [
            (0..n).map(|i| jx[(i, 0)]).collect::<Vec<_>>(),
            (0..n).map(|i| jx[(n + i, 0)]).collect::<Vec<_>>(),
        ];
        let back = FrozenJacobian::new(op.clone(), h).unwrap().solve(&r);
        for i in 0..n {
            assert!((back[0][i] - x[(i, 0)]).abs() < 1e-12);
            assert!((back[1][i] - x[(n + i, 0)]).abs() < 1e-12);
        }
        // And L0 y.
        let ly = op.apply(&[
            (0..n).map(|i| x[(i, 0)]).collect(),
            (0..n).map(|i| x[(n + i, 0)]).collect(),
        ]);
        let lx = &l * &x;
        for i in 0..n {
            assert!((ly[0][i] - lx[(i, 0)]).abs() < 1e-12);
            assert!((ly[1][i] - lx[(n + i, 0)]).abs() < 1e-12);
        }
    }
}
