//! The Rankine Green function G = ln r / (2 pi) and its integrals over body panels.
//!
//! For a panel P and a target point x:
//! - `S(x) = int_P G(x, q) ds_q` (single layer, constant strength),
//! - `D(x) = int_P dG/dn_q(x, q) ds_q` (double layer; n_q the panel normal into the body),
//!
//! and their gradients with respect to x. Straight panels use closed forms; arcs use
//! Gauss-Legendre quadrature on the exact arc, split adaptively near the target, with the
//! logarithmic singularity subtracted analytically when the target is the panel's own midpoint.

use crate::geometry::{Panel, PanelShape};
use crate::math::{Real, Vec2, cross, gauss_legendre};
use faer::traits::pulp::{Arch, Simd, WithSimd};
use std::f64::consts::PI;
use std::sync::OnceLock;

const INV_2PI: Real = 1.0 / (2.0 * PI);

/// Influence of one panel at one target.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Influence {
    /// Single-layer integral S.
    pub s: Real,
    /// Double-layer integral D (principal value 0 on the panel's own midpoint of a straight
    /// panel; the free term 1/2 is not included).
    pub d: Real,
}

/// Gradients of the influence with respect to the target.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InfluenceGradient {
    /// grad S.
    pub s: Vec2,
    /// grad D.
    pub d: Vec2,
}

/// The natural logarithm by the fdlibm algorithm (reduction to [sqrt(2)/2, sqrt(2)), a
/// degree-14 odd polynomial in f / (2 + f); error below one unit in the last place), written
/// without branches or calls so that loops over many arguments vectorise. Used for every
/// ln r^2 of the influence coefficients. Zero, negative, subnormal, infinite and NaN arguments
/// give NaN (a distance of zero then shows as a non-finite coefficient, as with `f64::ln`).
#[inline(always)]
pub fn fast_ln(x: Real) -> Real {
    // The fdlibm constants, by their bit patterns.
    const LN2_HI: Real = Real::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: Real = Real::from_bits(0x3dea_39ef_3579_3c76);
    const LG1: Real = Real::from_bits(0x3fe5_5555_5555_5593);
    const LG2: Real = Real::from_bits(0x3fd9_9999_9997_fa04);
    const LG3: Real = Real::from_bits(0x3fd2_4924_9422_9359);
    const LG4: Real = Real::from_bits(0x3fcc_71c5_1d8e_78af);
    const LG5: Real = Real::from_bits(0x3fc7_4664_96cb_03de);
    const LG6: Real = Real::from_bits(0x3fc3_9a09_d078_c69f);
    const LG7: Real = Real::from_bits(0x3fc2_f112_df3e_5244);
    let u = x.to_bits();
    let hx = (u >> 32) + (0x3ff0_0000 - 0x3fe6_a09e);
    // k = (hx >> 20) - 1023 as a double, exactly, without an integer conversion.
    let dk =
        Real::from_bits(0x4330_0000_0000_0000 | (hx >> 20)) - (4_503_599_627_370_496.0 + 1023.0);
    let m = Real::from_bits((((hx & 0x000f_ffff) + 0x3fe6_a09e) << 32) | (u & 0xffff_ffff));
    let f = m - 1.0;
    let hfsq = 0.5 * f * f;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (LG2 + w * (LG4 + w * LG6));
    let t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)));
    let r = t2 + t1;
    let v = s * (hfsq + r) + dk * LN2_LO - hfsq + f + dk * LN2_HI;
    if (Real::MIN_POSITIVE..=Real::MAX).contains(&x) {
        v
    } else {
        Real::NAN
    }
}

/// G and grad_x G of a point source at `y`.
#[inline]
pub fn point_source(x: Vec2, y: Vec2) -> (Real, Vec2) {
    let r = x - y;
    let r2 = r.norm_squared();
    (0.5 * INV_2PI * fast_ln(r2), r * (INV_2PI / r2))
}

/// [`point_source`] at the targets `(tx[i], tz[i])`, written to `g`, `gx`, `gz` (the same
/// values, in a loop compiled for the widest SIMD instruction set of the machine; no
/// reassociation and no fused multiply-add, so the values do not depend on it).
pub fn point_sources(
    y: Vec2,
    tx: &[Real],
    tz: &[Real],
    g: &mut [Real],
    gx: &mut [Real],
    gz: &mut [Real],
) {
    struct Op<'a> {
        y: Vec2,
        tx: &'a [Real],
        tz: &'a [Real],
        g: &'a mut [Real],
        gx: &'a mut [Real],
        gz: &'a mut [Real],
    }
    impl WithSimd for Op<'_> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: Simd>(self, _: S) {
            let n = self.tx.len();
            let (tx, tz) = (self.tx, &self.tz[..n]);
            let (g, gx, gz) = (&mut self.g[..n], &mut self.gx[..n], &mut self.gz[..n]);
            let y = self.y;
            for i in 0..n {
                let rx = tx[i] - y.x;
                let rz = tz[i] - y.y;
                let r2 = rx * rx + rz * rz;
                g[i] = 0.5 * INV_2PI * fast_ln(r2);
                let c = INV_2PI / r2;
                gx[i] = rx * c;
                gz[i] = rz * c;
            }
        }
    }
    Arch::new().dispatch(Op {
        y,
        tx,
        tz,
        g,
        gx,
        gz,
    });
}

/// Adds the single-layer kernel of the points `pts` (position, weight) at the targets
/// `(bx[t], bz[t])` to `bs`, `bgx`, `bgz`, point after point (the order of [`single_layer`]).
fn rule_sums(
    pts: &[(Vec2, Real)],
    bx: &[Real],
    bz: &[Real],
    bs: &mut [Real],
    bgx: &mut [Real],
    bgz: &mut [Real],
) {
    struct Op<'a> {
        pts: &'a [(Vec2, Real)],
        bx: &'a [Real],
        bz: &'a [Real],
        bs: &'a mut [Real],
        bgx: &'a mut [Real],
        bgz: &'a mut [Real],
    }
    impl WithSimd for Op<'_> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: Simd>(self, _: S) {
            let m = self.bx.len();
            let (bx, bz) = (self.bx, &self.bz[..m]);
            let (bs, bgx, bgz) = (&mut self.bs[..m], &mut self.bgx[..m], &mut self.bgz[..m]);
            for &(q, wt) in self.pts {
                let c0 = 0.5 * INV_2PI;
                let c1 = INV_2PI * wt;
                for t in 0..m {
                    let dx = q.x - bx[t];
                    let dz = q.y - bz[t];
                    let r2 = dx * dx + dz * dz;
                    bs[t] += c0 * fast_ln(r2) * wt;
                    let c = c1 / r2;
                    bgx[t] += -dx * c;
                    bgz[t] += -dz * c;
                }
            }
        }
    }
    Arch::new().dispatch(Op {
        pts,
        bx,
        bz,
        bs,
        bgx,
        bgz,
    });
}

struct Rule {
    x: Vec<Real>,
    w: Vec<Real>,
}

/// The Gauss-Legendre rule of `n` points on [0, 1] (n = 3, 4, 8 or 16), computed once.
fn rule(n: usize) -> &'static Rule {
    static RULES: [OnceLock<Rule>; 4] = [const { OnceLock::new() }; 4];
    let slot = match n {
        3 => 0,
        4 => 1,
        8 => 2,
        _ => 3,
    };
    RULES[slot].get_or_init(|| {
        let (x, w) = gauss_legendre([3, 4, 8, 16][slot]);
        Rule { x, w }
    })
}

/// Closed-form integrals over the straight segment a-b (normal `n` = e_x x t).
fn straight(x: Vec2, a: Vec2, b: Vec2, self_panel: bool) -> Influence {
    let l = (b - a).norm();
    let t = (b - a) / l;
    let n = Vec2::new(-t.y, t.x);
    let u = (x - a).dot(&t);
    let v = (x - a).dot(&n);
    let f = |w: Real| {
        let r2 = w * w + v * v;
        let lg = if r2 > 0.0 { 0.5 * r2.ln() } else { 0.0 };
        let at = if v != 0.0 { v * (w / v).atan() } else { 0.0 };
        w * lg - w + at
    };
    let s = INV_2PI * (f(u) - f(u - l));
    let d = if self_panel {
        0.0
    } else {
        let alpha = cross(a - x, b - x).atan2((a - x).dot(&(b - x)));
        -INV_2PI * alpha
    };
    Influence { s, d }
}

fn straight_gradient(x: Vec2, a: Vec2, b: Vec2) -> InfluenceGradient {
    let l = (b - a).norm();
    let t = (b - a) / l;
    let n = Vec2::new(-t.y, t.x);
    let da = a - x;
    let db = b - x;
    let alpha = cross(da, db).atan2(da.dot(&db));
    let gs = (t * (da.norm().ln() - db.norm().ln()) + n * alpha) * INV_2PI;
    let grad_theta = |d: Vec2| Vec2::new(d.y, -d.x) / d.norm_squared();
    let galpha = grad_theta(db) - grad_theta(da);
    InfluenceGradient {
        s: gs,
        d: -galpha * INV_2PI,
    }
}

/// Sine and cosine of a small angle `d` (the offset of a quadrature node from the middle of its
/// arc piece): Taylor series below 0.25 rad (their next terms are below 1e-21 there), `sin_cos`
/// beyond. With [`turn`] a node's direction costs a few multiplications instead of a `sin_cos`.
#[inline]
fn small_sin_cos(d: Real) -> (Real, Real) {
    if d.abs() < SMALL_ANGLE {
        taylor_sin_cos(d)
    } else {
        d.sin_cos()
    }
}

/// Below this angle [`small_sin_cos`] takes its Taylor series.
const SMALL_ANGLE: Real = 0.25;

/// The Taylor series of [`small_sin_cos`].
#[inline(always)]
fn taylor_sin_cos(d: Real) -> (Real, Real) {
    let d2 = d * d;
    let s = d
        * (1.0
            - d2 / 6.0
                * (1.0
                    - d2 / 20.0
                        * (1.0
                            - d2 / 42.0
                                * (1.0 - d2 / 72.0 * (1.0 - d2 / 110.0 * (1.0 - d2 / 156.0))))));
    let c = 1.0
        - d2 / 2.0
            * (1.0
                - d2 / 12.0
                    * (1.0
                        - d2 / 30.0
                            * (1.0
                                - d2 / 56.0
                                    * (1.0
                                        - d2 / 90.0 * (1.0 - d2 / 132.0 * (1.0 - d2 / 182.0))))));
    (s, c)
}

/// The unit vector `e` turned by the angle `d`.
#[inline]
fn turn(e: Vec2, d: Real) -> Vec2 {
    let (s, c) = small_sin_cos(d);
    Vec2::new(e.x * c - e.y * s, e.x * s + e.y * c)
}

/// The unit vector at angle `phi`.
#[inline]
fn unit(phi: Real) -> Vec2 {
    let (s, c) = phi.sin_cos();
    Vec2::new(c, s)
}

/// The pieces of the adaptive rule over the arc phi in [p0, p1] (centre `c`, radius `r`) for
/// the target `x`, in order: halved until `x` is beyond 1.6 lengths of a piece (or after 40
/// halvings). `piece(em, span, len, g)` gets each piece's middle direction, angle, length and
/// Gauss rule.
#[allow(clippy::too_many_arguments)]
fn arc_pieces<P>(x: Vec2, c: Vec2, r: Real, p0: Real, p1: Real, depth: u32, piece: &mut P)
where
    P: FnMut(Vec2, Real, Real, &'static Rule),
{
    let pm = 0.5 * (p0 + p1);
    let em = unit(pm);
    let qm = c + em * r;
    let len = r * (p1 - p0);
    let dist = (x - qm).norm();
    if dist > 1.6 * len || depth >= 40 {
        // The kernels are analytic off the arc; an n-point rule errs like rho^(-2n) with rho
        // about 4 dist / len, so fewer points serve far targets at the same 1e-11 accuracy.
        piece(em, p1 - p0, len, rule([3, 4, 8][far_rule(dist, len)]));
    } else {
        arc_pieces(x, c, r, p0, pm, depth + 1, piece);
        arc_pieces(x, c, r, pm, p1, depth + 1, piece);
    }
}

/// Adaptive Gauss quadrature over the arc phi in [p0, p1] of f(q, n_q) ds.
#[allow(clippy::too_many_arguments)]
fn arc_adaptive<T, F>(x: Vec2, c: Vec2, r: Real, p0: Real, p1: Real, depth: u32, f: &F, acc: &mut T)
where
    T: std::ops::AddAssign,
    F: Fn(Vec2, Vec2, Real) -> T,
{
    arc_pieces(x, c, r, p0, p1, depth, &mut |em, span, len, g| {
        for (&gx, &gw) in g.x.iter().zip(&g.w) {
            let e = turn(em, span * (gx - 0.5));
            *acc += f(c + e * r, -e, gw * len);
        }
    });
}

/// The points of [`arc_adaptive`]'s rule, in its order: each as the direction `(ex, ey)` of its
/// piece's middle, its angle `d` from it and its weight `w ds`, appended to `leaves`.
#[allow(clippy::too_many_arguments)]
fn arc_leaves(x: Vec2, c: Vec2, r: Real, p0: Real, p1: Real, depth: u32, leaves: &mut Leaves) {
    arc_pieces(x, c, r, p0, p1, depth, &mut |em, span, len, g| {
        for (&gx, &gw) in g.x.iter().zip(&g.w) {
            leaves.ex.push(em.x);
            leaves.ey.push(em.y);
            leaves.d.push(span * (gx - 0.5));
            leaves.w.push(gw * len);
        }
    });
}

/// The points of an adaptive rule over an arc ([`arc_leaves`]) and their kernels.
#[derive(Debug, Default)]
struct Leaves {
    ex: Vec<Real>,
    ey: Vec<Real>,
    d: Vec<Real>,
    w: Vec<Real>,
    s: Vec<Real>,
    gx: Vec<Real>,
    gz: Vec<Real>,
}

impl Leaves {
    fn clear(&mut self) {
        for v in [&mut self.ex, &mut self.ey, &mut self.d, &mut self.w] {
            v.clear();
        }
    }

    /// The single-layer kernel at `x` of each point, the point `c + r turn(e, d)` of the arc
    /// of centre `c` and radius `r`: the values of [`turn`] and [`single_layer_kernel`], in a
    /// loop that vectorises (the Taylor series of [`small_sin_cos`] for every point, `sin_cos`
    /// afterwards where it takes over).
    fn kernels(&mut self, x: Vec2, c: Vec2, r: Real) {
        struct Op<'a> {
            x: Vec2,
            c: Vec2,
            r: Real,
            l: &'a mut Leaves,
        }
        impl WithSimd for Op<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: Simd>(self, _: S) {
                let l = self.l;
                let m = l.d.len();
                let (ex, ey, d, w) = (&l.ex[..m], &l.ey[..m], &l.d[..m], &l.w[..m]);
                let (s, gx, gz) = (&mut l.s[..m], &mut l.gx[..m], &mut l.gz[..m]);
                let (cx, cz, r) = (self.c.x, self.c.y, self.r);
                // The points (into gx, gz), then their kernels.
                for k in 0..m {
                    let (sn, cs) = taylor_sin_cos(d[k]);
                    gx[k] = cx + (ex[k] * cs - ey[k] * sn) * r;
                    gz[k] = cz + (ex[k] * sn + ey[k] * cs) * r;
                }
                for k in 0..m {
                    if d[k].abs() >= SMALL_ANGLE {
                        let (sn, cs) = d[k].sin_cos();
                        gx[k] = cx + (ex[k] * cs - ey[k] * sn) * r;
                        gz[k] = cz + (ex[k] * sn + ey[k] * cs) * r;
                    }
                }
                let c0 = 0.5 * INV_2PI;
                for k in 0..m {
                    let dx = gx[k] - self.x.x;
                    let dz = gz[k] - self.x.y;
                    let r2 = dx * dx + dz * dz;
                    s[k] = c0 * fast_ln(r2) * w[k];
                    let c = INV_2PI * w[k] / r2;
                    gx[k] = -dx * c;
                    gz[k] = -dz * c;
                }
            }
        }
        let m = self.d.len();
        for v in [&mut self.s, &mut self.gx, &mut self.gz] {
            v.clear();
            v.resize(m, 0.0);
        }
        Arch::new().dispatch(Op { x, c, r, l: self });
    }
}

/// Two quadrature sums accumulated together.
#[derive(Clone, Copy, Default)]
struct Sum2<A, B>(A, B);
impl<A: std::ops::AddAssign, B: std::ops::AddAssign> std::ops::AddAssign for Sum2<A, B> {
    fn add_assign(&mut self, o: Self) {
        self.0 += o.0;
        self.1 += o.1;
    }
}
type Pair = Sum2<Real, Real>;
type Pair2 = Sum2<Vec2, Vec2>;

fn kernel(x: Vec2, q: Vec2, nq: Vec2, w: Real) -> Pair {
    let d = q - x;
    let r2 = d.norm_squared();
    Sum2(
        0.5 * INV_2PI * fast_ln(r2) * w,
        INV_2PI * d.dot(&nq) / r2 * w,
    )
}

fn kernel_gradient(x: Vec2, q: Vec2, nq: Vec2, w: Real) -> Pair2 {
    let d = q - x;
    let r2 = d.norm_squared();
    let gs = -d / r2 * (INV_2PI * w);
    let gd = (-nq / r2 + d * (2.0 * d.dot(&nq) / (r2 * r2))) * (INV_2PI * w);
    Sum2(gs, gd)
}

/// S and D of `panel` at `x`; `self_panel` when `x` is the panel's own collocation point.
pub fn influence(x: Vec2, panel: &Panel, self_panel: bool) -> Influence {
    match panel.shape {
        PanelShape::Straight => straight(x, panel.a, panel.b, self_panel),
        PanelShape::Arc {
            centre,
            radius,
            phi0,
            phi1,
        } => {
            if self_panel {
                // ln|x - q| = ln|s - s_x| + ln(|x - q| / |s - s_x|); the second part is smooth.
                let g = rule(16);
                let pm = 0.5 * (phi0 + phi1);
                let em = unit(pm);
                let len = radius * (phi1 - phi0);
                let mut s = 0.0;
                let mut d = 0.0;
                for (&gx, &gw) in g.x.iter().zip(&g.w) {
                    let off = (phi1 - phi0) * (gx - 0.5);
                    let e = turn(em, off);
                    let q = centre + e * radius;
                    let dq = q - x;
                    let r = dq.norm();
                    let arc = (radius * off).abs();
                    s += (r / arc).ln() * gw * len;
                    d += dq.dot(&(-e)) / (r * r) * gw * len;
                }
                let h = 0.5 * len;
                // int_{-h}^{h} ln|w| dw = 2 (h ln h - h)
                s += 2.0 * (h * h.ln() - h);
                Influence {
                    s: INV_2PI * s,
                    d: INV_2PI * d,
                }
            } else {
                let mut acc = Pair::default();
                let f = |q, nq, w| kernel(x, q, nq, w);
                arc_adaptive(x, centre, radius, phi0, phi1, 0, &f, &mut acc);
                Influence { s: acc.0, d: acc.1 }
            }
        }
    }
}

/// grad_x S and grad_x D of `panel` at `x` (x not on the panel).
pub fn influence_gradient(x: Vec2, panel: &Panel) -> InfluenceGradient {
    match panel.shape {
        PanelShape::Straight => straight_gradient(x, panel.a, panel.b),
        PanelShape::Arc {
            centre,
            radius,
            phi0,
            phi1,
        } => {
            let mut acc = Pair2::default();
            let f = |q, nq, w| kernel_gradient(x, q, nq, w);
            arc_adaptive(x, centre, radius, phi0, phi1, 0, &f, &mut acc);
            InfluenceGradient { s: acc.0, d: acc.1 }
        }
    }
}

/// dS/dn_x of a panel at its own midpoint, the limit from the fluid side (n into the body):
/// the jump -1/2 plus the principal value (zero on a straight panel).
pub fn self_normal_derivative(panel: &Panel) -> Real {
    match panel.shape {
        PanelShape::Straight => -0.5,
        PanelShape::Arc {
            centre,
            radius,
            phi0,
            phi1,
        } => {
            let g = rule(16);
            let len = radius * (phi1 - phi0);
            let x = panel.mid;
            let em = unit(0.5 * (phi0 + phi1));
            let mut pv = 0.0;
            for (&gx, &gw) in g.x.iter().zip(&g.w) {
                let q = centre + turn(em, (phi1 - phi0) * (gx - 0.5)) * radius;
                let d = x - q;
                pv += d.dot(&panel.n) / d.norm_squared() * gw * len;
            }
            -0.5 + INV_2PI * pv
        }
    }
}

/// S and grad S of `panel` at `x` (x not on the panel) in one pass.
pub fn single_layer(x: Vec2, panel: &Panel) -> (Real, Vec2) {
    match panel.shape {
        PanelShape::Straight => (
            straight(x, panel.a, panel.b, false).s,
            straight_gradient(x, panel.a, panel.b).s,
        ),
        PanelShape::Arc {
            centre,
            radius,
            phi0,
            phi1,
        } => {
            let mut acc = Sum2::<Real, Vec2>::default();
            let f = |q: Vec2, _nq: Vec2, w: Real| single_layer_kernel(x, q, w);
            arc_adaptive(x, centre, radius, phi0, phi1, 0, &f, &mut acc);
            (acc.0, acc.1)
        }
    }
}

/// The quadrature points of one panel's top-level rules, computed once per panel so that the
/// many targets of an assembly do not recompute them (for arcs, two sines and cosines per point).
/// [`PanelQuadrature::single_layer`] gives the same values as [`single_layer`], bit for bit.
#[derive(Debug, Clone)]
pub struct PanelQuadrature {
    /// Arc midpoint and length (unused for straight panels).
    mid: Vec2,
    len: Real,
    /// Points `q` and weights `w ds` of the 3-, 4- and 8-point rules over the whole arc, one
    /// after the other ([`PanelQuadrature::rule_points`]).
    points: [(Vec2, Real); 15],
}

/// The orders of a panel's top-level rules and where their points start in
/// `PanelQuadrature::points`.
const TOP_RULES: [(usize, usize); 3] = [(3, 0), (4, 3), (8, 7)];

/// The points of the top-level rules ([`TOP_RULES`]) mapped from the unit interval: `map(x, w)`
/// of each Gauss point `x` and weight `w` on [0, 1].
fn top_rule_points(map: impl Fn(Real, Real) -> (Vec2, Real)) -> [(Vec2, Real); 15] {
    let mut out = [(Vec2::zeros(), 0.0); 15];
    for (n, start) in TOP_RULES {
        let g = rule(n);
        for (o, (&gx, &gw)) in out[start..start + n].iter_mut().zip(g.x.iter().zip(&g.w)) {
            *o = map(gx, gw);
        }
    }
    out
}

impl PanelQuadrature {
    /// The cached rules of `panel`. Straight panels use their closed forms within 1.6 panel
    /// lengths and the same Gauss rules as arcs beyond (where they agree with the closed forms to
    /// about 1e-10 relative, `straight_far_field_rules_match_the_closed_forms`).
    pub fn new(panel: &Panel) -> Self {
        match panel.shape {
            PanelShape::Straight => {
                let (a, b) = (panel.a, panel.b);
                let len = panel.length;
                Self {
                    mid: panel.mid,
                    len,
                    points: top_rule_points(|gx, gw| (a + (b - a) * gx, gw * len)),
                }
            }
            PanelShape::Arc {
                centre,
                radius,
                phi0,
                phi1,
            } => {
                let pm = 0.5 * (phi0 + phi1);
                let em = unit(pm);
                let len = radius * (phi1 - phi0);
                Self {
                    mid: centre + em * radius,
                    len,
                    points: top_rule_points(|gx, gw| {
                        let e = turn(em, (phi1 - phi0) * (gx - 0.5));
                        (centre + e * radius, gw * len)
                    }),
                }
            }
        }
    }

    /// The points and weights (`w ds`) of the panel's 8-point Gauss rule.
    pub fn eight_point(&self) -> &[(Vec2, Real)] {
        self.rule_points(2)
    }

    /// The points and weights of top-level rule `r` (of [`TOP_RULES`]).
    fn rule_points(&self, r: usize) -> &[(Vec2, Real)] {
        let (n, start) = TOP_RULES[r];
        &self.points[start..start + n]
    }

    /// [`PanelQuadrature::single_layer`] at a target within 1.6 lengths of an arc panel: the
    /// adaptive rule's points gathered first and their kernels evaluated in a loop that
    /// vectorises, then summed in the rule's order (the same values, bit for bit).
    fn single_layer_near_arc(
        &self,
        x: Vec2,
        (centre, radius, phi0, phi1): (Vec2, Real, Real, Real),
        w: &mut Scratch,
    ) -> (Real, Vec2) {
        let pm = 0.5 * (phi0 + phi1);
        let l = &mut w.leaves;
        l.clear();
        arc_leaves(x, centre, radius, phi0, pm, 1, l);
        arc_leaves(x, centre, radius, pm, phi1, 1, l);
        l.kernels(x, centre, radius);
        let mut acc = Sum2::<Real, Vec2>::default();
        for k in 0..l.d.len() {
            acc += Sum2(l.s[k], Vec2::new(l.gx[k], l.gz[k]));
        }
        (acc.0, acc.1)
    }

    /// S and grad S of `panel` (the panel this was built from) at `x`, x not on the panel.
    #[inline]
    pub fn single_layer(&self, x: Vec2, panel: &Panel) -> (Real, Vec2) {
        let dist = (x - self.mid).norm();
        if dist > 1.6 * self.len {
            let mut acc = Sum2::<Real, Vec2>::default();
            for &(q, w) in self.rule_points(far_rule(dist, self.len)) {
                acc += single_layer_kernel(x, q, w);
            }
            return (acc.0, acc.1);
        }
        match panel.shape {
            PanelShape::Arc {
                centre,
                radius,
                phi0,
                phi1,
            } => {
                let mut acc = Sum2::<Real, Vec2>::default();
                let f = |q: Vec2, _nq: Vec2, w: Real| single_layer_kernel(x, q, w);
                let pm = 0.5 * (phi0 + phi1);
                arc_adaptive(x, centre, radius, phi0, pm, 1, &f, &mut acc);
                arc_adaptive(x, centre, radius, pm, phi1, 1, &f, &mut acc);
                (acc.0, acc.1)
            }
            PanelShape::Straight => single_layer(x, panel),
        }
    }
}

/// The rule (index 0, 1, 2 for 3, 4 or 8 points) for a target at `dist` from the middle of a
/// panel or arc piece of length `len`, beyond 1.6 lengths (8 points within them).
#[inline]
fn far_rule(dist: Real, len: Real) -> usize {
    if dist > 25.0 * len {
        0
    } else if dist > 6.0 * len {
        1
    } else {
        2
    }
}

/// Work space of [`PanelQuadrature::single_layer_many`].
#[derive(Debug, Default)]
pub struct Scratch {
    idx: [Vec<usize>; 3],
    x: Vec<Real>,
    z: Vec<Real>,
    s: Vec<Real>,
    gx: Vec<Real>,
    gz: Vec<Real>,
    /// The adaptive rule's points of a near target on an arc.
    leaves: Leaves,
}

impl PanelQuadrature {
    /// [`PanelQuadrature::single_layer`] at the targets `(tx[i], tz[i])` for which `skip(i)`
    /// is false, written to `s`, `gx`, `gz` (the same values; the far targets of an arc are
    /// grouped by rule and summed in loops that vectorise).
    #[allow(clippy::too_many_arguments)]
    pub fn single_layer_many(
        &self,
        panel: &Panel,
        tx: &[Real],
        tz: &[Real],
        skip: Option<usize>,
        s: &mut [Real],
        gx: &mut [Real],
        gz: &mut [Real],
        w: &mut Scratch,
    ) {
        let n = tx.len();
        let len = self.len;
        for v in &mut w.idx {
            v.clear();
        }
        for i in (0..n).filter(|&i| Some(i) != skip) {
            let x = Vec2::new(tx[i], tz[i]);
            let dist = (x - self.mid).norm();
            if dist > 1.6 * len {
                w.idx[far_rule(dist, len)].push(i);
            } else {
                let (v, g) = match panel.shape {
                    PanelShape::Arc {
                        centre,
                        radius,
                        phi0,
                        phi1,
                    } => self.single_layer_near_arc(x, (centre, radius, phi0, phi1), w),
                    PanelShape::Straight => single_layer(x, panel),
                };
                s[i] = v;
                gx[i] = g.x;
                gz[i] = g.y;
            }
        }
        for r in 0..3 {
            let idx = &w.idx[r];
            let m = idx.len();
            if m == 0 {
                continue;
            }
            w.x.clear();
            w.z.clear();
            w.x.extend(idx.iter().map(|&i| tx[i]));
            w.z.extend(idx.iter().map(|&i| tz[i]));
            w.s.clear();
            w.s.resize(m, 0.0);
            w.gx.clear();
            w.gx.resize(m, 0.0);
            w.gz.clear();
            w.gz.resize(m, 0.0);
            rule_sums(
                self.rule_points(r),
                &w.x,
                &w.z,
                &mut w.s,
                &mut w.gx,
                &mut w.gz,
            );
            for (t, &i) in idx.iter().enumerate() {
                s[i] = w.s[t];
                gx[i] = w.gx[t];
                gz[i] = w.gz[t];
            }
        }
    }
}

#[inline]
fn single_layer_kernel(x: Vec2, q: Vec2, w: Real) -> Sum2<Real, Vec2> {
    let d = q - x;
    let r2 = d.norm_squared();
    Sum2(0.5 * INV_2PI * fast_ln(r2) * w, -d * (INV_2PI * w / r2))
}

#[cfg(test)]
mod tests {

    /// Beyond 1.6 panel lengths straight panels use the Gauss rules: against the closed forms,
    /// over targets all round the panel at 1.6 to 200 lengths, the error of S is below 1e-10
    /// of `len / 2 pi` and that of grad S below 1e-10 of `len / (2 pi dist)`.
    #[test]
    fn straight_far_field_rules_match_the_closed_forms() {
        let a = Vec2::new(0.3, -2.0);
        let b = Vec2::new(1.1, -2.6);
        let len = (b - a).norm();
        let t = (b - a) / len;
        let panel = Panel {
            shape: PanelShape::Straight,
            a,
            b,
            mid: 0.5 * (a + b),
            t,
            n: Vec2::new(-t.y, t.x),
            kappa: 0.0,
            length: len,
            s: 0.0,
            piece: 0,
        };
        let q = PanelQuadrature::new(&panel);
        let (mut es, mut eg): (Real, Real) = (0.0, 0.0);
        for i in 0..400 {
            let dist = len * 1.6001 * (200.0 / 1.6001 as Real).powf(i as Real / 399.0);
            for k in 0..24 {
                let ang = 2.0 * std::f64::consts::PI * (k as Real + 0.37) / 24.0;
                let x = panel.mid + Vec2::new(ang.cos(), ang.sin()) * dist;
                let (s0, g0) = single_layer(x, &panel);
                let (s1, g1) = q.single_layer(x, &panel);
                es = es.max((s1 - s0).abs() / (len * INV_2PI));
                eg = eg.max((g1 - g0).norm() / (len * INV_2PI / dist));
            }
        }
        println!("far-field rules of a straight panel: S {es:.1e}, grad S {eg:.1e}");
        assert!(es < 1e-10 && eg < 1e-10, "{es} {eg}");
    }
    use super::*;
    use crate::geometry::{Pose, Section, WettedSurface};

    fn brute(x: Vec2, a: Vec2, b: Vec2) -> (Real, Real, Vec2, Vec2) {
        let n = 200_000;
        let (mut s, mut d, mut gs, mut gd) = (0.0, 0.0, Vec2::zeros(), Vec2::zeros());
        let l = (b - a).norm();
        let t = (b - a) / l;
        let nq = Vec2::new(-t.y, t.x);
        for k in 0..n {
            let q = a + (b - a) * ((k as Real + 0.5) / n as Real);
            let w = l / n as Real;
            let p = kernel(x, q, nq, w);
            let g = kernel_gradient(x, q, nq, w);
            s += p.0;
            d += p.1;
            gs += g.0;
            gd += g.1;
        }
        (s, d, gs, gd)
    }

    #[test]
    fn straight_closed_forms_match_quadrature() {
        let a = Vec2::new(0.3, -0.2);
        let b = Vec2::new(1.4, 0.5);
        for x in [
            Vec2::new(2.0, 1.0),
            Vec2::new(0.5, 0.6),
            Vec2::new(-1.0, -3.0),
        ] {
            let i = straight(x, a, b, false);
            let g = straight_gradient(x, a, b);
            let (s, d, gs, gd) = brute(x, a, b);
            assert!((i.s - s).abs() < 1e-8, "{} {}", i.s, s);
            assert!((i.d - d).abs() < 1e-8, "{} {}", i.d, d);
            assert!((g.s - gs).norm() < 1e-8);
            assert!((g.d - gd).norm() < 1e-7, "{} {}", g.d, gd);
        }
    }

    #[test]
    fn fast_ln_is_within_an_ulp_of_ln() {
        let mut x: Real = 1e-300;
        let mut worst: Real = 0.0;
        while x < 1e300 {
            for y in [x, x * 1.000_000_1, x * 0.7, x * 1.4] {
                let e = (fast_ln(y) - y.ln()).abs();
                let ulp = (y.ln().abs() * Real::EPSILON).max(Real::MIN_POSITIVE);
                worst = worst.max(e / ulp);
            }
            x *= 1.037;
        }
        for k in 0..20_000 {
            let y = 0.5 + k as Real * 5e-5;
            let e = (fast_ln(y) - y.ln()).abs();
            worst = worst.max(e / (y.ln().abs() * Real::EPSILON).max(1e-300));
        }
        assert!(worst <= 1.0, "worst error {worst} ulp");
        assert_eq!(fast_ln(1.0), 0.0);
        for bad in [0.0, -1.0, Real::INFINITY, Real::NAN, 1e-310] {
            assert!(fast_ln(bad).is_nan(), "{bad}");
        }
    }

    #[test]
    fn many_targets_give_the_same_values_bit_for_bit() {
        let sec = Section::circle(3.0, 0.0);
        let pose = Pose {
            origin: Vec2::zeros(),
            angle: 0.0,
        };
        let plan = WettedSurface::plan(&sec, &pose, true, 40).unwrap();
        let w = WettedSurface::build(&sec, &pose, true, &plan, 40).unwrap();
        let mut tx: Vec<Real> = w.panels.iter().map(|p| p.mid.x).collect();
        let mut tz: Vec<Real> = w.panels.iter().map(|p| p.mid.y).collect();
        tx.extend((0..80).map(|k| 3.01 + 0.02 * (k * k) as Real));
        tz.extend((0..80).map(|_| 0.0));
        let n = tx.len();
        let mut scratch = Scratch::default();
        for (j, p) in w.panels.iter().enumerate() {
            let q = PanelQuadrature::new(p);
            let (mut s, mut gx, mut gz) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            q.single_layer_many(p, &tx, &tz, Some(j), &mut s, &mut gx, &mut gz, &mut scratch);
            for i in (0..n).filter(|&i| i != j) {
                let (v, g) = single_layer(Vec2::new(tx[i], tz[i]), p);
                assert_eq!((s[i], gx[i], gz[i]), (v, g.x, g.y), "panel {j} target {i}");
            }
        }
        let y = Vec2::new(0.4, 0.3);
        let (mut g, mut gx, mut gz) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        point_sources(y, &tx, &tz, &mut g, &mut gx, &mut gz);
        for i in 0..n {
            let (v, d) = point_source(Vec2::new(tx[i], tz[i]), y);
            assert_eq!((g[i], gx[i], gz[i]), (v, d.x, d.y));
        }
    }

    #[test]
    fn cached_rules_give_the_same_single_layer_bit_for_bit() {
        let sec = Section::circle(3.0, 0.0);
        let pose = Pose {
            origin: Vec2::zeros(),
            angle: 0.0,
        };
        let plan = WettedSurface::plan(&sec, &pose, true, 40).unwrap();
        let w = WettedSurface::build(&sec, &pose, true, &plan, 40).unwrap();
        let mut arcs = 0;
        for (j, p) in w.panels.iter().enumerate() {
            arcs += usize::from(matches!(p.shape, PanelShape::Arc { .. }));
            let q = PanelQuadrature::new(p);
            // Targets near and far, on other panels and on the free surface.
            let mut targets: Vec<Vec2> = w
                .panels
                .iter()
                .enumerate()
                .filter(|&(i, _)| i != j)
                .map(|(_, o)| o.mid)
                .collect();
            targets.extend((0..60).map(|k| Vec2::new(3.02 + 0.05 * k as Real * k as Real, 0.0)));
            for x in targets {
                assert_eq!(
                    q.single_layer(x, p),
                    single_layer(x, p),
                    "panel {j} at {x:?}"
                );
            }
        }
        assert!(arcs > 0);
    }

    #[test]
    fn closed_contour_double_layer_sums_to_minus_half() {
        // Gauss: int over a closed contour of dG/dn_q (n into the body) is -1/2 at a smooth
        // boundary point, the free term being +1/2 ... so D summed + 1/2 = 0 at exterior limits.
        for sec in [Section::circle(3.0, 0.0), Section::rectangle(4.0, 2.0, 1.0)] {
            let pose = Pose {
                origin: Vec2::zeros(),
                angle: 0.3,
            };
            let plan = WettedSurface::plan(&sec, &pose, false, 64).unwrap();
            let w = WettedSurface::build(&sec, &pose, false, &plan, 64).unwrap();
            let x = w.panels[5].mid;
            let sum: Real = w
                .panels
                .iter()
                .enumerate()
                .map(|(j, p)| influence(x, p, j == 5).d)
                .sum();
            assert!((sum + 0.5).abs() < 1e-10, "{sum}");
            let far = Vec2::new(30.0, 7.0);
            let sum: Real = w.panels.iter().map(|p| influence(far, p, false).d).sum();
            assert!(sum.abs() < 1e-12, "{sum}");
        }
    }
}
