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
use std::sync::Arc;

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
    /// The factorised part of the problem that stays put with the grid (None without nodes
    /// that stay put, or if that part is singular: the whole matrix is then factorised).
    pub fixed: Option<Arc<FixedPart>>,
}

/// The rows and columns of the free-surface nodes that never move (the nodes that do not follow
/// the waterline and keep their laid-out source height), with the constant C and the zero-sum
/// row: with them ordered last, the influence matrix is
///
/// ```text
/// [ A_cc  A_cf ]   c: the body panels and the moving free-surface nodes (they change every step)
/// [ A_fc  F    ]   f: the fixed nodes and C, F = [[G_ff, 1], [1^T, 0]] (the same at every step)
/// ```
///
/// F is inverted once; a step then factorises only the Schur complement
/// `A_cc - A_cf F^-1 A_fc` (order c, about a quarter of the unknowns at the paper's grid).
#[derive(Debug)]
pub struct FixedPart {
    /// Free-surface indices of the moving nodes, ascending.
    moving: Vec<usize>,
    /// Free-surface indices of the fixed nodes, ascending.
    fixed: Vec<usize>,
    /// F factorised (fixed nodes, then C).
    lu: Lu,
}

impl FixedPart {
    /// The moving set of `fs`: the nodes that follow the waterline and those not at their rest
    /// position or source height. A function of the grid alone, so that a run and its restored
    /// copy use the same partition.
    fn moving_set(fs: &FreeSurfaceGrid) -> Vec<usize> {
        (0..fs.len())
            .filter(|&k| {
                fs.weight[k] > 0.0 || fs.y[k] != fs.rest[k] || fs.height[k] != fs.rest_height[k]
            })
            .collect()
    }

    /// F of `g` (the block's G) for the complement of `moving`, inverted; None if no node stays
    /// put or F is numerically singular.
    fn new(g: &Mat<Real>, moving: Vec<usize>) -> Option<Self> {
        let nf = g.nrows();
        let mut is_moving = vec![false; nf];
        for &k in &moving {
            is_moving[k] = true;
        }
        let fixed: Vec<usize> = (0..nf).filter(|&k| !is_moving[k]).collect();
        let m = fixed.len();
        if m == 0 {
            return None;
        }
        let f = Mat::<Real>::from_fn(m + 1, m + 1, |i, j| match (i < m, j < m) {
            (true, true) => g[(fixed[i], fixed[j])],
            (false, false) => 0.0,
            _ => 1.0,
        });
        let lu = Lu::new(f);
        let mut probe = Mat::<Real>::from_fn(m + 1, 1, |i, _| 1.0 + i as Real);
        lu.solve_in_place(probe.as_mut());
        if probe.col_as_slice(0).iter().any(|v| !v.is_finite()) {
            return None;
        }
        Some(Self { moving, fixed, lu })
    }

    /// Number of moving free-surface nodes.
    pub fn moving_len(&self) -> usize {
        self.moving.len()
    }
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
            self.refresh_fixed(fs);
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
        self.refresh_fixed(fs);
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
        let fixed = FixedPart::new(&g, FixedPart::moving_set(fs)).map(Arc::new);
        Self {
            g,
            gz,
            sources,
            nodes,
            fixed,
        }
    }

    /// Keep the fixed part if the grid's moving set is the one it was built for, else rebuild it.
    fn refresh_fixed(&mut self, fs: &FreeSurfaceGrid) {
        let moving = FixedPart::moving_set(fs);
        if self.fixed.as_ref().is_some_and(|f| f.moving == moving) {
            return;
        }
        self.fixed = FixedPart::new(&self.g, moving).map(Arc::new);
    }
}

/// The assembled and factorised problem for one wetted geometry.
#[derive(Debug, Clone)]
pub struct Bvp {
    nb: usize,
    nf: usize,
    nc: usize,
    factors: Factors,
    /// phi at the body midpoints from the strengths (nb x (nb + nf)).
    body_phi: Mat<Real>,
    /// dphi/dz at the free-surface nodes from the body strengths (nf x nb).
    dz_body: Mat<Real>,
}

/// How the influence matrix is factorised.
#[derive(Debug, Clone)]
enum Factors {
    /// The whole matrix (unbounded fluid, or no free-surface node stays put).
    Whole(Lu),
    /// The Schur complement on the changing unknowns ([`FixedPart`]).
    Schur {
        fixed: Arc<FixedPart>,
        /// A_cf.
        a_cf: Mat<Real>,
        /// F^-1 A_fc.
        w: Mat<Real>,
        /// A_cc - A_cf F^-1 A_fc.
        schur: Lu,
    },
}

/// An assembled, not yet factorised system.
#[derive(Debug, Clone)]
pub struct Assembly {
    nb: usize,
    nf: usize,
    nc: usize,
    blocks: Blocks,
    body_phi: Mat<Real>,
    dz_body: Mat<Real>,
}

#[derive(Debug, Clone)]
enum Blocks {
    Whole(Mat<Real>),
    Partitioned {
        fixed: Arc<FixedPart>,
        a_cc: Mat<Real>,
        a_cf: Mat<Real>,
        a_fc: Mat<Real>,
    },
}

impl Assembly {
    /// The whole influence matrix in the order of the module's equations (body, free surface,
    /// zero sum; unknowns sigma, q, C), also when it was assembled in blocks; `block` is the one
    /// it was assembled with.
    pub fn matrix(&self, block: &FreeSurfaceBlock) -> Mat<Real> {
        match &self.blocks {
            Blocks::Whole(a) => a.clone(),
            Blocks::Partitioned {
                fixed,
                a_cc,
                a_cf,
                a_fc,
            } => {
                let (nb, nf) = (self.nb, self.nf);
                let n = nb + nf + 1;
                let m = fixed.fixed.len();
                let c_of = |i: usize| if i < nb { i } else { nb + fixed.moving[i - nb] };
                let f_of = |i: usize| if i < m { nb + fixed.fixed[i] } else { n - 1 };
                let mut a = Mat::<Real>::zeros(n, n);
                for j in 0..a_cc.ncols() {
                    for i in 0..a_cc.nrows() {
                        a[(c_of(i), c_of(j))] = a_cc[(i, j)];
                    }
                    for i in 0..a_fc.nrows() {
                        a[(f_of(i), c_of(j))] = a_fc[(i, j)];
                    }
                }
                for j in 0..=m {
                    for i in 0..a_cf.nrows() {
                        a[(c_of(i), f_of(j))] = a_cf[(i, j)];
                    }
                    for i in 0..=m {
                        a[(f_of(i), f_of(j))] = match (i < m, j < m) {
                            (true, true) => block.g[(fixed.fixed[i], fixed.fixed[j])],
                            (false, false) => 0.0,
                            _ => 1.0,
                        };
                    }
                }
                a
            }
        }
    }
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
        let factors = match asm.blocks {
            Blocks::Whole(a) => Factors::Whole(Lu::new(a)),
            Blocks::Partitioned {
                fixed,
                mut a_cc,
                a_cf,
                a_fc,
            } => {
                let mut w = a_fc;
                fixed.lu.solve_in_place(w.as_mut());
                matmul(
                    a_cc.as_mut(),
                    Accum::Add,
                    a_cf.as_ref(),
                    w.as_ref(),
                    -1.0,
                    Par::Seq,
                );
                Factors::Schur {
                    fixed,
                    a_cf,
                    w,
                    schur: Lu::new(a_cc),
                }
            }
        };
        Self {
            nb: asm.nb,
            nf: asm.nf,
            nc: asm.nc,
            factors,
            body_phi: asm.body_phi,
            dz_body: asm.dz_body,
        }
    }

    /// Assemble the influence matrix and the evaluation operators. The matrices are column-major
    /// and are filled column by column; the free-surface block is taken from `block`: with its
    /// [`FixedPart`] only the rows and columns of the changing unknowns are assembled.
    pub fn assemble(
        wetted: &WettedSurface,
        fs: &FreeSurfaceGrid,
        block: &FreeSurfaceBlock,
    ) -> Result<Assembly> {
        let nb = wetted.len();
        let nf = fs.len();
        let nc = usize::from(nf > 0);
        let n = nb + nf + nc;
        let fixed = block.fixed.as_ref().filter(|_| nf > 0);
        // Row r of the whole system goes to (changing set?, row within its set).
        let mut place: Vec<(bool, usize)> = (0..n).map(|i| (true, i)).collect();
        let (ncs, nfs) = match fixed {
            Some(f) => {
                for (k, &i) in f.moving.iter().enumerate() {
                    place[nb + i] = (true, nb + k);
                }
                for (k, &i) in f.fixed.iter().enumerate() {
                    place[nb + i] = (false, k);
                }
                place[n - 1] = (false, f.fixed.len());
                (nb + f.moving.len(), f.fixed.len() + 1)
            }
            None => (n, 0),
        };
        // Changing-set columns: [A_cc; A_fc]; fixed-set columns: A_cf (their F is in `fixed`).
        let mut a_cc = Mat::<Real>::zeros(ncs, ncs);
        let mut a_fc = Mat::<Real>::zeros(nfs, ncs);
        let mut a_cf = Mat::<Real>::zeros(ncs, nfs);
        let mut body_phi = Mat::<Real>::zeros(nb, nb + nf);
        let mut dz_body = Mat::<Real>::zeros(nf, nb);
        let panels = &wetted.panels;
        let bx: Vec<Real> = panels.iter().map(|p| p.mid.x).collect();
        let bz: Vec<Real> = panels.iter().map(|p| p.mid.y).collect();
        let fx: Vec<Real> = block.nodes.iter().map(|p| p.x).collect();
        let fz: Vec<Real> = block.nodes.iter().map(|p| p.y).collect();
        // Free-surface and zero-sum rows of one column, scattered to the two sets.
        let scatter = |rows: &[Real], cc: &mut [Real], fc: &mut [Real]| {
            for (r, v) in rows.iter().enumerate() {
                match place[nb + r] {
                    (true, i) => cc[i] = *v,
                    (false, i) => fc[i] = *v,
                }
            }
        };
        {
            let mut scratch = Scratch::default();
            let (mut s, mut gx, mut gz) = (vec![0.0; nb], vec![0.0; nb], vec![0.0; nb]);
            let mut fgx = vec![0.0; nf];
            let mut rows = vec![0.0; nf + nc];
            for (j, pj) in panels.iter().enumerate() {
                let qj = PanelQuadrature::new(pj);
                let col = a_cc.col_as_slice_mut(j);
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
                if nf == 0 {
                    continue;
                }
                qj.single_layer_many(
                    pj,
                    &fx,
                    &fz,
                    None,
                    &mut rows[..nf],
                    &mut fgx,
                    dz_body.col_as_slice_mut(j),
                    &mut scratch,
                );
                rows[nf] = pj.length;
                scatter(&rows, a_cc.col_as_slice_mut(j), a_fc.col_as_slice_mut(j));
            }
            for (m, y) in block.sources.iter().enumerate() {
                let (changing, jm) = place[nb + m];
                let col = if changing {
                    a_cc.col_as_slice_mut(jm)
                } else {
                    a_cf.col_as_slice_mut(jm)
                };
                let phi_col = body_phi.col_as_slice_mut(nb + m);
                point_sources(*y, &bx, &bz, phi_col, &mut gx, &mut gz);
                for (i, pi) in panels.iter().enumerate() {
                    col[i] = Vec2::new(gx[i], gz[i]).dot(&pi.n);
                }
                let gm = block.g.col_as_slice(m);
                if changing {
                    rows[..nf].copy_from_slice(gm);
                    rows[nf] = 1.0;
                    scatter(&rows, a_cc.col_as_slice_mut(jm), a_fc.col_as_slice_mut(jm));
                } else if let Some(f) = fixed {
                    for (k, &i) in f.moving.iter().enumerate() {
                        col[nb + k] = gm[i];
                    }
                }
            }
        }
        if nc == 1 {
            // The column of C: one on the free-surface rows.
            match fixed {
                Some(f) => a_cf.col_as_slice_mut(f.fixed.len())[nb..].fill(1.0),
                None => a_cc.col_as_slice_mut(n - 1)[nb..n - 1].fill(1.0),
            }
        }
        let finite =
            |a: &Mat<Real>| (0..a.ncols()).all(|j| a.col_as_slice(j).iter().all(|v| v.is_finite()));
        if !(finite(&a_cc) && finite(&a_cf) && finite(&a_fc)) {
            return Err(Error::numerical(
                "an influence coefficient is not finite: a free-surface node or source touches the body",
            ));
        }
        let blocks = match fixed {
            Some(f) => Blocks::Partitioned {
                fixed: f.clone(),
                a_cc,
                a_cf,
                a_fc,
            },
            None => Blocks::Whole(a_cc),
        };
        Ok(Assembly {
            nb,
            nf,
            nc,
            blocks,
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
        let (nb, nf) = (self.nb, self.nf);
        let n = nb + nf + self.nc;
        // The strengths and C in the order of the unknowns (sigma, q, C).
        let mut x = Mat::<Real>::zeros(n, ncol);
        match &self.factors {
            Factors::Whole(lu) => {
                for (c, col) in neumann.iter().enumerate() {
                    x.col_as_slice_mut(c)[..nb].copy_from_slice(col);
                }
                for (c, d) in dirichlet.iter().enumerate() {
                    if let Some(d) = d {
                        x.col_as_slice_mut(c)[nb..nb + nf].copy_from_slice(d);
                    }
                }
                lu.solve_in_place(x.as_mut());
            }
            Factors::Schur {
                fixed,
                a_cf,
                w,
                schur,
            } => {
                // y = F^-1 r_f; (A_cc - A_cf F^-1 A_fc) x_c = r_c - A_cf y; x_f = y - F^-1 A_fc x_c.
                let (mv, fx) = (&fixed.moving, &fixed.fixed);
                let mut rc = Mat::<Real>::zeros(nb + mv.len(), ncol);
                let mut rf = Mat::<Real>::zeros(fx.len() + 1, ncol);
                for (c, col) in neumann.iter().enumerate() {
                    rc.col_as_slice_mut(c)[..nb].copy_from_slice(col);
                }
                for (c, d) in dirichlet.iter().enumerate() {
                    if let Some(d) = d {
                        let rcc = rc.col_as_slice_mut(c);
                        for (k, &i) in mv.iter().enumerate() {
                            rcc[nb + k] = d[i];
                        }
                        let rfc = rf.col_as_slice_mut(c);
                        for (k, &i) in fx.iter().enumerate() {
                            rfc[k] = d[i];
                        }
                    }
                }
                let mut y = rf;
                // Without free-surface data (the psi_i, the body part of phi_t^M) y is zero.
                if dirichlet.iter().any(Option::is_some) {
                    fixed.lu.solve_in_place(y.as_mut());
                    matmul(
                        rc.as_mut(),
                        Accum::Add,
                        a_cf.as_ref(),
                        y.as_ref(),
                        -1.0,
                        Par::Seq,
                    );
                }
                schur.solve_in_place(rc.as_mut());
                matmul(
                    y.as_mut(),
                    Accum::Add,
                    w.as_ref(),
                    rc.as_ref(),
                    -1.0,
                    Par::Seq,
                );
                for c in 0..ncol {
                    let (xc, rcc, yc) =
                        (x.col_as_slice_mut(c), rc.col_as_slice(c), y.col_as_slice(c));
                    xc[..nb].copy_from_slice(&rcc[..nb]);
                    for (k, &i) in mv.iter().enumerate() {
                        xc[nb + i] = rcc[nb + k];
                    }
                    for (k, &i) in fx.iter().enumerate() {
                        xc[nb + i] = yc[k];
                    }
                    xc[n - 1] = yc[fx.len()];
                }
            }
        }
        let strengths = x.get(0..nb + nf, ..);
        let mut phi = Mat::<Real>::zeros(nb, ncol);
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
            let constant = if self.nc == 1 { x[(n - 1, c)] } else { 0.0 };
            let body: Vec<Real> = (0..nb).map(|i| phi[(i, c)] + constant).collect();
            let sigma: Vec<Real> = x.col_as_slice(c)[..nb].to_vec();
            let sources: Vec<Real> = x.col_as_slice(c)[nb..nb + nf].to_vec();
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
