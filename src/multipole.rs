//! The multipole expansion of the Rankine source about a fixed centre, which carries the
//! influence of everything near the body (the body panels, the free-surface sources that follow
//! the waterline) to the free-surface nodes far from it through a fixed set of functions.
//!
//! With points as complex numbers, `t = q - c` for a source point q within radius `rho` of the
//! centre c and `s = p - c` for a target p farther out (|t| < |s|):
//!
//! ```text
//! 2 pi G(p, q) = ln|p - q| = ln|s| - sum_{k >= 1} Re(t^k s^-k) / k
//!              = ln|s| + sum_k [ -Re(sigma^-k) Re(tau^k) + Im(sigma^-k) Im(tau^k) ] / k
//! ```
//!
//! with `tau = t / rho`, `sigma = s / rho`. So `G(p, q) = sum_a psi_a(p) phi_a(q)`: the inner
//! functions `phi_a(q)` are 1, `Re tau^k`, `Im tau^k`; the outer ones `psi_a(p)` are `ln|s| / 2 pi`,
//! `-Re(sigma^-k) / (2 pi k)`, `Im(sigma^-k) / (2 pi k)`, for k = 1 .. [`ORDER`]. A panel's
//! influence is `sum_a psi_a(p) m_a` with its moments `m_a = int phi_a ds`. The series is cut
//! after [`ORDER`] terms: for targets at least [`FAR_RATIO`] radii from the centre its tail is
//! below `2^-(ORDER + 1) / ((ORDER + 1) / 2)`, 4e-13 of the unit source's scale (the Gauss
//! rules of the direct assembly are good to about 1e-11 there).

use crate::geometry::panels::Panel;
use crate::green::PanelQuadrature;
use crate::math::{Real, Vec2, gauss_legendre};
use std::f64::consts::PI;
use std::sync::OnceLock;

/// Terms of the series kept (k = 1 .. ORDER).
pub const ORDER: usize = 36;
/// Targets are expanded when at least this many core radii from the centre.
pub const FAR_RATIO: Real = 2.0;
/// Gauss points per panel for the moments: 8 for panels no longer than [`SHORT_PANEL`] core
/// radii, 16 for longer ones. On a panel of length `h` the moment of order k is the integral of
/// a polynomial of degree k in `u h / (2 rho)`, |u| <= 1; an n-point rule leaves out about
/// `C(k, 2n) (h / 2 rho)^2n`: 5e-18 at k = 36, n = 8, h = 0.04 rho (the paper's semicircle has
/// h = 0.018 rho), and below 1e-27 with 16 points up to h = 0.2 rho.
const SHORT_PANEL: Real = 0.04;
/// Points whose powers [`Expansion::add_inner_sum`] computes side by side.
const BATCH: usize = 8;

/// An expansion about `centre` for sources within `radius` of it.
#[derive(Debug, Clone, PartialEq)]
pub struct Expansion {
    /// The centre c.
    pub centre: Vec2,
    /// The core radius rho.
    pub radius: Real,
}

impl Expansion {
    /// Number of functions: 1 + 2 ORDER.
    pub const TERMS: usize = 1 + 2 * ORDER;

    /// The parity of `phi_a` under the mirror about the vertical line through the centre,
    /// `phi_a(M q) = mirror_sign(a) phi_a(q)` (`tau -> -conj(tau)`: `Re tau^k` has the sign
    /// `(-1)^k`, `Im tau^k` the opposite), and so of the moments of mirrored panels and of the
    /// normal derivatives at mirrored points with mirrored normals. The outer functions
    /// (`sigma^-k`) and their z-derivatives have the same parities.
    pub fn mirror_sign(a: usize) -> Real {
        let k = a.div_ceil(2);
        let even = k.is_multiple_of(2);
        if a == 0 || (a % 2 == 1) == even {
            1.0
        } else {
            -1.0
        }
    }

    /// Adds `w phi_a(q)` to `out[a]`.
    pub fn add_inner(&self, q: Vec2, w: Real, out: &mut [Real]) {
        self.add_inner_sum(&[(q, w)], out);
    }

    /// Adds `sum_p w_p phi_a(q_p)` to `out[a]`, the points taken in order (the same sums, bit for
    /// bit, as [`Expansion::add_inner`] point after point). The powers of the points are carried
    /// side by side, eight at a time, so their recurrences run in parallel lanes.
    pub fn add_inner_sum(&self, points: &[(Vec2, Real)], out: &mut [Real]) {
        for chunk in points.chunks(BATCH) {
            let m = chunk.len();
            let (mut tr, mut ti, mut w) = ([0.0; BATCH], [0.0; BATCH], [0.0; BATCH]);
            for (p, &(q, wp)) in chunk.iter().enumerate() {
                tr[p] = (q.x - self.centre.x) / self.radius;
                ti[p] = (q.y - self.centre.y) / self.radius;
                w[p] = wp;
            }
            for &wp in &w[..m] {
                out[0] += wp;
            }
            let (mut pr, mut pi) = ([1.0; BATCH], [0.0; BATCH]);
            for k in 1..=ORDER {
                for p in 0..BATCH {
                    let r = pr[p] * tr[p] - pi[p] * ti[p];
                    pi[p] = pr[p] * ti[p] + pi[p] * tr[p];
                    pr[p] = r;
                }
                for p in 0..m {
                    out[2 * k - 1] += w[p] * pr[p];
                }
                for p in 0..m {
                    out[2 * k] += w[p] * pi[p];
                }
            }
        }
    }

    /// The inner functions `phi_a(x)` and their gradients at a target `x` within the core: with
    /// sources `y` far outside, `G(x, y) = sum_a psi_a(y) phi_a(x)` (the expansion is symmetric).
    pub fn inner_at(&self, x: Vec2, phi: &mut [Real], phi_x: &mut [Real], phi_z: &mut [Real]) {
        let tr = (x.x - self.centre.x) / self.radius;
        let ti = (x.y - self.centre.y) / self.radius;
        phi[0] = 1.0;
        phi_x[0] = 0.0;
        phi_z[0] = 0.0;
        // (pr, pi) = tau^(k-1); d(tau^k)/dx = k tau^(k-1) / rho, d/dz = i k tau^(k-1) / rho.
        let (mut pr, mut pi) = (1.0, 0.0);
        for k in 1..=ORDER {
            let c = k as Real / self.radius;
            phi_x[2 * k - 1] = c * pr;
            phi_z[2 * k - 1] = -c * pi;
            phi_x[2 * k] = c * pi;
            phi_z[2 * k] = c * pr;
            let r = pr * tr - pi * ti;
            pi = pr * ti + pi * tr;
            pr = r;
            phi[2 * k - 1] = pr;
            phi[2 * k] = pi;
        }
    }

    /// The moments `int phi_a ds` of a panel, written to `out` (length [`Expansion::TERMS`]);
    /// `quad` is the panel's cached quadrature (its 8-point rule serves short panels).
    pub fn panel_moments(&self, panel: &Panel, quad: &PanelQuadrature, out: &mut [Real]) {
        static RULE16: OnceLock<(Vec<Real>, Vec<Real>)> = OnceLock::new();
        out.fill(0.0);
        if panel.length > SHORT_PANEL * self.radius {
            let (gx, gw) = RULE16.get_or_init(|| gauss_legendre(16));
            let points: Vec<(Vec2, Real)> =
                panel.quadrature(gx, gw).map(|(q, _, w)| (q, w)).collect();
            self.add_inner_sum(&points, out);
        } else {
            self.add_inner_sum(quad.eight_point(), out);
        }
    }

    /// The outer functions `psi_a(p)` and their z-derivatives at a target `p` outside the core.
    pub fn outer(&self, p: Vec2, psi: &mut [Real], psi_z: &mut [Real]) {
        let sx = p.x - self.centre.x;
        let sz = p.y - self.centre.y;
        let s2 = sx * sx + sz * sz;
        let c = 0.5 / PI;
        psi[0] = c * 0.5 * s2.ln();
        psi_z[0] = c * sz / s2;
        // 1 / sigma = rho conj(s) / |s|^2.
        let ir = self.radius * sx / s2;
        let ii = -self.radius * sz / s2;
        let (mut pr, mut pi) = (ir, ii);
        for k in 1..=ORDER {
            // (pr, pi) = sigma^-k; the z-derivatives need sigma^-(k+1).
            let nr = pr * ir - pi * ii;
            let ni = pr * ii + pi * ir;
            let kk = k as Real;
            psi[2 * k - 1] = -c * pr / kk;
            psi[2 * k] = c * pi / kk;
            psi_z[2 * k - 1] = -c * ni / self.radius;
            psi_z[2 * k] = -c * nr / self.radius;
            pr = nr;
            pi = ni;
        }
    }

    /// Whether a panel lies within the core (every point of it: its midpoint within the radius
    /// less half its length).
    pub fn holds_panel(&self, panel: &Panel) -> bool {
        (panel.mid - self.centre).norm() + 0.5 * panel.length <= self.radius
    }

    /// Whether a point lies within the core.
    pub fn holds(&self, q: Vec2) -> bool {
        (q - self.centre).norm() <= self.radius
    }

    /// Whether a target is far enough to be expanded.
    pub fn is_far(&self, p: Vec2) -> bool {
        (p - self.centre).norm() >= FAR_RATIO * self.radius
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::panels::PanelShape;
    use crate::green::{point_source, single_layer};

    fn sum(psi: &[Real], m: &[Real]) -> Real {
        psi.iter().zip(m).map(|(a, b)| a * b).sum()
    }

    #[test]
    fn mirror_signs_are_the_parities_of_the_inner_functions() {
        let e = Expansion {
            centre: Vec2::new(0.0, -0.3),
            radius: 2.0,
        };
        let t = Expansion::TERMS;
        let (mut a, mut ax, mut az) = (vec![0.0; t], vec![0.0; t], vec![0.0; t]);
        let (mut b, mut bx, mut bz) = (vec![0.0; t], vec![0.0; t], vec![0.0; t]);
        let (q, n) = (Vec2::new(1.1, -0.7), Vec2::new(0.6, 0.8));
        e.inner_at(q, &mut a, &mut ax, &mut az);
        e.inner_at(Vec2::new(-q.x, q.y), &mut b, &mut bx, &mut bz);
        for k in 0..t {
            let s = Expansion::mirror_sign(k);
            assert!(
                (b[k] - s * a[k]).abs() <= 1e-15 * a[k].abs().max(1e-300),
                "phi_{k}"
            );
            // The normal derivative with the normal mirrored too.
            let (da, db) = (n.x * ax[k] + n.y * az[k], -n.x * bx[k] + n.y * bz[k]);
            assert!(
                (db - s * da).abs() <= 1e-15 * da.abs().max(1e-300),
                "dphi_{k}/dn"
            );
        }
        // The outer functions and their z-derivatives far from the centre.
        let p = Vec2::new(5.3, -1.9);
        let (mut oa, mut oaz, mut ob, mut obz) =
            (vec![0.0; t], vec![0.0; t], vec![0.0; t], vec![0.0; t]);
        e.outer(p, &mut oa, &mut oaz);
        e.outer(Vec2::new(-p.x, p.y), &mut ob, &mut obz);
        for k in 0..t {
            let s = Expansion::mirror_sign(k);
            for (x, y, what) in [(oa[k], ob[k], "psi"), (oaz[k], obz[k], "dpsi/dz")] {
                assert!(
                    (y - s * x).abs() <= 1e-15 * x.abs().max(1e-300),
                    "{what}_{k}"
                );
            }
        }
        assert_eq!(Expansion::mirror_sign(0), 1.0);
        assert_eq!(Expansion::mirror_sign(1), -1.0);
        assert_eq!(Expansion::mirror_sign(2), 1.0);
    }

    #[test]
    fn expansion_of_a_point_source_matches_the_kernel() {
        let e = Expansion {
            centre: Vec2::new(0.3, -0.2),
            radius: 12.0,
        };
        let mut worst: Real = 0.0;
        let mut worst_z: Real = 0.0;
        for (i, q) in [
            Vec2::new(11.0, 0.5),
            Vec2::new(-3.0, -8.0),
            Vec2::new(0.0, 0.0),
            Vec2::new(8.1, -8.3),
        ]
        .iter()
        .enumerate()
        {
            assert!(e.holds(*q));
            let mut m = vec![0.0; Expansion::TERMS];
            e.add_inner(*q, 1.0, &mut m);
            for p in [
                Vec2::new(24.4, 0.0),
                Vec2::new(-25.0, 0.0),
                Vec2::new(80.0, 0.0),
                Vec2::new(-400.0, 0.0),
                Vec2::new(17.0, -18.0),
            ] {
                assert!(e.is_far(p), "{p:?}");
                let (mut psi, mut psi_z) =
                    (vec![0.0; Expansion::TERMS], vec![0.0; Expansion::TERMS]);
                e.outer(p, &mut psi, &mut psi_z);
                let (g, grad) = point_source(p, *q);
                worst = worst.max((sum(&psi, &m) - g).abs());
                worst_z = worst_z.max((sum(&psi_z, &m) - grad.y).abs() * (p - e.centre).norm());
                let _ = i;
            }
        }
        println!("point source: G {worst:.1e}, dG/dz x |s| {worst_z:.1e}");
        assert!(worst < 4e-13, "G: {worst:e}");
        assert!(worst_z < 4e-13, "dG/dz: {worst_z:e}");
    }

    #[test]
    fn local_expansion_of_far_sources_matches_the_kernel() {
        let e = Expansion {
            centre: Vec2::new(0.3, -0.2),
            radius: 12.0,
        };
        let t = Expansion::TERMS;
        let (mut phi, mut phx, mut phz) = (vec![0.0; t], vec![0.0; t], vec![0.0; t]);
        let (mut psi, mut psi_z) = (vec![0.0; t], vec![0.0; t]);
        let mut worst: Real = 0.0;
        for x in [
            Vec2::new(11.0, 0.5),
            Vec2::new(-3.0, -8.0),
            Vec2::new(8.1, -8.3),
        ] {
            e.inner_at(x, &mut phi, &mut phx, &mut phz);
            let mut m = vec![0.0; t];
            e.add_inner(x, 1.0, &mut m);
            assert_eq!(m, phi);
            for y in [
                Vec2::new(24.4, 0.3),
                Vec2::new(-25.0, 0.2),
                Vec2::new(300.0, 1.0),
            ] {
                e.outer(y, &mut psi, &mut psi_z);
                let (g, grad) = point_source(x, y);
                let r = (y - e.centre).norm();
                worst = worst
                    .max((sum(&psi, &phi) - g).abs())
                    .max((sum(&psi, &phx) - grad.x).abs() * r)
                    .max((sum(&psi, &phz) - grad.y).abs() * r);
            }
        }
        println!("local expansion: {worst:.1e}");
        assert!(worst < 4e-13, "{worst:e}");
    }

    #[test]
    fn panel_moments_give_the_panel_integral() {
        let e = Expansion {
            centre: Vec2::zeros(),
            radius: 12.0,
        };
        let a = Vec2::new(3.0, -9.0);
        let b = Vec2::new(4.0, -9.5);
        let d = b - a;
        let len = d.norm();
        let t = d / len;
        let straight = Panel {
            shape: PanelShape::Straight,
            a,
            b,
            mid: (a + b) * 0.5,
            t,
            n: Vec2::new(t.y, -t.x),
            kappa: 0.0,
            length: len,
            s: 0.0,
            piece: 0,
        };
        let (phi0, phi1): (Real, Real) = (-1.4, -1.3);
        let r = 10.0;
        let pm = 0.5 * (phi0 + phi1);
        let e_at = |phi: Real| Vec2::new(phi.cos(), phi.sin()) * r;
        let arc = Panel {
            shape: PanelShape::Arc {
                centre: Vec2::zeros(),
                radius: r,
                phi0,
                phi1,
            },
            a: e_at(phi0),
            b: e_at(phi1),
            mid: e_at(pm),
            t: Vec2::new(-pm.sin(), pm.cos()),
            n: -Vec2::new(pm.cos(), pm.sin()),
            kappa: 1.0 / r,
            length: r * (phi1 - phi0),
            s: 0.0,
            piece: 0,
        };
        // A panel shorter than SHORT_PANEL radii (8-point moments).
        let (sa, sb) = (Vec2::new(-6.0, -7.0), Vec2::new(-5.8, -7.3));
        let sd = sb - sa;
        let st = sd / sd.norm();
        let short = Panel {
            shape: PanelShape::Straight,
            a: sa,
            b: sb,
            mid: (sa + sb) * 0.5,
            t: st,
            n: Vec2::new(st.y, -st.x),
            kappa: 0.0,
            length: sd.norm(),
            s: 0.0,
            piece: 0,
        };
        assert!(short.length < SHORT_PANEL * e.radius && straight.length > SHORT_PANEL * e.radius);
        for panel in [&straight, &arc, &short] {
            assert!(e.holds_panel(panel));
            let mut m = vec![0.0; Expansion::TERMS];
            e.panel_moments(panel, &PanelQuadrature::new(panel), &mut m);
            let scale = panel.length;
            for p in [
                Vec2::new(25.0, 0.0),
                Vec2::new(-30.0, 0.0),
                Vec2::new(200.0, 0.0),
            ] {
                let (mut psi, mut psi_z) =
                    (vec![0.0; Expansion::TERMS], vec![0.0; Expansion::TERMS]);
                e.outer(p, &mut psi, &mut psi_z);
                // Reference: a 64-point Gauss rule of the kernel (the assembly's far-field rules
                // are good to about 1e-11 at these distances).
                let (gx, gw) = gauss_legendre(64);
                let (mut s, mut grad) = (0.0, Vec2::zeros());
                for (q, _, w) in panel.quadrature(&gx, &gw) {
                    let (g, d) = point_source(p, q);
                    s += w * g;
                    grad += d * w;
                }
                let (s3, _) = single_layer(p, panel);
                assert!((s3 - s).abs() < 1e-10 * scale);
                assert!(
                    (sum(&psi, &m) - s).abs() < 4e-13 * scale,
                    "{:?} at {p:?}: {} vs {s}",
                    panel.shape,
                    sum(&psi, &m)
                );
                assert!(
                    (sum(&psi_z, &m) - grad.y).abs() * (p.norm()) < 4e-13 * scale,
                    "{:?} at {p:?}: dz {} vs {}",
                    panel.shape,
                    sum(&psi_z, &m),
                    grad.y
                );
            }
        }
    }
}
