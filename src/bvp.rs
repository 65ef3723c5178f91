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
//!
//! All dense linear algebra here runs on the calling thread (`Par::Seq`): at these sizes (a few
//! hundred unknowns) faer's thread pool costs more than it saves, and on a shared machine it
//! halves the speed of one LU (see the speed section of `docs/method.md`).

use crate::error::{Error, Result};
use crate::geometry::{FreeSurfaceGrid, WettedSurface};
use crate::green::{PanelQuadrature, Scratch, influence, point_sources, self_normal_derivative};
use crate::math::{Real, Vec2};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::linalg::matmul::matmul;
use faer::perm::PermRef;
use faer::{Accum, Mat, MatMut, MatRef, Par};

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
        let mut b = self.clone();
        b.update(fs);
        b
    }

    /// Turn this block (of a grid with the same layout as `fs`) into the block of `fs` in place:
    /// the rows and columns of the nodes and sources that differ from its own are recomputed,
    /// with the same values, bit for bit, as [`FreeSurfaceBlock::new`].
    pub fn update(&mut self, fs: &FreeSurfaceGrid) {
        let n = fs.len();
        let moved: Vec<usize> = (0..n)
            .filter(|&k| fs.y[k] != self.nodes[k].x || fs.height[k] != self.sources[k].y)
            .collect();
        if moved.is_empty() {
            return;
        }
        for &k in &moved {
            self.nodes[k] = Vec2::new(fs.y[k], 0.0);
            self.sources[k] = Vec2::new(fs.y[k], fs.height[k]);
        }
        let sx: Vec<Real> = self.sources.iter().map(|p| p.x).collect();
        let sz: Vec<Real> = self.sources.iter().map(|p| p.y).collect();
        let nx: Vec<Real> = self.nodes.iter().map(|p| p.x).collect();
        let nz: Vec<Real> = self.nodes.iter().map(|p| p.y).collect();
        let (mut g, mut gx, mut gz) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for &k in &moved {
            // Row k: the node moved (G(p_k, y_m) from the sources' side: r -> -r).
            point_sources(self.nodes[k], &sx, &sz, &mut g, &mut gx, &mut gz);
            for m in 0..n {
                self.g[(k, m)] = g[m];
                self.gz[(k, m)] = -gz[m];
            }
            // Column k: its source moved.
            point_sources(
                self.sources[k],
                &nx,
                &nz,
                self.g.col_as_slice_mut(k),
                &mut gx,
                &mut gz,
            );
            self.gz.col_as_slice_mut(k).copy_from_slice(&gz);
        }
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
        let nx: Vec<Real> = nodes.iter().map(|p| p.x).collect();
        let nz: Vec<Real> = nodes.iter().map(|p| p.y).collect();
        let mut gx = vec![0.0; n];
        for m in 0..n {
            point_sources(
                sources[m],
                &nx,
                &nz,
                g.col_as_slice_mut(m),
                &mut gx,
                gz.col_as_slice_mut(m),
            );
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
    lu: Lu,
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
        let lu = Lu::new(asm.matrix);
        Self {
            nb: asm.nb,
            nf: asm.nf,
            nc: asm.nc,
            lu,
            body_phi: asm.body_phi,
            dz_body: asm.dz_body,
        }
    }

    /// Assemble the influence matrix and the evaluation operators. The matrices are column-major
    /// and are filled column by column; the free-surface block is copied from `block`.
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
        let mut dz_body = Mat::<Real>::zeros(nf, nb);
        let panels = &wetted.panels;
        let bx: Vec<Real> = panels.iter().map(|p| p.mid.x).collect();
        let bz: Vec<Real> = panels.iter().map(|p| p.mid.y).collect();
        let fx: Vec<Real> = block.nodes.iter().map(|p| p.x).collect();
        let fz: Vec<Real> = block.nodes.iter().map(|p| p.y).collect();
        {
            let mut scratch = Scratch::default();
            let (mut s, mut gx, mut gz) = (vec![0.0; nb], vec![0.0; nb], vec![0.0; nb]);
            let mut fgx = vec![0.0; nf];
            for (j, pj) in panels.iter().enumerate() {
                let qj = PanelQuadrature::new(pj);
                let col = a.col_as_slice_mut(j);
                let phi_col = body_phi.col_as_slice_mut(j);
                qj.single_layer_many(
                    pj,
                    &bx,
                    &bz,
                    Some(j),
                    &mut s,
                    &mut gx,
                    &mut gz,
                    &mut scratch,
                );
                for (i, pi) in panels.iter().enumerate() {
                    if i == j {
                        phi_col[i] = influence(pi.mid, pj, true).s;
                        col[i] = self_normal_derivative(pj);
                    } else {
                        phi_col[i] = s[i];
                        col[i] = Vec2::new(gx[i], gz[i]).dot(&pi.n);
                    }
                }
                let (fs_rows, rest) = col[nb..].split_at_mut(nf);
                qj.single_layer_many(
                    pj,
                    &fx,
                    &fz,
                    None,
                    fs_rows,
                    &mut fgx,
                    dz_body.col_as_slice_mut(j),
                    &mut scratch,
                );
                if nc == 1 {
                    rest[0] = pj.length;
                }
            }
            for (m, y) in block.sources.iter().enumerate() {
                let col = a.col_as_slice_mut(nb + m);
                let phi_col = body_phi.col_as_slice_mut(nb + m);
                point_sources(*y, &bx, &bz, phi_col, &mut gx, &mut gz);
                for (i, pi) in panels.iter().enumerate() {
                    col[i] = Vec2::new(gx[i], gz[i]).dot(&pi.n);
                }
                col[nb..nb + nf].copy_from_slice(block.g.col_as_slice(m));
                if nc == 1 {
                    col[nb + nf] = 1.0;
                }
            }
        }
        if nc == 1 {
            a.col_as_slice_mut(nb + nf)[nb..nb + nf].fill(1.0);
        }
        if (0..n).any(|j| a.col_as_slice(j).iter().any(|v| !v.is_finite())) {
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
        let mut phi = Mat::<Real>::zeros(self.nb, ncol);
        matmul(
            phi.as_mut(),
            Accum::Replace,
            self.body_phi.as_ref(),
            strengths,
            1.0,
            Par::Seq,
        );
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

    /// dphi/dz at the free-surface nodes of several solutions, in one product per block.
    pub fn dz_free_surface_many(
        &self,
        sols: &[&Solution],
        block: &FreeSurfaceBlock,
    ) -> Vec<Vec<Real>> {
        let k = sols.len();
        let (nb, nf) = (self.nb, self.nf);
        let sigma = Mat::<Real>::from_fn(nb, k, |i, c| sols[c].sigma[i]);
        let q = Mat::<Real>::from_fn(nf, k, |i, c| sols[c].sources[i]);
        let mut out = Mat::<Real>::zeros(nf, k);
        if nf > 0 {
            matmul(
                out.as_mut(),
                Accum::Replace,
                self.dz_body.as_ref(),
                sigma.as_ref(),
                1.0,
                Par::Seq,
            );
            matmul(
                out.as_mut(),
                Accum::Add,
                block.gz.as_ref(),
                q.as_ref(),
                1.0,
                Par::Seq,
            );
        }
        (0..k).map(|c| out.col_as_slice(c).to_vec()).collect()
    }

    /// dphi/dz at the free-surface nodes of a solution.
    pub fn dz_free_surface(&self, sol: &Solution, block: &FreeSurfaceBlock) -> Vec<Real> {
        let mut out = vec![0.0; self.nf];
        if self.nf == 0 {
            return out;
        }
        let sigma = MatRef::from_column_major_slice(&sol.sigma, self.nb, 1);
        let q = MatRef::from_column_major_slice(&sol.sources, self.nf, 1);
        matmul(
            MatMut::from_column_major_slice_mut(&mut out, self.nf, 1),
            Accum::Replace,
            self.dz_body.as_ref(),
            sigma,
            1.0,
            Par::Seq,
        );
        matmul(
            MatMut::from_column_major_slice_mut(&mut out, self.nf, 1),
            Accum::Add,
            block.gz.as_ref(),
            q,
            1.0,
            Par::Seq,
        );
        out
    }
}

/// A partial-pivoting LU factorisation computed and applied on the calling thread.
#[derive(Debug, Clone)]
struct Lu {
    /// L (unit lower, below the diagonal) and U (on and above it) in one matrix.
    factors: Mat<Real>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
}

impl Lu {
    fn new(mut a: Mat<Real>) -> Self {
        let n = a.nrows();
        let mut perm = vec![0usize; n];
        let mut perm_inv = vec![0usize; n];
        let mut mem = MemBuffer::new(factor::lu_in_place_scratch::<usize, Real>(
            n,
            n,
            Par::Seq,
            Default::default(),
        ));
        factor::lu_in_place(
            a.as_mut(),
            &mut perm,
            &mut perm_inv,
            Par::Seq,
            MemStack::new(&mut mem),
            Default::default(),
        );
        Self {
            factors: a,
            perm,
            perm_inv,
        }
    }

    fn solve_in_place(&self, rhs: MatMut<'_, Real>) {
        let n = self.factors.nrows();
        let mut mem = MemBuffer::new(solve::solve_in_place_scratch::<usize, Real>(
            n,
            rhs.ncols(),
            Par::Seq,
        ));
        let perm = PermRef::new_checked(&self.perm, &self.perm_inv, n);
        solve::solve_in_place(
            self.factors.as_ref(),
            self.factors.as_ref(),
            perm,
            rhs,
            Par::Seq,
            MemStack::new(&mut mem),
        );
    }
}
