//! The boundary-value problem: influence matrix, its factorisation, right-hand sides and solves.
//!
//! Representation (as in the paper, Sect. 4): constant-strength source panels on the exact
//! wetted body and desingularised point sources above the free-surface nodes,
//!
//! ```text
//! phi(x) = sum_j sigma_j S_j(x) + sum_m q_m G(x, y_m) + C,   S_j(x) = int_{panel j} G(x, q) ds
//! ```
//!
//! The equations are the Neumann condition at each panel midpoint, the Dirichlet condition at
//! each free-surface node, and (with a free surface) zero net source strength, which removes the
//! logarithmic far field of 2D sources; the constant `C` is its unknown:
//!
//! ```text
//! sum_j sigma_j dS_j/dn(x_i) + sum_m q_m dG/dn(x_i, y_m)     = b_i    (body, b = dphi/dn)
//! sum_j sigma_j S_j(p_k)     + sum_m q_m G(p_k, y_m)  + C    = d_k    (free surface, d = phi)
//! sum_j sigma_j l_j          + sum_m q_m                     = 0
//! ```
//!
//! phi, the memory part of phi_t and the three unit-acceleration potentials psi_i are all
//! problems of this form with the same matrix: it is factorised once per geometry (faer partial
//! pivoting LU) and every right-hand side is a back-substitution.

use crate::error::{Error, Result};
use crate::geometry::{FreeSurfaceGrid, WettedSurface};
use crate::green::{influence, point_source, self_normal_derivative, single_layer};
use crate::math::{Real, Vec2};
use faer::Mat;
use faer::linalg::solvers::{PartialPivLu, Solve};

/// Influences among the free-surface nodes and sources: they depend only on the grid, which stays
/// put, so they are computed once.
#[derive(Debug, Clone)]
pub struct FreeSurfaceBlock {
    /// `G(p_k, y_m)`.
    pub g: Mat<Real>,
    /// `dG/dz(p_k, y_m)`.
    pub gz: Mat<Real>,
    /// Source positions.
    pub sources: Vec<Vec2>,
    /// Node positions.
    pub nodes: Vec<Vec2>,
}

impl FreeSurfaceBlock {
    /// The block of `fs`, recomputing from `self` (the block of a grid with the same layout)
    /// only the rows and columns of nodes that moved.
    pub fn updated(&self, fs: &FreeSurfaceGrid) -> Self {
        let n = fs.len();
        let mut b = self.clone();
        let moved: Vec<usize> = (0..n)
            .filter(|&k| fs.y[k] != self.nodes[k].x || fs.height[k] != self.sources[k].y)
            .collect();
        for &k in &moved {
            b.nodes[k] = Vec2::new(fs.y[k], 0.0);
            b.sources[k] = Vec2::new(fs.y[k], fs.height[k]);
        }
        for &k in &moved {
            for m in 0..n {
                let (v, grad) = point_source(b.nodes[k], b.sources[m]);
                b.g[(k, m)] = v;
                b.gz[(k, m)] = grad.y;
                let (v, grad) = point_source(b.nodes[m], b.sources[k]);
                b.g[(m, k)] = v;
                b.gz[(m, k)] = grad.y;
            }
        }
        b
    }

    /// Compute the block of a grid.
    pub fn new(fs: &FreeSurfaceGrid) -> Self {
        let n = fs.len();
        let nodes: Vec<Vec2> = fs.y.iter().map(|&y| Vec2::new(y, 0.0)).collect();
        let sources: Vec<Vec2> =
            fs.y.iter()
                .zip(&fs.height)
                .map(|(&y, &h)| Vec2::new(y, h))
                .collect();
        let mut g = Mat::zeros(n, n);
        let mut gz = Mat::zeros(n, n);
        for k in 0..n {
            for m in 0..n {
                let (v, grad) = point_source(nodes[k], sources[m]);
                g[(k, m)] = v;
                gz[(k, m)] = grad.y;
            }
        }
        Self {
            g,
            gz,
            sources,
            nodes,
        }
    }
}

/// The assembled and factorised problem for one wetted geometry.
#[derive(Debug, Clone)]
pub struct Bvp {
    nb: usize,
    nf: usize,
    nc: usize,
    lu: PartialPivLu<Real>,
    /// phi at the body midpoints from the strengths (nb x (nb + nf)).
    body_phi: Mat<Real>,
    /// dphi/dz at the free-surface nodes from the body strengths (nf x nb).
    dz_body: Mat<Real>,
}

/// An assembled, not yet factorised system.
#[derive(Debug, Clone)]
pub struct Assembly {
    nb: usize,
    nf: usize,
    nc: usize,
    /// The influence matrix.
    pub matrix: Mat<Real>,
    body_phi: Mat<Real>,
    dz_body: Mat<Real>,
}

/// The solution of one problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Potential at the body panel midpoints.
    pub body: Vec<Real>,
    /// Body source strengths sigma_j.
    pub sigma: Vec<Real>,
    /// Free-surface source strengths q_m.
    pub sources: Vec<Real>,
    /// The constant C.
    pub constant: Real,
}

impl Bvp {
    /// Assemble and factorise.
    pub fn new(
        wetted: &WettedSurface,
        fs: &FreeSurfaceGrid,
        block: &FreeSurfaceBlock,
    ) -> Result<Self> {
        let asm = Self::assemble(wetted, fs, block)?;
        Ok(Self::factorise(asm))
    }

    /// Factorise an assembled system.
    pub fn factorise(asm: Assembly) -> Self {
        let lu = asm.matrix.partial_piv_lu();
        Self {
            nb: asm.nb,
            nf: asm.nf,
            nc: asm.nc,
            lu,
            body_phi: asm.body_phi,
            dz_body: asm.dz_body,
        }
    }

    /// Assemble the influence matrix and the evaluation operators.
    pub fn assemble(
        wetted: &WettedSurface,
        fs: &FreeSurfaceGrid,
        block: &FreeSurfaceBlock,
    ) -> Result<Assembly> {
        let nb = wetted.len();
        let nf = fs.len();
        let nc = usize::from(nf > 0);
        let n = nb + nf + nc;
        let mut a = Mat::<Real>::zeros(n, n);
        let mut body_phi = Mat::<Real>::zeros(nb, nb + nf);
        let panels = &wetted.panels;
        for (i, pi) in panels.iter().enumerate() {
            for (j, pj) in panels.iter().enumerate() {
                let self_panel = i == j;
                if self_panel {
                    body_phi[(i, j)] = influence(pi.mid, pj, true).s;
                    a[(i, j)] = self_normal_derivative(pj);
                } else {
                    let (v, grad) = single_layer(pi.mid, pj);
                    body_phi[(i, j)] = v;
                    a[(i, j)] = grad.dot(&pi.n);
                }
            }
            for (m, y) in block.sources.iter().enumerate() {
                let (g, grad) = point_source(pi.mid, *y);
                body_phi[(i, nb + m)] = g;
                a[(i, nb + m)] = grad.dot(&pi.n);
            }
        }
        let mut dz_body = Mat::<Real>::zeros(nf, nb);
        for (k, p) in block.nodes.iter().enumerate() {
            for (j, pj) in panels.iter().enumerate() {
                let (v, grad) = single_layer(*p, pj);
                a[(nb + k, j)] = v;
                dz_body[(k, j)] = grad.y;
            }
            for m in 0..nf {
                a[(nb + k, nb + m)] = block.g[(k, m)];
            }
            a[(nb + k, nb + nf)] = 1.0;
        }
        if nc == 1 {
            for (j, pj) in panels.iter().enumerate() {
                a[(nb + nf, j)] = pj.length;
            }
            for m in 0..nf {
                a[(nb + nf, nb + m)] = 1.0;
            }
        }
        if (0..n).any(|i| (0..n).any(|j| !a[(i, j)].is_finite())) {
            return Err(Error::numerical(
                "an influence coefficient is not finite: a free-surface node or source touches the body",
            ));
        }
        Ok(Assembly {
            nb,
            nf,
            nc,
            matrix: a,
            body_phi,
            dz_body,
        })
    }

    /// Number of body unknowns.
    pub fn body_len(&self) -> usize {
        self.nb
    }

    /// Solve several problems at once: column c has Neumann data `neumann[c]` on the body and
    /// Dirichlet data `dirichlet[c]` on the free surface (`None` = zero).
    pub fn solve(
        &self,
        neumann: &[&[Real]],
        dirichlet: &[Option<&[Real]>],
    ) -> Result<Vec<Solution>> {
        let ncol = neumann.len();
        let n = self.nb + self.nf + self.nc;
        let mut rhs = Mat::<Real>::zeros(n, ncol);
        for (c, col) in neumann.iter().enumerate() {
            for (j, v) in col.iter().enumerate() {
                rhs[(j, c)] = *v;
            }
        }
        for (c, d) in dirichlet.iter().enumerate() {
            if let Some(d) = d {
                for (k, v) in d.iter().enumerate() {
                    rhs[(self.nb + k, c)] = *v;
                }
            }
        }
        self.lu.solve_in_place(rhs.as_mut());
        let strengths = rhs.get(0..self.nb + self.nf, ..);
        let phi = &self.body_phi * strengths;
        let mut out = Vec::with_capacity(ncol);
        for c in 0..ncol {
            let constant = if self.nc == 1 { rhs[(n - 1, c)] } else { 0.0 };
            let body: Vec<Real> = (0..self.nb).map(|i| phi[(i, c)] + constant).collect();
            let sigma: Vec<Real> = (0..self.nb).map(|i| rhs[(i, c)]).collect();
            let sources: Vec<Real> = (0..self.nf).map(|k| rhs[(self.nb + k, c)]).collect();
            if body
                .iter()
                .chain(&sigma)
                .chain(&sources)
                .any(|v| !v.is_finite())
            {
                return Err(Error::numerical(
                    "the boundary-value problem has no finite solution (singular influence matrix): check the geometry and the mesh parameters",
                ));
            }
            out.push(Solution {
                body,
                sigma,
                sources,
                constant,
            });
        }
        Ok(out)
    }

    /// dphi/dz at the free-surface nodes of a solution.
    pub fn dz_free_surface(&self, sol: &Solution, block: &FreeSurfaceBlock) -> Vec<Real> {
        let mut out = vec![0.0; self.nf];
        for (k, o) in out.iter_mut().enumerate() {
            let mut v = 0.0;
            for j in 0..self.nb {
                v += self.dz_body[(k, j)] * sol.sigma[j];
            }
            for m in 0..self.nf {
                v += block.gz[(k, m)] * sol.sources[m];
            }
            *o = v;
        }
        out
    }
}
