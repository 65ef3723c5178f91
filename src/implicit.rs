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
use crate::math::{Real, product_into};
use faer::linalg::solvers::Solve;
use faer::{Accum, Mat, MatMut, MatRef};
use std::sync::Arc;

/// The operator `L0` of the free surface at the initial pose.
///
/// When the grid and the map are symmetric under the mirror `i -> n - 1 - i` (a symmetric
/// section upright at rest: the free surface laid out alike on both sides), every matrix of the
/// step commutes with the mirror and splits into its even and odd parts, `x = s + a` with
/// `s = (x + Mx) / 2`, `a = (x - Mx) / 2`: on the first half of the nodes `D s = (D_ll + D_lm) s`
/// and `D a = (D_ll - D_lm) a` (`D_lm` the columns of the mirrored nodes, reversed), two blocks
/// of half the order with half the entries of D between them. The products and the
/// factorisations of the step then touch half the memory and the Jacobians cost a quarter to
/// build; in exact arithmetic nothing changes.
#[derive(Debug)]
pub struct FrozenOperator {
    /// The Dirichlet-to-Neumann map, `d[(i, k)]` = `phi_z` at node `i` due to unit `phi` at `k`:
    /// whole (one block), or its even and odd blocks on the first half of the nodes.
    blocks: Vec<Mat<Real>>,
    mirror: bool,
    nu: Vec<Real>,
    g: Real,
}

/// Relative asymmetry of D (to its largest entry) up to which the mirror split is used: D is
/// computed from a boundary-value problem, so a symmetric layout gives it symmetric to round-off.
const MIRROR_TOLERANCE: Real = 1e-10;

/// `J0 = I - h/2 L0 + h^2/12 L0^2` for one step length, in block form
/// `J0 = [[A, B], [C, A]]` with `A = diag(alpha) - h^2/12 g D`,
/// `B = -(h/2 D + h^2/12 (N D + D N))` and `C = diag(gamma)`, `gamma = g (h/2 + h^2/6 N)`: it is
/// solved through the node-sized Schur complement `S = B - A C^-1 A`,
///
/// ```text
/// x2 = S^-1 (r1 - A C^-1 r2),   x1 = C^-1 (r2 - A x2),
/// ```
///
/// with `S^-1` formed once (an LU of S solved for the identity) and `A C^-1 r2` applied as
/// `alpha C^-1 r2 - h^2/12 g D (C^-1 r2)`: a solve is three matrix-vector products of the order of
/// D (D, S^-1, D again for `A x2`) with two distinct matrices, so D's second product reads it
/// from cache; with the mirror split ([`FrozenOperator`]) one such triple per block. `J0` only
/// preconditions the iteration: the round-off of the explicit inverse is corrected by the next
/// correction, as any error of the iterate is.
pub struct FrozenJacobian {
    h: Real,
    op: Arc<FrozenOperator>,
    /// Per block of the operator: alpha and gamma on its nodes, `S^-1`.
    blocks: Vec<JacobianBlock>,
}

struct JacobianBlock {
    alpha: Vec<Real>,
    gamma: Vec<Real>,
    s_inv: Mat<Real>,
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
        let n = nu.len();
        assert_eq!(d.nrows(), n);
        assert_eq!(d.ncols(), n);
        let scale = (0..n)
            .flat_map(|k| d.col_as_slice(k).iter().map(|v| v.abs()))
            .fold(0.0, Real::max);
        let mirror = n >= 2
            && n.is_multiple_of(2)
            && (0..n).all(|i| nu[i] == nu[n - 1 - i])
            && (0..n).all(|k| {
                (0..n).all(|i| {
                    (d[(i, k)] - d[(n - 1 - i, n - 1 - k)]).abs() <= MIRROR_TOLERANCE * scale
                })
            });
        let blocks = if mirror {
            let h = n / 2;
            vec![
                Mat::<Real>::from_fn(h, h, |i, k| d[(i, k)] + d[(i, n - 1 - k)]),
                Mat::<Real>::from_fn(h, h, |i, k| d[(i, k)] - d[(i, n - 1 - k)]),
            ]
        } else {
            vec![d]
        };
        Self {
            blocks,
            mirror,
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

    /// Whether the operator is kept as its even and odd blocks.
    pub fn is_mirrored(&self) -> bool {
        self.mirror
    }

    /// The eigenvalues (re, im) of D, from its blocks (a mirrored D has the eigenvalues of its
    /// even block and of its odd block: two problems of half the order, an eighth of the work
    /// each), by faer's real unsymmetric eigenvalue solver on the calling thread.
    pub fn eigenvalues(&self) -> Result<Vec<(Real, Real)>> {
        use faer::dyn_stack::{MemBuffer, MemStack};
        use faer::linalg::evd;
        let mut out = Vec::with_capacity(self.len());
        for d in &self.blocks {
            let n = d.nrows();
            let mut re = faer::diag::Diag::<Real>::zeros(n);
            let mut im = faer::diag::Diag::<Real>::zeros(n);
            let par = faer::Par::Seq;
            let mut mem = MemBuffer::new(evd::evd_scratch::<Real>(
                n,
                evd::ComputeEigenvectors::No,
                evd::ComputeEigenvectors::No,
                par,
                Default::default(),
            ));
            evd::evd_real(
                d.as_ref(),
                re.as_mut(),
                im.as_mut(),
                None,
                None,
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| {
                Error::numerical(format!(
                    "the eigenvalues of the free surface's Dirichlet-to-Neumann map did not converge ({e:?})"
                ))
            })?;
            out.extend((0..n).map(|i| (re[i], im[i])));
        }
        Ok(out)
    }

    /// The parts of `x` on the blocks: `x` itself, or its even and odd parts on the first half
    /// of the nodes.
    fn split(&self, x: &[Real]) -> Vec<Vec<Real>> {
        if !self.mirror {
            return vec![x.to_vec()];
        }
        let n = x.len();
        let h = n / 2;
        vec![
            (0..h).map(|i| 0.5 * (x[i] + x[n - 1 - i])).collect(),
            (0..h).map(|i| 0.5 * (x[i] - x[n - 1 - i])).collect(),
        ]
    }

    /// The inverse of [`FrozenOperator::split`].
    fn join(&self, mut parts: Vec<Vec<Real>>) -> Vec<Real> {
        if !self.mirror {
            return parts.pop().expect("one part");
        }
        let (s, a) = (&parts[0], &parts[1]);
        let h = s.len();
        let mut x = vec![0.0; 2 * h];
        for i in 0..h {
            x[i] = s[i] + a[i];
            x[2 * h - 1 - i] = s[i] - a[i];
        }
        x
    }

    /// The damping rates on the nodes of a block.
    fn block_nu(&self) -> &[Real] {
        if self.mirror {
            &self.nu[..self.nu.len() / 2]
        } else {
            &self.nu
        }
    }

    /// `D x` for each of the vectors `xs` (one pass over the blocks for all of them).
    fn d_times(&self, xs: &[&[Real]]) -> Vec<Vec<Real>> {
        let k = xs.len();
        let parts: Vec<Vec<Vec<Real>>> = xs.iter().map(|x| self.split(x)).collect();
        let mut out: Vec<Vec<Vec<Real>>> = vec![Vec::with_capacity(self.blocks.len()); k];
        for (b, d) in self.blocks.iter().enumerate() {
            let m = d.ncols();
            let cols: Vec<Real> = parts.iter().flat_map(|p| p[b].iter().copied()).collect();
            let mut prod = vec![0.0; d.nrows() * k];
            product_into(
                MatMut::from_column_major_slice_mut(&mut prod, d.nrows(), k),
                Accum::Replace,
                d.as_ref(),
                MatRef::from_column_major_slice(&cols, m, k),
                1.0,
            );
            for (c, o) in out.iter_mut().enumerate() {
                o.push(prod[c * d.nrows()..(c + 1) * d.nrows()].to_vec());
            }
        }
        out.into_iter().map(|o| self.join(o)).collect()
    }

    /// The right-hand side of the predictor, the Hermite step of the frozen operator with the
    /// forcing's rate `f' = y'' - L0 y'` of the last step held: `h y' + (h^2/2 - h^3/12 L0) f'`.
    /// Its two products with D are independent (the phi part of `f'` has none) and share one
    /// pass.
    pub fn predictor_rhs(
        &self,
        y1: &[Vec<Real>; 2],
        y2: &[Vec<Real>; 2],
        h: Real,
    ) -> [Vec<Real>; 2] {
        let n = self.len();
        let g = self.g;
        let nu = &self.nu;
        // f'_phi = y''_phi - (L0 y')_phi = y''_phi + g y'_zeta + nu y'_phi.
        let fp1: Vec<Real> = (0..n)
            .map(|k| y2[1][k] - (-g * y1[0][k] - nu[k] * y1[1][k]))
            .collect();
        let mut d = self.d_times(&[&y1[1], &fp1]).into_iter();
        let (dy1, dfp1) = (d.next().expect("two"), d.next().expect("two"));
        let fp0: Vec<Real> = (0..n)
            .map(|k| y2[0][k] - (dy1[k] - nu[k] * y1[0][k]))
            .collect();
        let lfp = [
            (0..n).map(|k| dfp1[k] - nu[k] * fp0[k]).collect::<Vec<_>>(),
            (0..n)
                .map(|k| -g * fp0[k] - nu[k] * fp1[k])
                .collect::<Vec<_>>(),
        ];
        let fp = [fp0, fp1];
        std::array::from_fn(|c| {
            (0..n)
                .map(|k| h * y1[c][k] + 0.5 * h * h * fp[c][k] - h * h * h / 12.0 * lfp[c][k])
                .collect()
        })
    }

    /// `L0 y`.
    pub fn apply(&self, y: &[Vec<Real>; 2]) -> [Vec<Real>; 2] {
        let n = self.len();
        let mut z = self.d_times(&[&y[1]]).pop().expect("one");
        let mut p = vec![0.0; n];
        for i in 0..n {
            z[i] -= self.nu[i] * y[0][i];
            p[i] = -self.g * y[0][i] - self.nu[i] * y[1][i];
        }
        [z, p]
    }
}

/// `a x`.
fn times(a: MatRef<'_, Real>, x: &[Real]) -> Vec<Real> {
    let mut z = vec![0.0; a.nrows()];
    product_into(
        MatMut::from_column_major_slice_mut(&mut z, a.nrows(), 1),
        Accum::Replace,
        a,
        MatRef::from_column_major_slice(x, a.ncols(), 1),
        1.0,
    );
    z
}

impl FrozenJacobian {
    /// Build and factorise `J0` for the step `h`.
    pub fn new(op: Arc<FrozenOperator>, h: Real) -> Result<Self> {
        let (a, b) = (0.5 * h, h * h / 12.0);
        let g = op.g;
        let nu = op.block_nu();
        let n = nu.len();
        let blocks = op
            .blocks
            .iter()
            .map(|d| {
                let alpha: Vec<Real> = nu.iter().map(|v| 1.0 + a * v + b * v * v).collect();
                let gamma: Vec<Real> = nu.iter().map(|v| g * (a + 2.0 * b * v)).collect();
                // A and A C^-1 as matrices, then S = B - (A C^-1) A.
                let am = Mat::<Real>::from_fn(n, n, |i, k| {
                    (if i == k { alpha[i] } else { 0.0 }) - b * g * d[(i, k)]
                });
                let ac = Mat::<Real>::from_fn(n, n, |i, k| am[(i, k)] / gamma[k]);
                let mut schur =
                    Mat::<Real>::from_fn(n, n, |i, k| -(a + b * (nu[i] + nu[k])) * d[(i, k)]);
                product_into(schur.as_mut(), Accum::Add, ac.as_ref(), am.as_ref(), -1.0);
                let identity = Mat::<Real>::from_fn(n, n, |i, k| if i == k { 1.0 } else { 0.0 });
                let s_inv = schur.partial_piv_lu().solve(identity);
                JacobianBlock {
                    alpha,
                    gamma,
                    s_inv,
                }
            })
            .collect();
        let j = Self { h, op, blocks };
        // A singular J0 (it is not for real, non-negative spectra of D) shows as non-finite output.
        let nf = j.op.len();
        let probe = j.solve(&[vec![1.0; nf], vec![1.0; nf]]);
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

    /// The memory its matrices hold.
    pub fn bytes(&self) -> usize {
        self.blocks
            .iter()
            .map(|b| {
                std::mem::size_of::<Real>()
                    * (b.s_inv.nrows() * b.s_inv.ncols() + b.alpha.len() + b.gamma.len())
            })
            .sum()
    }

    /// `J0^-1 r` for `r = (zeta part, phi part)`.
    pub fn solve(&self, r: &[Vec<Real>; 2]) -> [Vec<Real>; 2] {
        let op = &self.op;
        let c = self.h * self.h / 12.0 * op.g;
        let (r0, r1) = (op.split(&r[0]), op.split(&r[1]));
        let mut x1 = Vec::with_capacity(self.blocks.len());
        let mut x2 = Vec::with_capacity(self.blocks.len());
        for (((blk, d), r0), r1) in self.blocks.iter().zip(&op.blocks).zip(&r0).zip(&r1) {
            // u = r1 - A C^-1 r2 = r1 - alpha v + h^2/12 g D v with v = C^-1 r2.
            let v: Vec<Real> = r1.iter().zip(&blk.gamma).map(|(r, g)| r / g).collect();
            let dv = times(d.as_ref(), &v);
            let u: Vec<Real> = (0..v.len())
                .map(|i| r0[i] - blk.alpha[i] * v[i] + c * dv[i])
                .collect();
            let y2 = times(blk.s_inv.as_ref(), &u);
            // A y2 = alpha y2 - h^2/12 g D y2 (D read again while it is still in cache).
            let dy = times(d.as_ref(), &y2);
            let y1 = (0..y2.len())
                .map(|i| (r1[i] - (blk.alpha[i] * y2[i] - c * dy[i])) / blk.gamma[i])
                .collect();
            x1.push(y1);
            x2.push(y2);
        }
        [op.join(x1), op.join(x2)]
    }
}

/// The frozen operator and the factorised Jacobians of the step lengths met so far (a few,
/// most recent first), shared between copies of a simulation.
#[derive(Debug, Clone)]
pub struct Newton {
    op: Arc<FrozenOperator>,
    jacobians: Vec<Arc<FrozenJacobian>>,
    built: usize,
    /// Whether a step of a new length has its own Jacobian built (for comparisons).
    every_length: bool,
}

/// Steps of one length in a row after which that length has a Jacobian of its own built: a
/// master that changes its step for good pays for one after these, one that varies it never.
pub const SETTLED_STEPS: usize = 4;

/// Memory for the factorised Jacobians kept (most recently used first): those of equal internal
/// steps of a few communication step lengths, and of the ladder lengths ([`ladder_step`]) a
/// master that varies its step goes through (an adaptive master sweeping its step over a factor
/// of six meets about twenty). At least [`KEPT_MIN`] are kept, however large.
const KEPT_BYTES: usize = 32 << 20;

/// Jacobians kept whatever their size.
const KEPT_MIN: usize = 4;

/// Significant bits (besides the leading one) of the ladder of step lengths: neighbouring
/// lengths 1/16 to 1/8 apart, so a step is within 1/16 of its nearest.
const LADDER_BITS: u32 = 3;

/// `h` with the low 20 bits of its mantissa cleared: equal steps computed as differences of
/// growing times differ in their last bits and share one Jacobian (a relative change below
/// 3e-10, nothing to a preconditioner).
fn rounded_step(h: Real) -> Real {
    Real::from_bits(h.to_bits() & !((1u64 << 20) - 1))
}

/// The nearest length to `h` with three significant bits after the leading one
/// (rounded to nearest on the bits, exactly, the same on every machine).
pub fn ladder_step(h: Real) -> Real {
    let drop = 52 - LADDER_BITS;
    let bits = h.to_bits() + (1u64 << (drop - 1));
    Real::from_bits(bits & !((1u64 << drop) - 1))
}

impl Newton {
    /// From the frozen operator.
    pub fn new(op: FrozenOperator) -> Self {
        Self {
            op: Arc::new(op),
            jacobians: Vec::new(),
            built: 0,
            every_length: false,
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

    /// The Jacobian a step of length `h` iterates with, and the steps of that length in a row it
    /// ends, after `previous` (the length of the step before and the steps of that length in a
    /// row it ended; `None` for the first step of a run, or after a restore of a state saved
    /// before one). Lengths count as equal but for the low 20 bits of their mantissas, which
    /// equal steps computed from growing times differ in. A step takes the Jacobian of its own
    /// length when it is the first, or when its length has lasted [`SETTLED_STEPS`] steps in a
    /// row, counting itself (a run of equal steps, from its first step on, the first step
    /// counting as settled); otherwise that of the nearest ladder length ([`ladder_step`],
    /// within 1/16 of `h`). A master that varies its communication step (an adaptive one, ECCO)
    /// would otherwise have a Jacobian built for every step, or for every communication step
    /// split into equal internal steps, which costs several steps: measured at the defaults,
    /// over the 251 steps of 17 to 100 ms that libcosim's ECCO takes in 8 s of the forced heave,
    /// a step took 6.8 to 8.6 times as long as one of equal steps of the mean length with a
    /// Jacobian per length (249 built), and 1.5 to 2.0 times with the ladder's (22 built, the
    /// cost of building them included). As a preconditioner the ladder length's matrix
    /// contracts the Newton iteration less, by at most `|1 - (h / h_q)^2|` <= 12.9% per
    /// correction for the stiffest modes; measured on those steps the second correction was
    /// 3e-4 (median) to 9.8e-3 of the first, so every step still took two, and the heave force
    /// stayed within 8.5e-11 of its range of the run with a Jacobian per length (1.7e-9 with the
    /// step changing by 5% every step). The choice is a function of `h` and `previous` alone, so
    /// a restored run (the state keeps `previous`) makes the same choices as an uninterrupted
    /// one.
    pub fn jacobian(
        &mut self,
        h: Real,
        previous: Option<(Real, usize)>,
    ) -> Result<(Arc<FrozenJacobian>, usize)> {
        let own = rounded_step(h);
        let run = match previous {
            None => SETTLED_STEPS,
            Some((p, n)) if rounded_step(p) == own => (n + 1).min(SETTLED_STEPS),
            Some(_) => 1,
        };
        let key = if self.every_length || run >= SETTLED_STEPS {
            own
        } else {
            ladder_step(h)
        };
        Ok((self.factorised(key)?, run))
    }

    /// Build the Jacobian of every step length instead of the ladder's (for comparisons).
    #[cfg(test)]
    pub(crate) fn build_every_length(&mut self) {
        self.every_length = true;
    }

    /// The Jacobian built for the step `h` (a key of [`Newton::jacobian`]), factorised on first
    /// use.
    fn factorised(&mut self, h: Real) -> Result<Arc<FrozenJacobian>> {
        if let Some(i) = self.jacobians.iter().position(|j| j.step() == h) {
            let j = self.jacobians.remove(i);
            self.jacobians.insert(0, j.clone());
            return Ok(j);
        }
        let j = Arc::new(FrozenJacobian::new(self.op.clone(), h)?);
        self.built += 1;
        self.jacobians.insert(0, j.clone());
        let kept = (KEPT_BYTES / j.bytes().max(1)).max(KEPT_MIN);
        self.jacobians.truncate(kept);
        Ok(j)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mirrored operator's eigenvalues, from its two blocks, are those of the whole D.
    #[test]
    fn the_blocks_give_the_spectrum_of_the_whole_map() {
        let n = 12;
        // Mirror-symmetric (d[i][k] = d[n-1-i][n-1-k]), not symmetric, real positive spectrum.
        let f = |i: usize, k: usize| {
            let (x, y) = (i as Real, k as Real);
            (if i == k {
                3.0 + 0.1 * (x - 5.5).powi(2)
            } else {
                0.0
            }) + 0.2 / (1.0 + (x - y).abs()) * (1.0 + 0.01 * (x - y))
        };
        let d = Mat::<Real>::from_fn(n, n, |i, k| f(i, k) + f(n - 1 - i, n - 1 - k));
        let op = FrozenOperator::new(d.clone(), &[0.0; 12], 9.81);
        assert!(op.is_mirrored());
        let mut blocks = op.eigenvalues().unwrap();
        let mut whole: Vec<(Real, Real)> = d
            .eigenvalues()
            .unwrap()
            .iter()
            .map(|z| (z.re, z.im))
            .collect();
        for v in [&mut blocks, &mut whole] {
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        assert_eq!(blocks.len(), n);
        for (a, b) in blocks.iter().zip(&whole) {
            assert!(
                (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12,
                "{a:?} {b:?}"
            );
        }
        // Without the mirror (an asymmetric damping) the whole D is solved, the same values.
        let mut nu = [0.0; 12];
        nu[0] = 0.5;
        let plain = FrozenOperator::new(d, &nu, 9.81);
        assert!(!plain.is_mirrored());
        let mut p = plain.eigenvalues().unwrap();
        p.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (a, b) in p.iter().zip(&whole) {
            assert!(
                (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12,
                "{a:?} {b:?}"
            );
        }
    }

    #[test]
    fn the_ladder_of_step_lengths_is_within_a_16th_of_every_length() {
        let mut last = 0.0;
        let mut distinct = 0;
        for k in 0..20_000 {
            let h = 1e-4 * (1.0 + 1e-3 * k as Real).powi(3);
            let q = ladder_step(h);
            assert!((q / h - 1.0).abs() <= 1.0 / 16.0, "{h} -> {q}");
            assert_eq!(ladder_step(q), q, "{h}");
            assert!(q >= last, "monotone at {h}");
            // Three bits after the leading one.
            assert_eq!(q.to_bits() & ((1u64 << 49) - 1), 0, "{h}");
            distinct += usize::from(q != last);
            last = q;
        }
        // Eight lengths an octave (1e-4 to 0.93 s: 13.2 octaves).
        let octaves = (1.0 + 1e-3 * 19_999.0 as Real).powi(3).log2();
        assert!(
            (distinct as Real - 8.0 * octaves).abs() <= 2.0,
            "{distinct} in {octaves} octaves"
        );
        // 2 lies on the ladder (1.875, 2, 2.25 its neighbours) and takes the lengths that round
        // to it, from both sides.
        assert_eq!(ladder_step(2.0), 2.0);
        assert_eq!(ladder_step(2.0 * (1.0 + 1.0 / 17.0)), 2.0);
        assert_eq!(ladder_step(2.0 * (1.0 - 1.0 / 33.0)), 2.0);
        assert_eq!(ladder_step(2.0 * (1.0 + 1.0 / 15.0)), 2.25);
        assert_eq!(ladder_step(2.0 * (1.0 - 1.0 / 31.0)), 1.875);
    }

    #[test]
    fn a_step_of_a_new_length_takes_the_ladder_jacobian() {
        let n = 4;
        let d = Mat::<Real>::from_fn(n, n, |i, k| if i == k { 1.0 + i as Real } else { 0.1 });
        let mut nw = Newton::new(FrozenOperator::new(d, &[0.0, 0.0, 0.3, 0.6], 9.81));
        let h = 0.3;
        // The first step and steps equal to it (to their last bits) take their own.
        let (j, run) = nw.jacobian(h, None).unwrap();
        assert_eq!((j.step(), run), (rounded_step(h), SETTLED_STEPS));
        let h2 = 0.7 * h + 0.3 * h; // h but for its last bits
        let (j, run) = nw.jacobian(h2, Some((h, run))).unwrap();
        assert_eq!((j.step(), run), (rounded_step(h), SETTLED_STEPS));
        assert_eq!(nw.built(), 1);
        // Lengths that change from step to step share the ladder's.
        let mut prev = (h, run);
        for k in 1..=40 {
            let hk = h * (1.0 + 0.01 * k as Real);
            let (j, run) = nw.jacobian(hk, Some(prev)).unwrap();
            assert_eq!((j.step(), run), (ladder_step(hk), 1));
            prev = (hk, run);
        }
        // 0.303 to 0.42, where the ladder is 0.25 + k / 32: 0.3125 to 0.40625, four.
        assert_eq!(nw.built(), 1 + 4, "built");
        // A length kept from then on takes the ladder's until it has lasted SETTLED_STEPS steps,
        // then its own.
        let hn = 0.37;
        for n in 1..=SETTLED_STEPS + 2 {
            let (j, run) = nw.jacobian(hn, Some(prev)).unwrap();
            assert_eq!(run, n.min(SETTLED_STEPS));
            let own = n >= SETTLED_STEPS;
            assert_eq!(
                j.step(),
                if own {
                    rounded_step(hn)
                } else {
                    ladder_step(hn)
                },
                "{n}"
            );
            prev = (hn, run);
        }
        assert_eq!(nw.built(), 1 + 4 + 1, "built");
        let built = nw.built();
        nw.build_every_length();
        nw.jacobian(h * 1.001, Some((h, 1))).unwrap();
        assert_eq!(nw.built(), built + 1);
    }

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
        matches_the_matrix_polynomial(d, &nu, false);
    }

    /// The same with a grid and a D symmetric under the mirror (beaches at both ends, D not
    /// symmetric itself): the operator splits into its even and odd blocks and gives the same
    /// products and solves; an asymmetry above the tolerance keeps it whole.
    #[test]
    fn mirrored_operator_matches_the_matrix_polynomial() {
        let n = 8;
        let f = |i: usize, k: usize| {
            let (x, y) = (i as Real, k as Real);
            1.0 / (1.0 + (x - y).abs())
                + 0.05 * (x - 3.5) * (y - 3.5) / 12.0
                + 0.03 * (x - y) * (x + y - 7.0) / 49.0
                + if i == k { 2.0 } else { 0.0 }
        };
        let d = Mat::<Real>::from_fn(n, n, f);
        assert!(
            (d[(1, 2)] - d[(2, 1)]).abs() > 1e-3,
            "D itself is not symmetric"
        );
        let nu = [1.2, 0.3, 0.0, 0.0, 0.0, 0.0, 0.3, 1.2];
        matches_the_matrix_polynomial(d.clone(), &nu, true);
        let mut skew = d;
        skew[(0, 1)] += 1e-6;
        matches_the_matrix_polynomial(skew, &nu, false);
    }

    fn matches_the_matrix_polynomial(d: Mat<Real>, nu: &[Real], mirrored: bool) {
        let n = nu.len();
        let g = 9.81;
        let op = Arc::new(FrozenOperator::new(d.clone(), nu, g));
        assert_eq!(op.is_mirrored(), mirrored);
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
        // And the predictor's h y' + (h^2/2 - h^3/12 L) (y'' - L y').
        let y2 = Mat::<Real>::from_fn(2 * n, 1, |r, _| (0.7 * r as Real).cos());
        let fp = &y2 - &l * &x;
        let want = &x * h + &fp * (0.5 * h * h) - (&l * &fp) * (h * h * h / 12.0);
        let half = |m: &Mat<Real>, c: usize| (0..n).map(|i| m[(c * n + i, 0)]).collect::<Vec<_>>();
        let got = op.predictor_rhs(
            &[half(&x, 0), half(&x, 1)],
            &[half(&y2, 0), half(&y2, 1)],
            h,
        );
        for c in 0..2 {
            for i in 0..n {
                assert!((got[c][i] - want[(c * n + i, 0)]).abs() < 1e-12);
            }
        }
    }
}
