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
//! pivoting LU) and every right-hand side is a back-substitution. With a free surface the part
//! that never changes is factorised once and a geometry factorises only a Schur complement
//! ([`FixedPart`]); the far free-surface nodes see the body through a multipole expansion
//! ([`crate::multipole`]).
//!
//! All dense linear algebra here runs on the calling thread (`Par::Seq`): at these sizes (a few
//! hundred unknowns) faer's thread pool costs more than it saves, and on a shared machine it
//! halves the speed of one LU (see the speed section of `docs/method.md`).

use crate::error::{Error, Result};
use crate::geometry::{FreeSurfaceGrid, WettedSurface};
use crate::green::{PanelQuadrature, Scratch, influence, point_sources, self_normal_derivative};
use crate::math::{Real, Vec2, product_into};
use crate::multipole::Expansion;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::perm::PermRef;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use std::sync::Arc;

/// Influences among the free-surface nodes and sources: they depend only on the grid, which stays
/// put, so they are computed once.
#[derive(Debug, Clone)]
pub struct FreeSurfaceBlock {
    /// `G(p_k, y_m)`, except on the rows kept apart in `moved` ([`FreeSurfaceBlock::g`]).
    g: Mat<Real>,
    /// `dG/dz(p_k, y_m)`, except on the rows kept apart in `moved` ([`FreeSurfaceBlock::gz`]).
    gz: Mat<Real>,
    /// Source positions.
    pub sources: Vec<Vec2>,
    /// Node positions.
    pub nodes: Vec<Vec2>,
    /// The factorised part of the problem that stays put with the grid (None without nodes
    /// that stay put, or if that part is singular: the whole matrix is then factorised).
    pub fixed: Option<Arc<FixedPart>>,
    /// The core of the multipole expansion ([`FreeSurfaceBlock::with_core`]).
    core: Option<Expansion>,
    /// `gz` by its even and odd blocks on the first half of the nodes when the grid is laid out
    /// alike on both sides of y = 0 (its entries then equal their mirror images' bit for bit):
    /// the products of every evaluation read half the entries. Kept with `gz` by
    /// [`FreeSurfaceBlock::new`] and [`FreeSurfaceBlock::update`].
    gz_mirror: Option<MirroredBlocks>,
    /// The rows of the nodes that may move (`FixedPart::moving_set`: those that follow the
    /// waterline, and any away from their place at rest), kept apart from `g` and `gz` (whose own
    /// rows of those nodes, and `gz_mirror`'s, may then be stale): a moving node's row spans
    /// every column of the column-major matrices, so writing it there touches a cache line per
    /// column, while here the rows of all of them of one column are contiguous.
    moved: Option<MovedRows>,
}

/// Rows of [`FreeSurfaceBlock`] kept apart: G and dG/dz at the nodes `idx` (sorted) of every
/// source, column-major (`idx.len()` x n).
#[derive(Debug, Clone)]
struct MovedRows {
    idx: Vec<usize>,
    /// Position in `idx` of each node (`usize::MAX` for the rows not kept apart).
    pos: Vec<usize>,
    g: Mat<Real>,
    gz: Mat<Real>,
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
/// F is factorised once; a step then factorises only the Schur complement
/// `A_cc - A_cf F^-1 A_fc` (order c: 165 of the 436 unknowns at the paper's grid, with the far
/// field of the multipole expansion).
#[derive(Debug)]
pub struct FixedPart {
    /// The grid's moving set it was built for ([`FixedPart::moving_set`]).
    key: Vec<usize>,
    /// Free-surface indices of the changing nodes (the moving set, and with a far field the
    /// nodes too near to be expanded), ascending.
    moving: Vec<usize>,
    /// Free-surface indices of the fixed nodes, ascending.
    fixed: Vec<usize>,
    /// F factorised (fixed nodes, then C).
    lu: Lu,
    /// With the fixed nodes laid out alike on both sides, F by its even and odd blocks (the
    /// solves with free-surface data of every step).
    mirror: Option<MirroredLu>,
    /// The expansion of the changing sources at the far fixed nodes, if there is a core.
    far: Option<FarField>,
}

/// A mirror of indices that reverses consecutive runs (`runs`, (start, length) each) and maps fixed
/// indices to themselves, each with a sign (`by_sign`): the fixed nodes of a grid laid out alike on
/// both sides of y = 0 (node `i` the image of `m - 1 - i`) and C (its own image); the body panels
/// of a mirror-symmetric geometry (panel `i` the image of `nb - 1 - i`) and its changing nodes (`k`
/// of `mv - 1 - k`); the functions of the multipole expansion, each its own image with its parity
/// ([`Expansion::mirror_sign`]). With `image` that map, a vector is `x = s + a`, `s` even
/// (`s[image[i]] = s[i]`, zero on the fixed indices of sign -1) and `a` odd (`a[image[i]] = -a[i]`,
/// zero on those of sign 1), each given by its values on the representatives: the first halves of
/// the runs (the middle of an odd run is its own image and belongs to the even part alone), then
/// the fixed indices of its sign.
#[derive(Debug, Clone)]
struct Mirror {
    runs: Vec<(usize, usize)>,
    /// The indices that are their own image: those of the sign 1, then those of the sign -1.
    by_sign: [Vec<usize>; 2],
}

impl Mirror {
    /// The reversal of `runs` with the fixed indices `fixed` (each with whether its sign is -1).
    fn new(runs: Vec<(usize, usize)>, fixed: Vec<(usize, bool)>) -> Self {
        let by_sign =
            [false, true].map(|odd| fixed.iter().filter(|f| f.1 == odd).map(|f| f.0).collect());
        Self { runs, by_sign }
    }

    /// The reversal of `runs`.
    fn of_runs(runs: Vec<(usize, usize)>) -> Self {
        Self::new(runs, Vec::new())
    }

    /// The expansion's functions as their own images with their parities, after `before`
    /// indices of the sign 1 (the flux row of Z, the column of C in F^-1 Y).
    fn of_terms(before: usize) -> Self {
        Self::new(
            Vec::new(),
            (0..before)
                .map(|i| (i, false))
                .chain((0..Expansion::TERMS).map(|a| (before + a, Expansion::mirror_sign(a) < 0.0)))
                .collect(),
        )
    }

    /// Number of representatives of the even part.
    fn even_len(&self) -> usize {
        self.runs.iter().map(|r| r.1.div_ceil(2)).sum::<usize>() + self.by_sign[0].len()
    }

    /// Number of representatives of the odd part.
    fn odd_len(&self) -> usize {
        self.runs.iter().map(|r| r.1 / 2).sum::<usize>() + self.by_sign[1].len()
    }

    /// The even part of `u` on the representatives: `(u[i] + u[image[i]]) / 2`.
    fn fold_even(&self, u: &[Real], out: &mut [Real]) {
        self.fold(u, 1.0, out);
    }

    /// The odd part of `u` on the representatives: `(u[i] - u[image[i]]) / 2`.
    fn fold_odd(&self, u: &[Real], out: &mut [Real]) {
        self.fold(u, -1.0, out);
    }

    /// `(u[i] + sign u[image[i]]) / 2` on the representatives of the even part (`sign` 1) or of
    /// the odd part (-1).
    fn fold(&self, u: &[Real], sign: Real, out: &mut [Real]) {
        let odd = sign < 0.0;
        let mut o = 0;
        for &(start, len) in &self.runs {
            let run = &u[start..start + len];
            let h = len / 2;
            for (x, (a, b)) in out[o..o + h]
                .iter_mut()
                .zip(run[..h].iter().zip(run.iter().rev()))
            {
                *x = 0.5 * (a + sign * b);
            }
            o += h;
            if !odd && len % 2 == 1 {
                out[o] = run[h];
                o += 1;
            }
        }
        for (x, &i) in out[o..].iter_mut().zip(&self.by_sign[usize::from(odd)]) {
            *x = u[i];
        }
    }

    /// The representatives' entries of `u` (a column whose other entries are not read): the
    /// even part's, or the odd part's.
    fn gather(&self, u: &[Real], odd: bool, out: &mut [Real]) {
        let mut o = 0;
        for &(start, len) in &self.runs {
            let h = if odd { len / 2 } else { len.div_ceil(2) };
            out[o..o + h].copy_from_slice(&u[start..start + h]);
            o += h;
        }
        for (x, &i) in out[o..].iter_mut().zip(&self.by_sign[usize::from(odd)]) {
            *x = u[i];
        }
    }

    /// [`Mirror::gather`] of `u + sign v`, the sums formed on the representatives only.
    fn gather_sum(&self, u: &[Real], v: &[Real], sign: Real, odd: bool, out: &mut [Real]) {
        let mut o = 0;
        for &(start, len) in &self.runs {
            let h = if odd { len / 2 } else { len.div_ceil(2) };
            for ((x, a), b) in out[o..o + h]
                .iter_mut()
                .zip(&u[start..start + h])
                .zip(&v[start..start + h])
            {
                *x = a + sign * b;
            }
            o += h;
        }
        for (x, &i) in out[o..].iter_mut().zip(&self.by_sign[usize::from(odd)]) {
            *x = u[i] + sign * v[i];
        }
    }

    /// `out (+)= s + a` from the parts' values `s`, `a` on the representatives.
    fn join(&self, s: &[Real], a: &[Real], out: &mut [Real], accum: Accum) {
        let (mut e, mut o) = (0, 0);
        let put = |x: &mut Real, v: Real| match accum {
            Accum::Replace => *x = v,
            Accum::Add => *x += v,
        };
        for &(start, len) in &self.runs {
            let run = &mut out[start..start + len];
            let h = len / 2;
            for r in 0..h {
                put(&mut run[r], s[e + r] + a[o + r]);
                put(&mut run[len - 1 - r], s[e + r] - a[o + r]);
            }
            if len % 2 == 1 {
                put(&mut run[h], s[e + h]);
            }
            e += len.div_ceil(2);
            o += h;
        }
        for (&i, v) in self.by_sign[0].iter().zip(&s[e..]) {
            put(&mut out[i], *v);
        }
        for (&i, v) in self.by_sign[1].iter().zip(&a[o..]) {
            put(&mut out[i], *v);
        }
    }

    /// The even and odd blocks of a matrix `a` that maps vectors of the mirror `cols` to vectors
    /// of this one and commutes with them (`a[(image[i], cols.image[k])] == a[(i, k)]` times the
    /// signs of the fixed indices):
    ///
    /// ```text
    /// (a x)[i] = sum_k (a[(i, k)] + a[(i, image[k])]) s[k] + (a[(i, k)] - a[(i, image[k])]) a[k]
    /// ```
    ///
    /// on the representatives `i` and `k` (a column of a fixed index enters the block of its
    /// sign once). Only the representatives' rows of `a` are read: a matrix that commutes to
    /// round-off (one formed by products) is split with an error of its asymmetry, and its other
    /// rows need not be formed.
    fn blocks(&self, a: MatRef<'_, Real>, cols: &Mirror) -> [Mat<Real>; 2] {
        let mut even = Mat::<Real>::zeros(self.even_len(), cols.even_len());
        let mut odd = Mat::<Real>::zeros(self.odd_len(), cols.odd_len());
        let (mut ce, mut co) = (0, 0);
        for &(start, len) in &cols.runs {
            for k in start..start + len.div_ceil(2) {
                let km = 2 * start + len - 1 - k;
                let (ak, am) = (column_of(a, k), column_of(a, km));
                if k == km {
                    self.gather(ak, false, even.col_as_slice_mut(ce));
                    ce += 1;
                    continue;
                }
                self.gather_sum(ak, am, 1.0, false, even.col_as_slice_mut(ce));
                self.gather_sum(ak, am, -1.0, true, odd.col_as_slice_mut(co));
                ce += 1;
                co += 1;
            }
        }
        for &k in &cols.by_sign[0] {
            self.gather(column_of(a, k), false, even.col_as_slice_mut(ce));
            ce += 1;
        }
        for &k in &cols.by_sign[1] {
            self.gather(column_of(a, k), true, odd.col_as_slice_mut(co));
            co += 1;
        }
        [even, odd]
    }

    /// The even and odd parts of the columns of `x` (unit row stride).
    fn split(&self, x: MatRef<'_, Real>) -> [Mat<Real>; 2] {
        let k = x.ncols();
        let (mut s, mut a) = (
            Mat::<Real>::zeros(self.even_len(), k),
            Mat::<Real>::zeros(self.odd_len(), k),
        );
        for c in 0..k {
            let xc = column_of(x, c);
            self.fold_even(xc, s.col_as_slice_mut(c));
            self.fold_odd(xc, a.col_as_slice_mut(c));
        }
        [s, a]
    }

    /// `out (+)=` the vectors whose parts are the columns of `s` and `a`.
    fn join_into(&self, s: &Mat<Real>, a: &Mat<Real>, mut out: MatMut<'_, Real>, accum: Accum) {
        for c in 0..out.ncols() {
            self.join(
                s.col_as_slice(c),
                a.col_as_slice(c),
                column(out.as_mut(), c),
                accum,
            );
        }
    }
}

/// A matrix that commutes with mirrors of its rows and columns ([`Mirror::blocks`]), kept by its
/// even and odd blocks: a product reads half the entries of the whole matrix.
#[derive(Debug, Clone)]
struct MirroredBlocks {
    rows: Mirror,
    cols: Mirror,
    /// The even and odd blocks.
    parts: [Mat<Real>; 2],
}

impl MirroredBlocks {
    fn new(a: MatRef<'_, Real>, rows: Mirror, cols: Mirror) -> Self {
        let parts = rows.blocks(a, &cols);
        Self { rows, cols, parts }
    }

    /// `out (+)= alpha A x`.
    fn times_into(&self, x: MatRef<'_, Real>, out: MatMut<'_, Real>, accum: Accum, alpha: Real) {
        let [s, a] = self.cols.split(x);
        let [even, odd] = &self.parts;
        let (mut ps, mut pa) = (
            Mat::<Real>::zeros(even.nrows(), x.ncols()),
            Mat::<Real>::zeros(odd.nrows(), x.ncols()),
        );
        product_into(
            ps.as_mut(),
            Accum::Replace,
            even.as_ref(),
            s.as_ref(),
            alpha,
        );
        product_into(pa.as_mut(), Accum::Replace, odd.as_ref(), a.as_ref(), alpha);
        self.rows.join_into(&ps, &pa, out, accum);
    }
}

/// An LU factorisation of a matrix that commutes with a mirror of its unknowns, by its even and
/// odd blocks ([`Mirror::blocks`]; F of a fixed set laid out alike, the Schur complement of a
/// mirror-symmetric geometry): `A x = r` splits into the even block's system for the even part
/// of `x` with the even part of `r`, and the odd one's: two factorisations of half the order, a
/// quarter of the work of the whole one, and half the entries of its factors for a solve.
#[derive(Debug, Clone)]
struct MirroredLu {
    mirror: Mirror,
    even: Lu,
    odd: Lu,
}

impl MirroredLu {
    /// From `a`, of which only the representatives' rows are read.
    fn new(a: MatRef<'_, Real>, mirror: Mirror) -> Self {
        let [even, odd] = mirror.blocks(a, &mirror);
        Self {
            mirror,
            even: Lu::new(even),
            odd: Lu::new(odd),
        }
    }

    /// `A^-1 r` in place (`r` with unit row stride).
    fn solve_in_place(&self, r: MatMut<'_, Real>) {
        let [mut s, mut a] = self.mirror.split(r.as_ref());
        self.even.solve_in_place(s.as_mut());
        self.odd.solve_in_place(a.as_mut());
        self.mirror.join_into(&s, &a, r, Accum::Replace);
    }
}

/// Column `c` of `r` as a slice (`r` with unit row stride, as every matrix of this module).
fn column(r: MatMut<'_, Real>, c: usize) -> &mut [Real] {
    r.col_mut(c)
        .try_as_col_major_mut()
        .expect("a column-major matrix")
        .as_slice_mut()
}

/// Column `c` of `a` as a slice (unit row stride).
fn column_of(a: MatRef<'_, Real>, c: usize) -> &[Real] {
    a.col(c)
        .try_as_col_major()
        .expect("a column-major matrix")
        .as_slice()
}

/// G and dG/dz of the source at `y` at the points `at_points` (x and z), written to the entries
/// `at` of the columns `g` and `gz` (`scratch` at least as long as the points).
fn source_rows(
    y: Vec2,
    at_points: (&[Real], &[Real]),
    at: &[usize],
    g: &mut [Real],
    gz: &mut [Real],
    scratch: &mut [Vec<Real>; 3],
) {
    let k = at.len();
    let [sg, sx, sz] = scratch;
    point_sources(
        y,
        at_points.0,
        at_points.1,
        &mut sg[..k],
        &mut sx[..k],
        &mut sz[..k],
    );
    for (i, &p) in at.iter().enumerate() {
        g[p] = sg[i];
        gz[p] = sz[i];
    }
}

/// Row `to` of every column `m` of `a` from row `from` of column `n - 1 - m` (`pairs` of
/// (to, from); the rows `to` and `from` distinct sets): the rows of mirror images.
fn copy_image_rows(a: &mut Mat<Real>, pairs: &[(usize, usize)]) {
    if pairs.is_empty() {
        return;
    }
    let n = a.ncols();
    for m in 0..n {
        let (low, high) = (m.min(n - 1 - m), m.max(n - 1 - m));
        if low == high {
            let col = a.col_as_slice_mut(m);
            for &(to, from) in pairs {
                col[to] = col[from];
            }
            continue;
        }
        // Column m from column n - 1 - m (both in one split of the matrix's storage).
        let (lo, hi) = a.as_mut().split_at_col_mut(high);
        let (lo, hi) = (column(lo, low), column(hi, 0));
        let (col, image) = if m == low { (lo, hi) } else { (hi, lo) };
        for &(to, from) in pairs {
            col[to] = image[from];
        }
    }
}

/// True when `points[at(i)]` is exactly the mirror image under y -> -y of
/// `points[at(len - 1 - i)]` for every `i < len` (a set laid out alike on both sides).
fn laid_out_alike(points: &[Vec2], len: usize, at: impl Fn(usize) -> usize) -> bool {
    (0..len).all(|i| {
        let (a, b) = (points[at(i)], points[at(len - 1 - i)]);
        a.x == -b.x && a.y == b.y
    })
}

/// With a core ([`FreeSurfaceBlock::with_core`]) the fixed set holds only the nodes at least
/// [`crate::multipole::FAR_RATIO`] core radii from its centre (the nearer ones join the changing
/// set), and they see the changing sources that move (the body panels, the sources of the nodes
/// that follow the waterline; all within the core) through the multipole expansion: those
/// columns of `A_fc` are `Y Z`, with `Y = [e_C | U]` fixed (e_C the flux row, U the outer
/// functions at the fixed nodes) and `Z` the flux row and the sources' moments (per step). So
/// `F^-1 A_fc = (F^-1 Y) Z` with F^-1 Y computed once: a step needs one product instead of
/// triangular solves with every changing column, and evaluates the panel integrals at the
/// changing nodes only. The changing columns of the near nodes that stay put do not change:
/// their part of F^-1 A_fc is computed once too.
#[derive(Debug)]
struct FarField {
    exp: Expansion,
    /// Positions in the moving list of the nodes whose sources move (their columns are expanded
    /// through Z, after the body panels').
    expanded: Vec<usize>,
    /// For each position in the moving list, its column in Z (None for the still ones).
    zcol: Vec<Option<usize>>,
    /// Changing-set columns of the near nodes that stay put, and their F^-1 A_fc.
    still: Vec<usize>,
    still_w: Mat<Real>,
    /// F^-1 Y ((fixed + 1) x (1 + terms)).
    x: Mat<Real>,
    /// psi_a at the fixed nodes (fixed x terms).
    psi: Mat<Real>,
    /// psi_a at the fixed sources (fixed x terms): the rows of `A_cf` of the body panels and
    /// of the nodes that follow the waterline (all within the core) are `N Psi_s^T`, N the inner
    /// functions (their normal derivatives on the body) at those points.
    psi_src: Mat<Real>,
    /// Psi_s^T F^-1 Y restricted to the fixed nodes (terms x (1 + terms)).
    k: Mat<Real>,
    /// Psi_s^T of the still columns of F^-1 A_fc (terms x still).
    k_still: Mat<Real>,
    /// The rows of `A_cf` of the still nodes (still x (fixed + 1)), which do not change, times
    /// F^-1 Y and times the still columns of F^-1 A_fc.
    a_still: Mat<Real>,
    ax: Mat<Real>,
    aw: Mat<Real>,
    /// `x`, `psi_src^T` and d psi_a / dz at the fixed nodes (fixed x terms) for the products of
    /// every solve: by their even and odd blocks when the fixed set is laid out alike and the
    /// expansion is centred on the mirror line (the functions' parities, [`Mirror::of_terms`]),
    /// whatever the body's pose.
    x_op: Operator,
    psi_src_t: Operator,
    psi_z_op: Operator,
}

impl FarField {
    /// A matrix over the changing set's columns from one over Z's columns (body panels, then the
    /// expanded nodes) and one over the still nodes.
    fn changing_columns(
        &self,
        nb: usize,
        moving: usize,
        zcols: MatRef<'_, Real>,
        still: MatRef<'_, Real>,
    ) -> Mat<Real> {
        let mut out = Mat::<Real>::zeros(zcols.nrows(), nb + moving);
        for j in 0..nb {
            out.col_mut(j).copy_from(zcols.col(j));
        }
        for (e, &k) in self.expanded.iter().enumerate() {
            out.col_mut(nb + k).copy_from(zcols.col(nb + e));
        }
        for (r, &k) in self.still.iter().enumerate() {
            out.col_mut(nb + k).copy_from(still.col(r));
        }
        out
    }

    #[allow(clippy::too_many_arguments)]
    fn new(
        exp: Expansion,
        g: &Mat<Real>,
        key: &[usize],
        moving: &[usize],
        fixed: &[usize],
        nodes: &[Vec2],
        sources: &[Vec2],
        lu: &Lu,
        mirror: Option<&MirroredLu>,
    ) -> Self {
        let m = fixed.len();
        let t = Expansion::TERMS;
        // With the fixed set laid out alike and the centre on the mirror line, the outer
        // functions at the second half of the nodes and sources are their images' times the
        // parities, exactly: every matrix built from them then commutes with the mirror exactly,
        // and its even and odd blocks are the matrix itself.
        let mirror = mirror.filter(|_| exp.centre.x == 0.0);
        let image = |r: usize| (mirror.is_some() && r >= m - r).then_some(m - 1 - r);
        let mut psi = Mat::<Real>::zeros(m, t);
        let mut psi_z = Mat::<Real>::zeros(m, t);
        let (mut a, mut b) = (vec![0.0; t], vec![0.0; t]);
        for (r, &i) in fixed.iter().enumerate() {
            if let Some(ri) = image(r) {
                for c in 0..t {
                    let sign = Expansion::mirror_sign(c);
                    psi[(r, c)] = sign * psi[(ri, c)];
                    psi_z[(r, c)] = sign * psi_z[(ri, c)];
                }
                continue;
            }
            exp.outer(nodes[i], &mut a, &mut b);
            for c in 0..t {
                psi[(r, c)] = a[c];
                psi_z[(r, c)] = b[c];
            }
        }
        let mut x = Mat::<Real>::zeros(m + 1, 1 + t);
        x[(m, 0)] = 1.0;
        for r in 0..m {
            for c in 0..t {
                x[(r, 1 + c)] = psi[(r, c)];
            }
        }
        match mirror {
            Some(mf) => mf.solve_in_place(x.as_mut()),
            None => lu.solve_in_place(x.as_mut()),
        }
        // Column positions within the moving part of the changing set (offset by the body
        // panels when used).
        let (mut expanded, mut still) = (Vec::new(), Vec::new());
        for (k, i) in moving.iter().enumerate() {
            if key.binary_search(i).is_ok() {
                expanded.push(k);
            } else {
                still.push(k);
            }
        }
        let mut zcol = vec![None; moving.len()];
        for (c, &k) in expanded.iter().enumerate() {
            zcol[k] = Some(c);
        }
        let mut still_w = Mat::<Real>::from_fn(m + 1, still.len(), |r, c| {
            if r < m {
                g[(fixed[r], moving[still[c]])]
            } else {
                1.0
            }
        });
        lu.solve_in_place(still_w.as_mut());
        let mut psi_src = Mat::<Real>::zeros(m, t);
        for (r, &i) in fixed.iter().enumerate() {
            if let Some(ri) = image(r) {
                for c in 0..t {
                    psi_src[(r, c)] = Expansion::mirror_sign(c) * psi_src[(ri, c)];
                }
                continue;
            }
            exp.outer(sources[i], &mut a, &mut b);
            for c in 0..t {
                psi_src[(r, c)] = a[c];
            }
        }
        let k = product(psi_src.transpose(), x.get(0..m, ..));
        let k_still = product(psi_src.transpose(), still_w.get(0..m, ..));
        let a_still = Mat::<Real>::from_fn(still.len(), m + 1, |r, c| {
            if c < m {
                g[(moving[still[r]], fixed[c])]
            } else {
                1.0
            }
        });
        let ax = product(a_still.as_ref(), x.as_ref());
        let aw = product(a_still.as_ref(), still_w.as_ref());
        let mirrored = mirror.is_some();
        let nodes_mirror = || Mirror::of_runs(vec![(0, m)]);
        let x_op = Operator::new(
            x.clone(),
            mirrored.then(|| (Mirror::of_runs(vec![(0, m), (m, 1)]), Mirror::of_terms(1))),
        );
        let psi_src_t = Operator::new(
            psi_src.transpose().to_owned(),
            mirrored.then(|| (Mirror::of_terms(0), nodes_mirror())),
        );
        let psi_z_op = Operator::new(
            psi_z,
            mirrored.then(|| (nodes_mirror(), Mirror::of_terms(0))),
        );
        Self {
            x_op,
            psi_src_t,
            psi_z_op,
            exp,
            expanded,
            zcol,
            still,
            still_w,
            psi_src,
            k,
            k_still,
            a_still,
            ax,
            aw,
            x,
            psi,
        }
    }
}

impl FixedPart {
    /// The far field of a block whose coefficients are expanded ([`Cf::Expanded`],
    /// [`Fc::Expanded`] are built only with one).
    fn far_field(&self) -> &FarField {
        self.far
            .as_ref()
            .expect("an expanded block has a far field")
    }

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

    /// F of `g` (the block's G, nodes at `nodes`) for the complement of `moving`, factorised,
    /// with the far field of `core`; None if no node stays put or F is numerically singular.
    fn new(
        g: &Mat<Real>,
        nodes: &[Vec2],
        sources: &[Vec2],
        key: Vec<usize>,
        core: Option<&Expansion>,
    ) -> Option<Self> {
        let nf = g.nrows();
        let mut is_moving = vec![false; nf];
        for &k in &key {
            is_moving[k] = true;
        }
        // With a far field the nodes too near to be expanded join the changing set (split off
        // from F, their rows would make F^-1 A_fc a difference of large terms: F is a smoothing
        // operator and the rows of a near node alone are not smooth).
        if let Some(e) = core {
            for k in 0..nf {
                if !e.is_far(nodes[k]) {
                    is_moving[k] = true;
                }
            }
        }
        let moving: Vec<usize> = (0..nf).filter(|&k| is_moving[k]).collect();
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
        // F commutes with the mirror when the fixed nodes and their sources are laid out alike
        // (G_ff's entries then equal their images' bit for bit, and C is its own image).
        let at = |i: usize| fixed[i];
        let mirror = (m >= 2
            && m.is_multiple_of(2)
            && laid_out_alike(nodes, m, at)
            && laid_out_alike(sources, m, at))
        .then(|| MirroredLu::new(f.as_ref(), Mirror::of_runs(vec![(0, m), (m, 1)])));
        let lu = Lu::new(f);
        let mut probe = Mat::<Real>::from_fn(m + 1, 1, |i, _| 1.0 + i as Real);
        lu.solve_in_place(probe.as_mut());
        if probe.col_as_slice(0).iter().any(|v| !v.is_finite()) {
            return None;
        }
        let far = core.map(|e| {
            FarField::new(
                e.clone(),
                g,
                &key,
                &moving,
                &fixed,
                nodes,
                sources,
                &lu,
                mirror.as_ref(),
            )
        });
        Some(Self {
            key,
            moving,
            fixed,
            lu,
            mirror,
            far,
        })
    }

    /// `F^-1 r` in place, by the mirrored blocks where the fixed set allows.
    fn solve_in_place(&self, r: MatMut<'_, Real>) {
        match &self.mirror {
            Some(mf) => mf.solve_in_place(r),
            None => self.lu.solve_in_place(r),
        }
    }

    /// Whether F is solved by its even and odd blocks (the fixed nodes laid out alike on both
    /// sides of the mirror y -> -y).
    pub fn is_mirrored(&self) -> bool {
        self.mirror.is_some()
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
    /// with the same values, bit for bit, as [`FreeSurfaceBlock::new`]. The rows of the nodes
    /// that may move (those that follow the waterline, and any away from their place at rest)
    /// are kept apart (`MovedRows`), so which rows are kept (and with it the rounding of dphi/dz)
    /// depends on the grid alone, not on the updates that led to it.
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
        // The rows kept apart: those of the nodes that may move (a new set goes through the
        // matrices, whose other rows are current).
        let target = FixedPart::moving_set(fs);
        if self.moved.as_ref().map_or(&[][..], |r| &r.idx[..]) != &target[..] {
            self.flush_moved();
            self.keep_rows(target);
        }
        let kept = |r: &Option<MovedRows>, k: usize| {
            r.as_ref().map(|r| r.pos[k]).filter(|&p| p != usize::MAX)
        };
        let nx: Vec<Real> = self.nodes.iter().map(|p| p.x).collect();
        let nz: Vec<Real> = self.nodes.iter().map(|p| p.y).collect();
        let (mut gx, mut gz) = (vec![0.0; n], vec![0.0; n]);
        // On a grid laid out exactly alike on both sides of y = 0 (nodes, sources and the moved
        // set), G and dG/dz at (node i, source m) equal those at (n - 1 - i, n - 1 - m) bit for
        // bit (the differences of coordinates only change sign): the moved nodes of the second
        // half (`images`) take their rows and columns from their mirror images'. The kept set
        // is then laid out alike too: a node and its image are both kept apart or neither.
        let mirrored = laid_out_alike(&self.sources, n, |k| k)
            && moved
                .iter()
                .all(|&k| moved.binary_search(&(n - 1 - k)).is_ok());
        let (own, images): (Vec<usize>, Vec<usize>) = if mirrored {
            moved.iter().partition(|&&k| k <= n - 1 - k)
        } else {
            (moved.clone(), Vec::new())
        };
        // Rows: G and dG/dz of each source at the moved nodes, the same values as from the
        // nodes' side; into the rows kept apart, or into the matrices (a node back at rest).
        let (own_kept, own_whole): (Vec<usize>, Vec<usize>) =
            own.iter().partition(|&&k| kept(&self.moved, k).is_some());
        let own_pos: Vec<usize> = own_kept
            .iter()
            .filter_map(|&k| kept(&self.moved, k))
            .collect();
        let rows_of = |set: &[usize]| -> (Vec<Real>, Vec<Real>) {
            (
                set.iter().map(|&k| self.nodes[k].x).collect(),
                set.iter().map(|&k| self.nodes[k].y).collect(),
            )
        };
        let ((kx, kz), (wx, wz)) = (rows_of(&own_kept), rows_of(&own_whole));
        let mut scratch: [Vec<Real>; 3] = std::array::from_fn(|_| vec![0.0; own.len()]);
        for m in 0..n {
            if let Some(r) = self.moved.as_mut() {
                let (g, gz) = (r.g.col_as_slice_mut(m), r.gz.col_as_slice_mut(m));
                source_rows(self.sources[m], (&kx, &kz), &own_pos, g, gz, &mut scratch);
            }
            if !own_whole.is_empty() {
                let (g, gz) = (self.g.col_as_slice_mut(m), self.gz.col_as_slice_mut(m));
                source_rows(self.sources[m], (&wx, &wz), &own_whole, g, gz, &mut scratch);
            }
        }
        // Image rows from their images' (each pair kept apart, or neither).
        let (image_kept, image_whole): (Vec<usize>, Vec<usize>) = images
            .iter()
            .partition(|&&k| kept(&self.moved, k).is_some());
        if let Some(r) = self.moved.as_mut() {
            let image_pos: Vec<(usize, usize)> = image_kept
                .iter()
                .map(|&k| (r.pos[k], r.pos[n - 1 - k]))
                .collect();
            for a in [&mut r.g, &mut r.gz] {
                copy_image_rows(a, &image_pos);
            }
        }
        let image_rows: Vec<(usize, usize)> = image_whole.iter().map(|&k| (k, n - 1 - k)).collect();
        for a in [&mut self.g, &mut self.gz] {
            copy_image_rows(a, &image_rows);
        }
        // Columns of the moved sources, and their entries on the rows kept apart.
        for &k in &own {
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
        let mut image = vec![0.0; n];
        for &k in &images {
            for a in [&mut self.g, &mut self.gz] {
                for (x, y) in image.iter_mut().zip(a.col_as_slice(n - 1 - k).iter().rev()) {
                    *x = *y;
                }
                a.col_as_slice_mut(k).copy_from_slice(&image);
            }
        }
        if let Some(rows) = self.moved.as_mut() {
            for &k in &moved {
                for (a, kept) in [(&self.g, &mut rows.g), (&self.gz, &mut rows.gz)] {
                    let (col, kc) = (a.col_as_slice(k), kept.col_as_slice_mut(k));
                    for (p, &i) in rows.idx.iter().enumerate() {
                        kc[p] = col[i];
                    }
                }
            }
        }
        if mirrored {
            self.split_gz(&own, &own_whole);
        } else {
            self.gz_mirror = None;
        }
        self.refresh_fixed(fs);
    }

    /// Keep the rows `idx` (sorted) apart, read from `g` and `gz` (current on them).
    fn keep_rows(&mut self, idx: Vec<usize>) {
        debug_assert!(self.moved.is_none());
        if idx.is_empty() {
            return;
        }
        let n = self.g.ncols();
        let mut pos = vec![usize::MAX; n];
        for (p, &k) in idx.iter().enumerate() {
            pos[k] = p;
        }
        let gather = |a: &Mat<Real>| Mat::<Real>::from_fn(idx.len(), n, |p, m| a[(idx[p], m)]);
        let (g, gz) = (gather(&self.g), gather(&self.gz));
        self.moved = Some(MovedRows { idx, pos, g, gz });
    }

    /// Write the rows kept apart back into `g` and `gz` (and `gz_mirror`'s rows of them).
    fn flush_moved(&mut self) {
        let Some(rows) = self.moved.take() else {
            return;
        };
        let n = self.g.ncols();
        for (a, kept) in [(&mut self.g, &rows.g), (&mut self.gz, &rows.gz)] {
            for m in 0..n {
                let (col, kc) = (a.col_as_slice_mut(m), kept.col_as_slice(m));
                for (p, &i) in rows.idx.iter().enumerate() {
                    col[i] = kc[p];
                }
            }
        }
        if self.gz_mirror.is_some() {
            // The rows' representatives (the kept set of a mirrored block is symmetric).
            let reps: Vec<usize> = rows
                .idx
                .iter()
                .map(|&k| k.min(n - 1 - k))
                .collect::<std::collections::BTreeSet<_>>()
                .into_iter()
                .collect();
            self.split_gz(&reps, &reps);
        }
    }

    /// `G(p_k, y_m)`.
    pub fn g(&self, k: usize, m: usize) -> Real {
        match &self.moved {
            Some(r) if r.pos[k] != usize::MAX => r.g[(r.pos[k], m)],
            _ => self.g[(k, m)],
        }
    }

    /// `dG/dz(p_k, y_m)`.
    pub fn gz(&self, k: usize, m: usize) -> Real {
        match &self.moved {
            Some(r) if r.pos[k] != usize::MAX => r.gz[(r.pos[k], m)],
            _ => self.gz[(k, m)],
        }
    }

    /// Column `m` of G (every node) into `out`.
    fn g_column(&self, m: usize, out: &mut [Real]) {
        out.copy_from_slice(self.g.col_as_slice(m));
        if let Some(r) = &self.moved {
            for (p, &i) in r.idx.iter().enumerate() {
                out[i] = r.g[(p, m)];
            }
        }
    }

    /// Recompute the columns `cols` and the rows `rows` (nodes of the first half) of the even and
    /// odd blocks of `gz` ([`FreeSurfaceBlock::gz_mirror`]), all of them when there are none
    /// yet; the grid laid out alike on both sides (an odd number of nodes has no split). The
    /// columns and rows of `gz` read must be current.
    fn split_gz(&mut self, cols: &[usize], rows: &[usize]) {
        let n = self.gz.nrows();
        if n < 2 || !n.is_multiple_of(2) {
            self.gz_mirror = None;
            return;
        }
        let h = n / 2;
        let gz = &self.gz;
        let Some(split) = &mut self.gz_mirror else {
            let mirror = Mirror::of_runs(vec![(0, n)]);
            self.gz_mirror = Some(MirroredBlocks::new(gz.as_ref(), mirror.clone(), mirror));
            return;
        };
        // Rows a column at a time (the matrices are column-major), then the columns.
        for (m, sign) in split.parts.iter_mut().zip([1.0, -1.0]) {
            if !rows.is_empty() {
                for c in 0..h {
                    let (own, image) = (gz.col_as_slice(c), gz.col_as_slice(n - 1 - c));
                    let col = m.col_as_slice_mut(c);
                    for &k in rows {
                        col[k] = own[k] + sign * image[k];
                    }
                }
            }
            for &k in cols {
                let (own, image) = (gz.col_as_slice(k), gz.col_as_slice(n - 1 - k));
                let col = m.col_as_slice_mut(k);
                for i in 0..h {
                    col[i] = own[i] + sign * image[i];
                }
            }
        }
    }

    /// dphi/dz at the nodes due to the free-surface sources of strengths `q`.
    pub fn dz_of_sources(&self, q: &[Real]) -> Vec<Real> {
        let n = self.nodes.len();
        let mut out = vec![0.0; n];
        self.add_gz_times(
            MatRef::from_column_major_slice(q, n, 1),
            MatMut::from_column_major_slice_mut(&mut out, n, 1),
        );
        out
    }

    /// Whether `gz` is also held by its even and odd blocks (a grid laid out alike on both
    /// sides).
    pub fn is_gz_mirrored(&self) -> bool {
        self.gz_mirror.is_some()
    }

    /// `out += gz q` (`q` free-surface source strengths, `out` nodes).
    fn add_gz_times(&self, q: MatRef<'_, Real>, mut out: MatMut<'_, Real>) {
        let k = q.ncols();
        // The rows kept apart: their part of `out` before the product, and their products.
        let kept = self.moved.as_ref().map(|r| {
            let mut prod = Mat::<Real>::zeros(r.idx.len(), k);
            product_into(prod.as_mut(), Accum::Replace, r.gz.as_ref(), q, 1.0);
            for c in 0..k {
                let (pc, oc) = (prod.col_as_slice_mut(c), column(out.as_mut(), c));
                for (x, &i) in pc.iter_mut().zip(&r.idx) {
                    *x += oc[i];
                }
            }
            (r, prod)
        });
        match &self.gz_mirror {
            Some(split) => split.times_into(q, out.as_mut(), Accum::Add, 1.0),
            None => product_into(out.as_mut(), Accum::Add, self.gz.as_ref(), q, 1.0),
        }
        if let Some((r, prod)) = kept {
            for c in 0..k {
                let (pc, oc) = (prod.col_as_slice(c), column(out.as_mut(), c));
                for (x, &i) in pc.iter().zip(&r.idx) {
                    oc[i] = *x;
                }
            }
        }
    }

    /// Compute the block of a grid.
    pub fn new(fs: &FreeSurfaceGrid) -> Self {
        Self::with_core(fs, None)
    }

    /// Compute the block of a grid. With `core` = (centre, radius), the influence of everything
    /// within `radius` of `centre` reaches the fixed nodes at least twice as far through the
    /// multipole expansion ([`crate::multipole`]); a step whose body or moving sources leave the
    /// core is assembled without it.
    pub fn with_core(fs: &FreeSurfaceGrid, core: Option<(Vec2, Real)>) -> Self {
        let core = core.map(|(centre, radius)| Expansion { centre, radius });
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
        let fixed = FixedPart::new(
            &g,
            &nodes,
            &sources,
            FixedPart::moving_set(fs),
            core.as_ref(),
        )
        .map(Arc::new);
        let mut b = Self {
            g,
            gz,
            sources,
            nodes,
            fixed,
            core,
            gz_mirror: None,
            moved: None,
        };
        if laid_out_alike(&b.sources, n, |k| k) {
            b.split_gz(&[], &[]);
        }
        b.keep_rows(FixedPart::moving_set(fs));
        b
    }

    /// Keep the fixed part if the grid's moving set is the one it was built for, else rebuild it.
    fn refresh_fixed(&mut self, fs: &FreeSurfaceGrid) {
        let moving = FixedPart::moving_set(fs);
        if self.fixed.as_ref().is_some_and(|f| f.key == moving) {
            return;
        }
        // F and the far field are built from G whole: the rows kept apart go back first and are
        // kept apart again after.
        let kept = self.moved.as_ref().map(|r| r.idx.clone());
        self.flush_moved();
        self.fixed = FixedPart::new(
            &self.g,
            &self.nodes,
            &self.sources,
            moving,
            self.core.as_ref(),
        )
        .map(Arc::new);
        if let Some(idx) = kept {
            self.keep_rows(idx);
        }
    }
}

/// The assembled and factorised problem for one wetted geometry.
#[derive(Debug, Clone)]
pub struct Bvp {
    nb: usize,
    nf: usize,
    nc: usize,
    factors: Factors,
    /// phi at the body midpoints from the strengths.
    body_phi: BodyPhi,
    /// dphi/dz at the free-surface nodes from the body strengths.
    dz_body: DzBody,
}

/// phi at the body midpoints from the strengths.
#[derive(Debug, Clone)]
enum BodyPhi {
    /// nb x (nb + nf).
    Dense(Mat<Real>),
    /// The columns of the body panels and the changing sources (nb x (nb + moving)), and the
    /// inner functions at the midpoints (nb x terms) for the fixed sources, seen through their
    /// outer functions ([`FarField`]).
    Split {
        fixed: Arc<FixedPart>,
        direct: Operator,
        inner: Operator,
    },
}

/// A matrix kept whole, or by its even and odd blocks when it commutes with mirrors of its rows
/// and columns.
#[derive(Debug, Clone)]
enum Operator {
    Whole(Mat<Real>),
    Mirrored(Box<MirroredBlocks>),
}

impl Operator {
    /// `a` whole, or by its blocks under the mirrors `mirrors` (of its rows, of its columns).
    fn new(a: Mat<Real>, mirrors: Option<(Mirror, Mirror)>) -> Self {
        match mirrors {
            Some((rows, cols)) => {
                Operator::Mirrored(Box::new(MirroredBlocks::new(a.as_ref(), rows, cols)))
            }
            None => Operator::Whole(a),
        }
    }

    /// `out (+)= alpha A x`.
    fn times_into(&self, x: MatRef<'_, Real>, out: MatMut<'_, Real>, accum: Accum, alpha: Real) {
        match self {
            Operator::Whole(a) => product_into(out, accum, a.as_ref(), x, alpha),
            Operator::Mirrored(m) => m.times_into(x, out, accum, alpha),
        }
    }

    /// `A x`.
    fn times(&self, x: MatRef<'_, Real>) -> Mat<Real> {
        let rows = match self {
            Operator::Whole(a) => a.nrows(),
            Operator::Mirrored(m) => m.rows.even_len() + m.rows.odd_len(),
        };
        let mut out = Mat::<Real>::zeros(rows, x.ncols());
        self.times_into(x, out.as_mut(), Accum::Replace, 1.0);
        out
    }
}

/// The rows of the changing set in the fixed columns.
#[derive(Debug, Clone)]
enum Cf {
    /// A_cf itself.
    Dense(Mat<Real>),
    /// The inner functions at the body panels (normal derivatives) and at the nodes that follow
    /// the waterline (values), `(nb + expanded) x terms`: those rows of A_cf are this times
    /// `Psi_s^T` (and one in the column of C for the nodes); the still nodes' rows are fixed
    /// ([`FarField`]). With it, the same for the products of the solves (by its blocks for a
    /// mirrored changing system).
    Expanded(Mat<Real>, Operator),
}

/// dphi/dz at the free-surface nodes from the body strengths.
#[derive(Debug, Clone)]
enum DzBody {
    /// nf x nb.
    Dense(Mat<Real>),
    /// The rows of the directly evaluated nodes (`FarField::direct`), and the panels' moments
    /// for the far nodes (their rows are `psi_z` times the moments).
    Split {
        fixed: Arc<FixedPart>,
        direct: Mat<Real>,
        moments: Operator,
    },
}

/// How the influence matrix is factorised.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)] // one per geometry: its size does not matter
enum Factors {
    /// The whole matrix (unbounded fluid, or no free-surface node stays put).
    Whole(Lu),
    /// The Schur complement on the changing unknowns ([`FixedPart`]).
    Schur {
        fixed: Arc<FixedPart>,
        /// A_cf.
        a_cf: Cf,
        /// With the far field, `Psi_s^T F^-1 A_fc`.
        p: Option<Operator>,
        /// F^-1 A_fc.
        w: Coupling,
        /// A_cc - A_cf F^-1 A_fc.
        schur: SchurLu,
    },
}

/// The factorised Schur complement: whole, or by its even and odd blocks when the changing
/// system commutes with the mirror (`Assembly::schur_runs`).
#[derive(Debug, Clone)]
enum SchurLu {
    Whole(Lu),
    Mirrored(Box<MirroredLu>),
}

impl SchurLu {
    fn new(s: Mat<Real>, runs: Option<&[(usize, usize)]>) -> Self {
        match runs {
            Some(runs) => SchurLu::Mirrored(Box::new(MirroredLu::new(
                s.as_ref(),
                Mirror::of_runs(runs.to_vec()),
            ))),
            None => SchurLu::Whole(Lu::new(s)),
        }
    }

    fn solve_in_place(&self, r: MatMut<'_, Real>) {
        match self {
            SchurLu::Whole(lu) => lu.solve_in_place(r),
            SchurLu::Mirrored(m) => m.solve_in_place(r),
        }
    }
}

/// `W = F^-1 A_fc`, dense or, with the far field, as `[(F^-1 Y) Z | W_still]` in the columns of
/// Z and of the still nodes ([`FarField`]): a solve applies the two factors (as many entries as
/// W itself) and W is never formed.
#[derive(Debug, Clone)]
enum Coupling {
    Dense(Mat<Real>),
    Expanded {
        /// Z of `A_fc = Y Z`.
        z: Mat<Real>,
        /// Z for the products of the solves (by its blocks for a mirrored changing system).
        z_op: Operator,
        /// The row of C of W: C of every solution, whose fixed strengths may then wait
        /// ([`Deferred`]).
        c_row: Vec<Real>,
    },
}

impl Coupling {
    /// `y -= W x` (`x` over the changing set, `y` over the fixed set and C).
    fn sub_times(
        &self,
        fixed: &FixedPart,
        nb: usize,
        x: MatRef<'_, Real>,
        mut y: MatMut<'_, Real>,
    ) {
        match self {
            Coupling::Dense(w) => product_into(y, Accum::Add, w.as_ref(), x, -1.0),
            Coupling::Expanded { z, z_op, .. } => {
                let far = fixed.far_field();
                let k = x.ncols();
                let xz = Mat::<Real>::from_fn(z.ncols(), k, |j, c| {
                    if j < nb {
                        x[(j, c)]
                    } else {
                        x[(nb + far.expanded[j - nb], c)]
                    }
                });
                let xs = Mat::<Real>::from_fn(far.still.len(), k, |r, c| x[(nb + far.still[r], c)]);
                let zx = z_op.times(xz.as_ref());
                far.x_op
                    .times_into(zx.as_ref(), y.as_mut(), Accum::Add, -1.0);
                product_into(y, Accum::Add, far.still_w.as_ref(), xs.as_ref(), -1.0);
            }
        }
    }
}

/// Row `i` of `W = [(F^-1 Y) Z | W_still]` ([`Coupling::Expanded`]).
fn expanded_row(fixed: &FixedPart, nb: usize, z: &Mat<Real>, i: usize) -> Vec<Real> {
    let far = fixed.far_field();
    let xz = product(far.x.get(i..i + 1, ..), z.as_ref());
    let row = far.changing_columns(
        nb,
        fixed.moving.len(),
        xz.as_ref(),
        far.still_w.get(i..i + 1, ..),
    );
    row.row(0).iter().copied().collect()
}

/// An assembled, not yet factorised system.
#[derive(Debug, Clone)]
pub struct Assembly {
    nb: usize,
    nf: usize,
    nc: usize,
    blocks: Blocks,
    body_phi: BodyPhi,
    dz_body: DzBody,
    mirrored: bool,
    /// The runs of the changing unknowns that the mirror reverses ([`MirroredLu`]; the body
    /// panels, the changing nodes) when the whole changing system commutes with it: the panels
    /// assembled from their images with the expansion's centre on the mirror line, the changing
    /// nodes and sources laid out alike on both sides, F split by its mirror, and the expanded
    /// and still nodes paired alike. Its Schur complement then commutes with the mirror to
    /// round-off (the products that form it).
    schur_runs: Option<Vec<(usize, usize)>>,
}

#[derive(Debug, Clone)]
enum Blocks {
    Whole(Mat<Real>),
    Partitioned {
        fixed: Arc<FixedPart>,
        a_cc: Mat<Real>,
        a_cf: Cf,
        a_fc: Fc,
    },
}

/// The rows of the fixed set in the changing columns.
#[derive(Debug, Clone)]
enum Fc {
    /// A_fc itself.
    Dense(Mat<Real>),
    /// Z of `A_fc = Y Z` ([`FarField`]).
    Expanded(Mat<Real>),
}

impl Fc {
    fn dense(&self, fixed: &FixedPart, block: &FreeSurfaceBlock, nb: usize) -> Mat<Real> {
        match self {
            Fc::Dense(a) => a.clone(),
            Fc::Expanded(z) => {
                let far = fixed.far_field();
                let m = fixed.fixed.len();
                let mut yz = Mat::<Real>::zeros(m + 1, z.ncols());
                product_into(
                    yz.get_mut(0..m, ..),
                    Accum::Replace,
                    far.psi.as_ref(),
                    z.get(1.., ..),
                    1.0,
                );
                for j in 0..z.ncols() {
                    yz[(m, j)] = z[(0, j)];
                }
                let still = Mat::<Real>::from_fn(m + 1, far.still.len(), |r, c| {
                    if r < m {
                        block.g(fixed.fixed[r], fixed.moving[far.still[c]])
                    } else {
                        1.0
                    }
                });
                far.changing_columns(nb, fixed.moving.len(), yz.as_ref(), still.as_ref())
            }
        }
    }
}

impl Cf {
    /// `rc -= A_cf y`; with the far field returns `Psi_s^T y` (of the fixed sources).
    fn sub_times(
        &self,
        fixed: &FixedPart,
        nb: usize,
        y: MatRef<'_, Real>,
        mut rc: MatMut<'_, Real>,
    ) -> Option<Mat<Real>> {
        match self {
            Cf::Dense(a) => {
                product_into(rc, Accum::Add, a.as_ref(), y, -1.0);
                None
            }
            Cf::Expanded(_, n_op) => {
                let far = fixed.far_field();
                let m = fixed.fixed.len();
                let k = y.ncols();
                let v = far.psi_src_t.times(y.get(0..m, ..));
                let nv = n_op.times(v.as_ref());
                let sv = product(far.a_still.as_ref(), y);
                for c in 0..k {
                    for i in 0..nb {
                        rc[(i, c)] -= nv[(i, c)];
                    }
                    for (e, &j) in far.expanded.iter().enumerate() {
                        rc[(nb + j, c)] -= nv[(nb + e, c)] + y[(m, c)];
                    }
                    for (r, &j) in far.still.iter().enumerate() {
                        rc[(nb + j, c)] -= sv[(r, c)];
                    }
                }
                Some(v)
            }
        }
    }

    fn dense(&self, fixed: &FixedPart, nb: usize) -> Mat<Real> {
        match self {
            Cf::Dense(a) => a.clone(),
            Cf::Expanded(n, _) => {
                let far = fixed.far_field();
                let m = fixed.fixed.len();
                let nps = product(n.as_ref(), far.psi_src.transpose());
                let mut a = Mat::<Real>::zeros(nb + fixed.moving.len(), m + 1);
                for c in 0..m {
                    for i in 0..nb {
                        a[(i, c)] = nps[(i, c)];
                    }
                    for (e, &j) in far.expanded.iter().enumerate() {
                        a[(nb + j, c)] = nps[(nb + e, c)];
                    }
                }
                for &j in &far.expanded {
                    a[(nb + j, m)] = 1.0;
                }
                for (r, &j) in far.still.iter().enumerate() {
                    for c in 0..=m {
                        a[(nb + j, c)] = far.a_still[(r, c)];
                    }
                }
                a
            }
        }
    }
}

impl Assembly {
    /// True when the second half of the body panels took their integrals from their mirror
    /// images (a geometry symmetric about y = 0, assembled with the far field).
    pub fn mirrored(&self) -> bool {
        self.mirrored
    }

    /// True when the fixed nodes' rows of the moving sources were assembled through the
    /// multipole expansion.
    pub fn expanded(&self) -> bool {
        matches!(
            self.blocks,
            Blocks::Partitioned {
                a_fc: Fc::Expanded(_),
                ..
            }
        )
    }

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
                let a_fc = &a_fc.dense(fixed, block, self.nb);
                let a_cf = &a_cf.dense(fixed, self.nb);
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
                            (true, true) => block.g(fixed.fixed[i], fixed.fixed[j]),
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

/// A solution whose strengths of the fixed free-surface sources lack their part from the
/// changing unknowns, `-W x_c`, and whose potential on the body is not formed
/// ([`Bvp::solve_deferred`]): its body strengths, the strengths of the changing nodes and C are
/// those of the solution. Everything in it is linear in the problem's data, so a linear
/// combination of deferred solutions of one system gives, at once, the fixed strengths
/// ([`Bvp::completed_sources`]: one product with W for the combination instead of one per
/// problem) and the potential on the body ([`Bvp::body_of`]) of the combination.
#[derive(Debug, Clone, PartialEq)]
pub struct Deferred {
    sigma: Vec<Real>,
    /// The free-surface strengths; of the fixed nodes `y = F^-1 r_f` while pending.
    sources: Vec<Real>,
    constant: Real,
    part: Part,
}

/// What a [`Deferred`] solution holds besides its strengths.
#[derive(Debug, Clone, PartialEq)]
enum Part {
    /// The fixed strengths wait; `Psi_s^T y`, the fixed sources' coefficients of the expansion
    /// before their coupling to the changing unknowns, for the potential on the body.
    Pending(Vec<Real>),
    /// A system that does not defer: the solution is complete, with its potential on the body.
    Complete(Vec<Real>),
}

impl Deferred {
    /// Whether its fixed strengths still wait (false where the system does not defer).
    pub fn pending(&self) -> bool {
        matches!(self.part, Part::Pending(_))
    }

    /// Body source strengths sigma_j.
    pub fn sigma(&self) -> &[Real] {
        &self.sigma
    }

    /// `self += a other` (both of the same system).
    pub fn add_scaled(&mut self, a: Real, other: &Deferred) {
        let axpy = |x: &mut [Real], y: &[Real]| {
            for (x, y) in x.iter_mut().zip(y) {
                *x += a * y;
            }
        };
        axpy(&mut self.sigma, &other.sigma);
        axpy(&mut self.sources, &other.sources);
        self.constant += a * other.constant;
        match (&mut self.part, &other.part) {
            (Part::Pending(x), Part::Pending(y)) | (Part::Complete(x), Part::Complete(y)) => {
                axpy(x, y)
            }
            _ => unreachable!("deferred solutions of one system"),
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

impl Solution {
    /// `self += a other`: the solution of the problem with the data combined the same way.
    pub fn add_scaled(&mut self, a: Real, other: &Solution) {
        for (x, y) in self
            .body
            .iter_mut()
            .chain(self.sigma.iter_mut())
            .chain(self.sources.iter_mut())
            .zip(other.body.iter().chain(&other.sigma).chain(&other.sources))
        {
            *x += a * y;
        }
        self.constant += a * other.constant;
    }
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
                let nb = asm.nb;
                let (w, p) = match (&a_cf, a_fc) {
                    (Cf::Expanded(n, _), Fc::Expanded(z)) => {
                        let wc = expanded_row(&fixed, nb, &z, fixed.fixed.len());
                        let p = schur_of_expanded(
                            &fixed,
                            nb,
                            n,
                            &z,
                            &wc,
                            &mut a_cc,
                            asm.schur_runs.is_some(),
                        );
                        // With the changing system mirrored, Z and P commute with the mirrors of
                        // the expansion's functions and of the changing set.
                        let runs = asm.schur_runs.as_ref();
                        let ne = z.ncols() - nb;
                        let z_op = Operator::new(
                            z.clone(),
                            runs.map(|_| {
                                (
                                    Mirror::of_terms(1),
                                    Mirror::of_runs(vec![(0, nb), (nb, ne)]),
                                )
                            }),
                        );
                        let p = Operator::new(
                            p,
                            runs.map(|r| (Mirror::of_terms(0), Mirror::of_runs(r.clone()))),
                        );
                        (Coupling::Expanded { z, z_op, c_row: wc }, Some(p))
                    }
                    (_, a_fc) => {
                        let w = match a_fc {
                            Fc::Dense(mut w) => {
                                fixed.lu.solve_in_place(w.as_mut());
                                w
                            }
                            Fc::Expanded(z) => {
                                let far = fixed.far_field();
                                let xz = product(far.x.as_ref(), z.as_ref());
                                far.changing_columns(
                                    nb,
                                    fixed.moving.len(),
                                    xz.as_ref(),
                                    far.still_w.as_ref(),
                                )
                            }
                        };
                        let a = a_cf.dense(&fixed, nb);
                        product_into(a_cc.as_mut(), Accum::Add, a.as_ref(), w.as_ref(), -1.0);
                        (Coupling::Dense(w), None)
                    }
                };
                Factors::Schur {
                    fixed,
                    a_cf,
                    p,
                    w,
                    schur: SchurLu::new(a_cc, asm.schur_runs.as_deref()),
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
        let panels = &wetted.panels;
        // The far field, when the body and the moving sources lie within its core.
        let far = fixed.and_then(|f| {
            f.far.as_ref().filter(|ff| {
                panels.iter().all(|p| ff.exp.holds_panel(p))
                    && f.key.iter().all(|&i| ff.exp.holds(block.sources[i]))
            })
        });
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
        let terms = Expansion::TERMS;
        // Changing-set columns: [A_cc; A_fc] (A_fc as Z with the far field); fixed-set columns:
        // A_cf (their F is in `fixed`).
        let mut a_cc = Mat::<Real>::zeros(ncs, ncs);
        let mut a_fc = match far {
            Some(ff) => Mat::<Real>::zeros(1 + terms, nb + ff.expanded.len()),
            None => Mat::<Real>::zeros(nfs, ncs),
        };
        // With the far field the fixed sources' rows of A_cf and columns of phi on the body come
        // from the expansion: neither is assembled.
        let mut a_cf = match far {
            Some(_) => Mat::<Real>::zeros(0, 0),
            None => Mat::<Real>::zeros(ncs, nfs),
        };
        let mut body_phi = Mat::<Real>::zeros(nb, if far.is_some() { ncs } else { nb + nf });
        // dphi/dz from the body at the nodes evaluated directly (all of them without far field).
        let targets: Vec<usize> = match (far, fixed) {
            (Some(_), Some(f)) => f.moving.clone(),
            _ => (0..nf).collect(),
        };
        let nt = targets.len();
        let mut dz_direct = Mat::<Real>::zeros(nt, nb);
        let bx: Vec<Real> = panels.iter().map(|p| p.mid.x).collect();
        let bz: Vec<Real> = panels.iter().map(|p| p.mid.y).collect();
        let fx: Vec<Real> = targets.iter().map(|&i| block.nodes[i].x).collect();
        let fz: Vec<Real> = targets.iter().map(|&i| block.nodes[i].y).collect();
        // The free-surface and flux rows of a changing column (in the order of the free-surface
        // nodes, then the flux row), scattered to A_cc and A_fc.
        let scatter = |rows: &[Real], cc: &mut [Real], fc: &mut [Real]| {
            for (r, v) in rows.iter().enumerate() {
                match place[nb + r] {
                    (true, i) => cc[i] = *v,
                    (false, i) => fc[i] = *v,
                }
            }
        };
        // With the far field and a mirror-symmetric geometry (the wetted surface to round-off,
        // the directly evaluated nodes exactly), a panel in the second half takes its integrals
        // from the column of its mirror image, panel nb - 1 - j: the rows mirrored (panel
        // i <-> nb - 1 - i, node t <-> nt - 1 - t), the values the same.
        let mirrored = far.is_some()
            && wetted.is_mirror_symmetric()
            && laid_out_alike(&block.nodes, nt, |t| targets[t]);
        // With the expansion's centre on the mirror line, the moments of a mirrored panel and
        // the inner functions at its midpoint are its image's times the functions' parities.
        let mirror_terms = mirrored && far.is_some_and(|ff| ff.exp.centre.x == 0.0);
        let schur_runs = match (far, fixed) {
            (Some(ff), Some(f))
                if mirror_terms
                    && f.is_mirrored()
                    && laid_out_alike(&block.sources, nt, |t| targets[t])
                    && (0..nt).all(|k| ff.zcol[k].is_some() == ff.zcol[nt - 1 - k].is_some()) =>
            {
                Some(vec![(0, nb), (nb, nt)])
            }
            _ => None,
        };
        {
            let mut scratch = Scratch::default();
            let (mut s, mut gx, mut gz) = (vec![0.0; nb], vec![0.0; nb], vec![0.0; nb]);
            let mut fgx = vec![0.0; nt];
            let mut rows = vec![0.0; nf + nc];
            let mut trows = vec![0.0; nt];
            let mut gcol = vec![0.0; nf];
            // The rows of G kept apart ([`MovedRows`]) that are rows of the changing set: (row
            // kept apart, position in the moving list).
            let kept_moving: Vec<(usize, usize)> = match (&block.moved, fixed) {
                (Some(r), Some(f)) => {
                    let mut at = vec![usize::MAX; nf];
                    for (k, &i) in f.moving.iter().enumerate() {
                        at[i] = k;
                    }
                    r.idx
                        .iter()
                        .enumerate()
                        .filter(|&(_, &i)| at[i] != usize::MAX)
                        .map(|(p, &i)| (p, at[i]))
                        .collect()
                }
                _ => Vec::new(),
            };
            for (j, pj) in panels.iter().enumerate() {
                let image = (mirrored && nb - 1 - j < j).then_some(nb - 1 - j);
                if let (Some(jm), Some(ff)) = (image, far) {
                    let col_image = a_cc.col_as_slice(jm)[..nb + nt].to_vec();
                    let col = a_cc.col_as_slice_mut(j);
                    for i in 0..nb {
                        col[i] = col_image[nb - 1 - i];
                    }
                    for t in 0..nt {
                        col[nb + t] = col_image[nb + nt - 1 - t];
                    }
                    for i in 0..nb {
                        body_phi[(i, j)] = body_phi[(nb - 1 - i, jm)];
                    }
                    for t in 0..nt {
                        dz_direct[(t, j)] = dz_direct[(nt - 1 - t, jm)];
                    }
                    let moments_image = a_fc.col_as_slice(jm)[1..].to_vec();
                    // The image's length too, when the whole changing system is mirrored (its
                    // factors then commute with the mirror exactly).
                    let length = if schur_runs.is_some() {
                        a_fc[(0, jm)]
                    } else {
                        pj.length
                    };
                    let z = a_fc.col_as_slice_mut(j);
                    z[0] = length;
                    if mirror_terms {
                        for (a, m) in moments_image.iter().enumerate() {
                            z[1 + a] = Expansion::mirror_sign(a) * m;
                        }
                    } else {
                        ff.exp
                            .panel_moments(pj, &PanelQuadrature::new(pj), &mut z[1..]);
                    }
                    continue;
                }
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
                    &mut trows,
                    &mut fgx,
                    dz_direct.col_as_slice_mut(j),
                    &mut scratch,
                );
                match far {
                    Some(ff) => {
                        a_cc.col_as_slice_mut(j)[nb..].copy_from_slice(&trows);
                        let z = a_fc.col_as_slice_mut(j);
                        z[0] = pj.length;
                        ff.exp.panel_moments(pj, &qj, &mut z[1..]);
                    }
                    None => {
                        rows[..nf].copy_from_slice(&trows);
                        rows[nf] = pj.length;
                        scatter(&rows, a_cc.col_as_slice_mut(j), a_fc.col_as_slice_mut(j));
                    }
                }
            }
            for (m, y) in block.sources.iter().enumerate() {
                let (changing, jm) = place[nb + m];
                if !changing && far.is_some() {
                    continue;
                }
                // Of a mirror pair of changing sources, the second takes its rows on the body
                // from the first (mirrored), as the body panels' columns do: the changing system
                // then commutes with the mirror to round-off ([`MirroredLu`]), not only to the
                // geometry's asymmetry.
                let image = schur_runs
                    .as_ref()
                    .map(|_| 2 * nb + nt - 1 - jm)
                    .filter(|&ji| changing && ji < jm);
                if let Some(ji) = image {
                    for i in 0..nb {
                        gx[i] = a_cc[(nb - 1 - i, ji)];
                        gz[i] = body_phi[(nb - 1 - i, ji)];
                    }
                    let col = a_cc.col_as_slice_mut(jm);
                    col[..nb].copy_from_slice(&gx);
                    body_phi.col_as_slice_mut(jm).copy_from_slice(&gz);
                }
                let col = if changing {
                    a_cc.col_as_slice_mut(jm)
                } else {
                    a_cf.col_as_slice_mut(jm)
                };
                if image.is_none() {
                    let phi_col =
                        body_phi.col_as_slice_mut(if far.is_some() { jm } else { nb + m });
                    point_sources(*y, &bx, &bz, phi_col, &mut gx, &mut gz);
                    for (i, pi) in panels.iter().enumerate() {
                        col[i] = Vec2::new(gx[i], gz[i]).dot(&pi.n);
                    }
                }
                if changing {
                    match (far, fixed) {
                        (Some(ff), Some(f)) => {
                            // G's own column, then its rows kept apart.
                            let gm = block.g.col_as_slice(m);
                            for (k, &i) in f.moving.iter().enumerate() {
                                col[nb + k] = gm[i];
                            }
                            if let Some(r) = &block.moved {
                                for &(p, k) in &kept_moving {
                                    col[nb + k] = r.g[(p, m)];
                                }
                            }
                            if let Some(c) = ff.zcol[jm - nb] {
                                let ci = image.and_then(|ji| ff.zcol[ji - nb]);
                                let z_image = ci.map(|ci| a_fc.col_as_slice(nb + ci).to_vec());
                                let z = a_fc.col_as_slice_mut(nb + c);
                                z[0] = 1.0;
                                match z_image {
                                    Some(zi) => {
                                        for a in 0..terms {
                                            z[1 + a] = Expansion::mirror_sign(a) * zi[1 + a];
                                        }
                                    }
                                    None => ff.exp.add_inner(*y, 1.0, &mut z[1..]),
                                }
                            }
                        }
                        _ => {
                            block.g_column(m, &mut gcol);
                            rows[..nf].copy_from_slice(&gcol);
                            rows[nf] = 1.0;
                            scatter(&rows, a_cc.col_as_slice_mut(jm), a_fc.col_as_slice_mut(jm));
                        }
                    }
                } else if let Some(f) = fixed {
                    block.g_column(m, &mut gcol);
                    for (k, &i) in f.moving.iter().enumerate() {
                        col[nb + k] = gcol[i];
                    }
                }
            }
        }
        if nc == 1 {
            // The column of C: one on the free-surface rows.
            match (far, fixed) {
                (Some(_), _) => {}
                (None, Some(f)) => a_cf.col_as_slice_mut(f.fixed.len())[nb..].fill(1.0),
                (None, None) => a_cc.col_as_slice_mut(n - 1)[nb..n - 1].fill(1.0),
            }
        }
        // The inner functions at the body midpoints (values and normal derivatives) and at the
        // nodes that follow the waterline (values).
        let inner = match (far, fixed) {
            (Some(ff), Some(f)) => {
                let t = Expansion::TERMS;
                let mut nr = Mat::<Real>::zeros(nb + ff.expanded.len(), t);
                let mut nphi = Mat::<Real>::zeros(nb, t);
                let (mut ph, mut px, mut pz) = (vec![0.0; t], vec![0.0; t], vec![0.0; t]);
                for (i, p) in panels.iter().enumerate() {
                    let im = nb - 1 - i;
                    if mirror_terms && im < i {
                        for a in 0..t {
                            let e = Expansion::mirror_sign(a);
                            nr[(i, a)] = e * nr[(im, a)];
                            nphi[(i, a)] = e * nphi[(im, a)];
                        }
                        continue;
                    }
                    ff.exp.inner_at(p.mid, &mut ph, &mut px, &mut pz);
                    for a in 0..t {
                        nr[(i, a)] = p.n.x * px[a] + p.n.y * pz[a];
                        nphi[(i, a)] = ph[a];
                    }
                }
                let ne = ff.expanded.len();
                for (e, &k) in ff.expanded.iter().enumerate() {
                    if schur_runs.is_some() && ne - 1 - e < e {
                        for a in 0..t {
                            nr[(nb + e, a)] = Expansion::mirror_sign(a) * nr[(nb + ne - 1 - e, a)];
                        }
                        continue;
                    }
                    ff.exp
                        .inner_at(block.nodes[f.moving[k]], &mut ph, &mut px, &mut pz);
                    for a in 0..t {
                        nr[(nb + e, a)] = ph[a];
                    }
                }
                Some((nr, nphi))
            }
            _ => None,
        };
        let finite =
            |a: &Mat<Real>| (0..a.ncols()).all(|j| crate::math::all_finite(a.col_as_slice(j)));
        if !(finite(&a_cc) && finite(&a_cf) && finite(&a_fc)) {
            return Err(Error::numerical(
                "an influence coefficient is not finite: a free-surface node or source touches the body",
            ));
        }
        let dz_body = match (far, fixed) {
            (Some(_), Some(f)) => {
                let moments = Operator::new(
                    a_fc.get(1.., 0..nb).to_owned(),
                    schur_runs
                        .is_some()
                        .then(|| (Mirror::of_terms(0), Mirror::of_runs(vec![(0, nb)]))),
                );
                DzBody::Split {
                    fixed: f.clone(),
                    direct: dz_direct,
                    moments,
                }
            }
            _ => DzBody::Dense(dz_direct),
        };
        let ne_rows = far.map_or(0, |ff| ff.expanded.len());
        let (a_cf, body_phi) = match (inner, fixed) {
            (Some((nr, nphi)), Some(f)) => (
                Cf::Expanded(
                    nr.clone(),
                    Operator::new(
                        nr,
                        schur_runs.as_ref().map(|_| {
                            (
                                Mirror::of_runs(vec![(0, nb), (nb, ne_rows)]),
                                Mirror::of_terms(0),
                            )
                        }),
                    ),
                ),
                BodyPhi::Split {
                    fixed: f.clone(),
                    // With the changing system mirrored, its columns of the mirror images are
                    // their images' (mirrored): half the entries for the products of the solves.
                    direct: Operator::new(
                        body_phi,
                        schur_runs.as_ref().map(|runs| {
                            (
                                Mirror::of_runs(vec![(0, nb)]),
                                Mirror::of_runs(runs.clone()),
                            )
                        }),
                    ),
                    inner: Operator::new(
                        nphi,
                        schur_runs
                            .is_some()
                            .then(|| (Mirror::of_runs(vec![(0, nb)]), Mirror::of_terms(0))),
                    ),
                },
            ),
            _ => (Cf::Dense(a_cf), BodyPhi::Dense(body_phi)),
        };
        let blocks = match fixed {
            Some(f) => Blocks::Partitioned {
                fixed: f.clone(),
                a_cc,
                a_cf,
                a_fc: if far.is_some() {
                    Fc::Expanded(a_fc)
                } else {
                    Fc::Dense(a_fc)
                },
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
            mirrored,
            schur_runs,
        })
    }

    /// `dz_body` times the body strengths `sigma` (nb x k), into `out` (nf x k).
    fn dz_body_times(&self, sigma: MatRef<'_, Real>, mut out: MatMut<'_, Real>) {
        match &self.dz_body {
            DzBody::Dense(d) => {
                product_into(out, Accum::Replace, d.as_ref(), sigma, 1.0);
            }
            DzBody::Split {
                fixed,
                direct,
                moments,
            } => {
                let far = fixed
                    .far
                    .as_ref()
                    .expect("a split operator has a far field");
                let k = sigma.ncols();
                let d = product(direct.as_ref(), sigma);
                let mom = moments.times(sigma);
                let f = far.psi_z_op.times(mom.as_ref());
                for c in 0..k {
                    for (r, &i) in fixed.moving.iter().enumerate() {
                        out[(i, c)] = d[(r, c)];
                    }
                    for (r, &i) in fixed.fixed.iter().enumerate() {
                        out[(i, c)] = f[(r, c)];
                    }
                }
            }
        }
    }

    /// True when the Schur complement was factorised by its even and odd blocks (a
    /// mirror-symmetric geometry assembled from its images, [`Assembly::mirrored`]).
    pub fn schur_is_mirrored(&self) -> bool {
        matches!(
            self.factors,
            Factors::Schur {
                schur: SchurLu::Mirrored(_),
                ..
            }
        )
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
        Ok(self.solve_columns(neumann, dirichlet, neumann.len())?.0)
    }

    /// As [`Bvp::solve`], each solution [`Deferred`]: its fixed free-surface strengths are
    /// completed later, for a linear combination of such solutions at once, by
    /// [`Bvp::complete`].
    pub fn solve_deferred(
        &self,
        neumann: &[&[Real]],
        dirichlet: &[Option<&[Real]>],
    ) -> Result<Vec<Deferred>> {
        Ok(self.solve_columns(neumann, dirichlet, 0)?.1)
    }

    /// As [`Bvp::solve`], the first `complete` problems solved completely and the others
    /// [`Deferred`].
    pub fn solve_partly_deferred(
        &self,
        neumann: &[&[Real]],
        dirichlet: &[Option<&[Real]>],
        complete: usize,
    ) -> Result<(Vec<Solution>, Vec<Deferred>)> {
        self.solve_columns(neumann, dirichlet, complete.min(neumann.len()))
    }

    /// Whether the fixed strengths of a solution can wait: with the far field, the potential
    /// on the body and C do not need them.
    fn defers(&self) -> bool {
        matches!(
            (&self.factors, &self.body_phi),
            (
                Factors::Schur {
                    w: Coupling::Expanded { .. },
                    ..
                },
                BodyPhi::Split { .. }
            )
        )
    }

    /// The solves: the columns from `complete` on are left [`Deferred`] where the system
    /// allows.
    fn solve_columns(
        &self,
        neumann: &[&[Real]],
        dirichlet: &[Option<&[Real]>],
        complete: usize,
    ) -> Result<(Vec<Solution>, Vec<Deferred>)> {
        let ncol = neumann.len();
        let defers = self.defers();
        let ready = if defers { complete } else { ncol };
        let (nb, nf) = (self.nb, self.nf);
        let n = nb + nf + self.nc;
        // The strengths and C in the order of the unknowns (sigma, q, C).
        let mut x = Mat::<Real>::zeros(n, ncol);
        let mut far_v: Option<Mat<Real>> = None;
        let mut coeffs: Vec<Vec<Real>> = Vec::new();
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
                p,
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
                let mut v = None;
                if dirichlet.iter().any(Option::is_some) {
                    fixed.solve_in_place(y.as_mut());
                    v = a_cf.sub_times(fixed, nb, y.as_ref(), rc.as_mut());
                }
                schur.solve_in_place(rc.as_mut());
                // Psi_s^T q_f = Psi_s^T y - P x_c, for the fixed sources' potential on the body.
                if let Some(p) = p {
                    let mut f = v.unwrap_or_else(|| Mat::<Real>::zeros(Expansion::TERMS, ncol));
                    // The deferred columns keep Psi_s^T y for their potential on the body.
                    coeffs = (ready..ncol).map(|c| f.col_as_slice(c).to_vec()).collect();
                    if ready > 0 {
                        p.times_into(
                            rc.get(.., 0..ready),
                            f.as_mut().get_mut(.., 0..ready),
                            Accum::Add,
                            -1.0,
                        );
                    }
                    far_v = Some(f);
                }
                // C from the row of C of W for every column when any may wait, so that a
                // deferred solution completed is the solution.
                let c_of = |y: &Mat<Real>, c: usize| match w {
                    Coupling::Expanded { c_row, .. } if defers => Some(
                        y[(fx.len(), c)]
                            - c_row
                                .iter()
                                .zip(rc.col_as_slice(c))
                                .map(|(a, x)| a * x)
                                .sum::<Real>(),
                    ),
                    _ => None,
                };
                let constants: Vec<Option<Real>> = (0..ncol).map(|c| c_of(&y, c)).collect();
                if ready > 0 {
                    w.sub_times(
                        fixed,
                        nb,
                        rc.get(.., 0..ready),
                        y.as_mut().get_mut(.., 0..ready),
                    );
                }
                for (c, v) in constants.iter().enumerate() {
                    if let Some(v) = v {
                        y[(fx.len(), c)] = *v;
                    }
                }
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
        let phi = self.body_potential(
            x.get(.., 0..ready),
            far_v.as_ref().map(|f| f.get(.., 0..ready)),
        );
        let mut out = Vec::with_capacity(ready);
        let mut later = Vec::with_capacity(ncol - ready);
        for c in 0..ncol {
            let constant = if self.nc == 1 { x[(n - 1, c)] } else { 0.0 };
            let body: Vec<Real> = if c < ready {
                (0..nb).map(|i| phi[(i, c)] + constant).collect()
            } else {
                Vec::new()
            };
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
            if c < complete {
                out.push(Solution {
                    body,
                    sigma,
                    sources,
                    constant,
                });
            } else {
                let part = if c < ready {
                    Part::Complete(body)
                } else {
                    Part::Pending(std::mem::take(&mut coeffs[c - ready]))
                };
                later.push(Deferred {
                    sigma,
                    sources,
                    constant,
                    part,
                });
            }
        }
        Ok((out, later))
    }

    /// phi on the body, without C, of the solutions with the strengths `x` (in the order of the
    /// unknowns, one column each) and, with the far field, the fixed sources' coefficients of
    /// the expansion `f = Psi_s^T q_f` (terms x columns).
    fn body_potential(&self, x: MatRef<'_, Real>, f: Option<MatRef<'_, Real>>) -> Mat<Real> {
        let (nb, nf, k) = (self.nb, self.nf, x.ncols());
        let mut phi = Mat::<Real>::zeros(nb, k);
        if k == 0 {
            return phi;
        }
        match &self.body_phi {
            BodyPhi::Dense(d) => product_into(
                phi.as_mut(),
                Accum::Replace,
                d.as_ref(),
                x.get(0..nb + nf, ..),
                1.0,
            ),
            BodyPhi::Split { fixed, .. } => {
                let mv = &fixed.moving;
                let sc = Mat::<Real>::from_fn(nb + mv.len(), k, |i, c| {
                    if i < nb {
                        x[(i, c)]
                    } else {
                        x[(nb + mv[i - nb], c)]
                    }
                });
                let v = f.expect("the far field's solve gives the fixed sources' coefficients");
                self.split_potential(sc.as_ref(), v, phi.as_mut());
            }
        }
        phi
    }

    /// phi on the body, without C, from the changing strengths `sc` (body panels, then the
    /// moving nodes) and the fixed sources' coefficients of the expansion `f`, into `phi`
    /// ([`BodyPhi::Split`]).
    fn split_potential(
        &self,
        sc: MatRef<'_, Real>,
        f: MatRef<'_, Real>,
        mut phi: MatMut<'_, Real>,
    ) {
        let BodyPhi::Split { direct, inner, .. } = &self.body_phi else {
            unreachable!("the potential from the expansion needs its split operator");
        };
        direct.times_into(sc, phi.as_mut(), Accum::Replace, 1.0);
        inner.times_into(f, phi, Accum::Add, 1.0);
    }

    /// The changing strengths `x_c` (body panels, then the moving nodes) of deferred solutions.
    fn changing_strengths(&self, fixed: &FixedPart, ds: &[&Deferred]) -> Mat<Real> {
        let (nb, mv) = (self.nb, &fixed.moving);
        Mat::<Real>::from_fn(nb + mv.len(), ds.len(), |i, c| {
            if i < nb {
                ds[c].sigma[i]
            } else {
                ds[c].sources[mv[i - nb]]
            }
        })
    }

    /// The potential at the body panel midpoints of deferred solutions (of this system, or
    /// linear combinations of them), in one product per operator: the arithmetic of
    /// [`Bvp::solve`] for as many problems.
    pub fn body_of(&self, ds: &[&Deferred]) -> Vec<Vec<Real>> {
        let nb = self.nb;
        let pending: Vec<&Vec<Real>> = ds
            .iter()
            .filter_map(|d| match &d.part {
                Part::Pending(f) => Some(f),
                Part::Complete(_) => None,
            })
            .collect();
        if pending.len() < ds.len() {
            // A system that does not defer keeps the potential of its solutions.
            return ds
                .iter()
                .map(|d| match &d.part {
                    Part::Complete(b) => b.clone(),
                    Part::Pending(_) => unreachable!("deferred solutions of one system"),
                })
                .collect();
        }
        let Factors::Schur {
            fixed, p: Some(p), ..
        } = &self.factors
        else {
            unreachable!("only a system with the far field defers");
        };
        let xc = self.changing_strengths(fixed, ds);
        let mut f = Mat::<Real>::from_fn(Expansion::TERMS, ds.len(), |a, c| pending[c][a]);
        p.times_into(xc.as_ref(), f.as_mut(), Accum::Add, -1.0);
        let mut phi = Mat::<Real>::zeros(nb, ds.len());
        self.split_potential(xc.as_ref(), f.as_ref(), phi.as_mut());
        (0..ds.len())
            .map(|c| (0..nb).map(|i| phi[(i, c)] + ds[c].constant).collect())
            .collect()
    }

    /// The free-surface strengths of a deferred solution (of this system, or a linear
    /// combination of them): its fixed strengths `y - W x_c` from the changing strengths `x_c`,
    /// with the arithmetic of [`Bvp::solve`] for one problem.
    pub fn completed_sources(&self, d: &Deferred) -> Vec<Real> {
        let mut sources = d.sources.clone();
        if !d.pending() {
            return sources;
        }
        let Factors::Schur { fixed, w, .. } = &self.factors else {
            unreachable!("only a partitioned system defers");
        };
        let xc = self.changing_strengths(fixed, &[d]);
        let fx = &fixed.fixed;
        let mut y = Mat::<Real>::from_fn(fx.len() + 1, 1, |k, _| {
            fx.get(k).map_or(0.0, |&i| sources[i])
        });
        w.sub_times(fixed, self.nb, xc.as_ref(), y.as_mut());
        for (k, &i) in fixed.fixed.iter().enumerate() {
            sources[i] = y[(k, 0)];
        }
        sources
    }

    /// The solution of a deferred one: [`Bvp::body_of`] and [`Bvp::completed_sources`].
    pub fn complete(&self, d: &Deferred) -> Solution {
        Solution {
            body: self.body_of(&[d]).pop().expect("one potential"),
            sigma: d.sigma.clone(),
            sources: self.completed_sources(d),
            constant: d.constant,
        }
    }

    /// dphi/dz at the free-surface nodes of several solutions, in one product per block.
    pub fn dz_free_surface_many(
        &self,
        sols: &[&Solution],
        block: &FreeSurfaceBlock,
    ) -> Vec<Vec<Real>> {
        let strengths: Vec<(&[Real], &[Real])> = sols
            .iter()
            .map(|s| (&s.sigma[..], &s.sources[..]))
            .collect();
        self.dz_free_surface_of(&strengths, block)
    }

    /// dphi/dz at the free-surface nodes of the strengths (sigma, q) of several solutions, in
    /// one product per block.
    pub fn dz_free_surface_of(
        &self,
        strengths: &[(&[Real], &[Real])],
        block: &FreeSurfaceBlock,
    ) -> Vec<Vec<Real>> {
        let k = strengths.len();
        let (nb, nf) = (self.nb, self.nf);
        let sigma = Mat::<Real>::from_fn(nb, k, |i, c| strengths[c].0[i]);
        let q = Mat::<Real>::from_fn(nf, k, |i, c| strengths[c].1[i]);
        let mut out = Mat::<Real>::zeros(nf, k);
        if nf > 0 {
            self.dz_body_times(sigma.as_ref(), out.as_mut());
            block.add_gz_times(q.as_ref(), out.as_mut());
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
        self.dz_body_times(
            sigma,
            MatMut::from_column_major_slice_mut(&mut out, self.nf, 1),
        );
        block.add_gz_times(q, MatMut::from_column_major_slice_mut(&mut out, self.nf, 1));
        out
    }
}

/// `s -= A_cf F^-1 A_fc` with both in their expanded forms ([`FarField`]): the rows of the body
/// panels and the moving nodes are `N (Psi_s^T F^-1 A_fc)` (plus the row of C of F^-1 A_fc for
/// the nodes), with `Psi_s^T F^-1 A_fc = [K Z | K_still]`; the still nodes' rows are
/// `[(A_still F^-1 Y) Z | A_still W_still]`. Every product is with the small factors. Returns
/// `P = Psi_s^T F^-1 A_fc` (terms x changing), which gives the fixed sources' potential on the
/// body in the solves. `wc` is the row of C of F^-1 A_fc. With `mirrored`, only the rows that a
/// [`MirroredLu`] of the changing set reads (the first halves of the body panels and of the
/// changing nodes) are formed.
fn schur_of_expanded(
    fixed: &FixedPart,
    nb: usize,
    n: &Mat<Real>,
    z: &Mat<Real>,
    wc: &[Real],
    s: &mut Mat<Real>,
    mirrored: bool,
) -> Mat<Real> {
    let far = fixed.far_field();
    let moving = fixed.moving.len();
    let (rows_b, rows_m) = if mirrored {
        (nb.div_ceil(2), moving.div_ceil(2))
    } else {
        (nb, moving)
    };
    // The expanded nodes in those rows (a prefix: the list ascends).
    let rows_e = far.expanded.iter().take_while(|&&r| r < rows_m).count();
    let kz = product(far.k.as_ref(), z.as_ref());
    let p = far.changing_columns(nb, moving, kz.as_ref(), far.k_still.as_ref());
    let np_b = product(n.get(0..rows_b, ..), p.as_ref());
    let np_e = product(n.get(nb..nb + rows_e, ..), p.as_ref());
    let axz = product(far.ax.as_ref(), z.as_ref());
    let still_rows = far.changing_columns(nb, moving, axz.as_ref(), far.aw.as_ref());
    for j in 0..s.ncols() {
        let col = s.col_as_slice_mut(j);
        for (c, v) in col[..rows_b].iter_mut().zip(np_b.col_as_slice(j)) {
            *c -= v;
        }
        for (&r, v) in far.expanded.iter().zip(np_e.col_as_slice(j)) {
            col[nb + r] -= v + wc[j];
        }
        for (r, &i) in far.still.iter().enumerate() {
            if i < rows_m {
                col[nb + i] -= still_rows[(r, j)];
            }
        }
    }
    p
}

/// `a b`, on the calling thread.
fn product(a: MatRef<'_, Real>, b: MatRef<'_, Real>) -> Mat<Real> {
    let mut o = Mat::<Real>::zeros(a.nrows(), b.ncols());
    product_into(o.as_mut(), Accum::Replace, a, b, 1.0);
    o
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

    fn solve_in_place(&self, mut rhs: MatMut<'_, Real>) {
        let n = self.factors.nrows();
        if rhs.ncols() == 1 {
            // One column: the substitutions as column axpys, faster than faer's blocked
            // triangular solves for one right-hand side at these orders.
            let x = column(rhs.as_mut(), 0);
            let b: Vec<Real> = self.perm.iter().map(|&p| x[p]).collect();
            x.copy_from_slice(&b);
            for j in 0..n {
                let (v, col) = (x[j], &self.factors.col_as_slice(j)[j + 1..]);
                for (xi, l) in x[j + 1..].iter_mut().zip(col) {
                    *xi -= l * v;
                }
            }
            for j in (0..n).rev() {
                let col = self.factors.col_as_slice(j);
                x[j] /= col[j];
                let v = x[j];
                for (xi, u) in x[..j].iter_mut().zip(&col[..j]) {
                    *xi -= u * v;
                }
            }
            return;
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A matrix that commutes with mirrors of runs and of signed fixed indices (the expansion's
    /// functions) multiplies by its blocks as it does whole.
    #[test]
    fn mirrored_blocks_multiply_as_the_whole_matrix() {
        let rows = Mirror::new(vec![(0, 5), (5, 2)], vec![(7, false), (8, true), (9, true)]);
        let cols = Mirror::new(vec![(0, 4), (4, 3)], vec![(7, true), (8, false)]);
        // The image of each index and its sign.
        let map = |m: &Mirror, n: usize| -> Vec<(usize, Real)> {
            let mut v = vec![(0, 1.0); n];
            for &(s, l) in &m.runs {
                for i in s..s + l {
                    v[i] = (2 * s + l - 1 - i, 1.0);
                }
            }
            for (list, sign) in m.by_sign.iter().zip([1.0, -1.0]) {
                for &i in list {
                    v[i] = (i, sign);
                }
            }
            v
        };
        let (mr, mc) = (map(&rows, 10), map(&cols, 9));
        let a0 = Mat::<Real>::from_fn(10, 9, |i, k| {
            (0.3 * i as Real + 0.7 * k as Real + 0.1).sin()
        });
        let a = Mat::<Real>::from_fn(10, 9, |i, k| {
            let ((ii, si), (kk, sk)) = (mr[i], mc[k]);
            a0[(i, k)] + si * sk * a0[(ii, kk)]
        });
        let x = Mat::<Real>::from_fn(9, 2, |k, c| (1.0 + k as Real * (c + 2) as Real).cos());
        let whole = &a * &x;
        let mut split = Mat::<Real>::zeros(10, 2);
        MirroredBlocks::new(a.as_ref(), rows, cols).times_into(
            x.as_ref(),
            split.as_mut(),
            Accum::Replace,
            1.0,
        );
        for c in 0..2 {
            for i in 0..10 {
                assert!((split[(i, c)] - whole[(i, c)]).abs() < 1e-13, "({i}, {c})");
            }
        }
    }

    /// The even and odd blocks solve a matrix that commutes with a mirror of runs (odd and even
    /// lengths, a run of one) as its whole LU does.
    #[test]
    fn mirrored_lu_solves_as_the_whole_lu() {
        let runs = vec![(0, 7), (7, 4), (11, 1), (12, 5)];
        let n = 17;
        let image: Vec<usize> = runs.iter().flat_map(|&(s, l)| (s..s + l).rev()).collect();
        let a0 = Mat::<Real>::from_fn(n, n, |i, k| {
            (0.3 * i as Real + 0.7 * k as Real).sin() + if i == k { 4.0 } else { 0.0 }
        });
        let a = Mat::<Real>::from_fn(n, n, |i, k| a0[(i, k)] + a0[(image[i], image[k])]);
        let r = Mat::<Real>::from_fn(n, 3, |i, c| (1.0 + i as Real * (c + 1) as Real).cos());
        let (mut x, mut y) = (r.clone(), r.clone());
        MirroredLu::new(a.as_ref(), Mirror::of_runs(runs)).solve_in_place(x.as_mut());
        Lu::new(a.clone()).solve_in_place(y.as_mut());
        let ax = &a * &x;
        for c in 0..3 {
            for i in 0..n {
                assert!((x[(i, c)] - y[(i, c)]).abs() < 1e-13, "x[{i}, {c}]");
                assert!(
                    (ax[(i, c)] - r[(i, c)]).abs() < 1e-13,
                    "residual at {i}, {c}"
                );
            }
        }
    }
}
