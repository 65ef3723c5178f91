//! Potentials on the body: body kinematics, tangential derivatives, the body boundary conditions
//! of phi (eq. 3), of the unit-acceleration potentials psi_i (eq. 25) and of the memory part of
//! phi_t (eq. 21, the non-acceleration part of eq. 18).
//!
//! On the contour (tangent t, normal n into the body, curvature kappa, arclength s) the second
//! derivatives of phi that eq. (18) needs are written with Laplace's equation in curvilinear
//! form, so only phi_s, phi_ss and the known phi_n enter:
//!
//! ```text
//! n . ((V . grad) grad phi) = V_s (d phi_n/ds + kappa phi_s) - V_n (phi_ss - kappa phi_n)
//! d phi_n / ds = Omega - kappa V_s          (from phi_n = V . n on the body)
//! ```
//!
//! with `V = U + Omega x r` the velocity of the body point. phi_s and phi_ss come from quadratic
//! interpolation of the panel values along the arclength within each smooth piece.

use crate::geometry::{Panel, WettedSurface};
use crate::math::{Real, Vec2, cross, rot90};

/// Velocity and acceleration of the body at one instant, earth axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Kinematics {
    /// Position of the body origin (y, z) \[m].
    pub origin: Vec2,
    /// Roll angle \[rad].
    pub angle: Real,
    /// Velocity of the body origin U \[m/s].
    pub u: Vec2,
    /// Roll rate Omega \[rad/s].
    pub omega: Real,
    /// Acceleration of the body origin dU/dt \[m/s2].
    pub udot: Vec2,
    /// Roll acceleration dOmega/dt \[rad/s2].
    pub omegadot: Real,
}

impl Kinematics {
    /// Velocity of the body point at `x`: U + Omega x r.
    pub fn point_velocity(&self, x: Vec2) -> Vec2 {
        self.u + rot90(x - self.origin) * self.omega
    }

    /// The (sway, heave, roll) velocity vector.
    pub fn velocity3(&self) -> [Real; 3] {
        [self.u.x, self.u.y, self.omega]
    }

    /// The (sway, heave, roll) acceleration vector.
    pub fn acceleration3(&self) -> [Real; 3] {
        [self.udot.x, self.udot.y, self.omegadot]
    }
}

/// The generalised normal (n_y, n_z, (r x n)_x) of a panel: the Neumann data of psi_i.
pub fn modes(p: &Panel, origin: Vec2) -> [Real; 3] {
    [p.n.x, p.n.y, cross(p.mid - origin, p.n)]
}

/// Neumann data of phi: (U + Omega x r) . n at each panel.
pub fn phi_neumann(w: &WettedSurface, k: &Kinematics) -> Vec<Real> {
    w.panels
        .iter()
        .map(|p| k.point_velocity(p.mid).dot(&p.n))
        .collect()
}

/// First and second derivatives along the arclength of panel values `v`, by quadratic
/// interpolation through three neighbouring panels of the same piece (one-sided at the ends).
pub fn tangential_derivatives(w: &WettedSurface, v: &[Real]) -> (Vec<Real>, Vec<Real>) {
    let n = w.len();
    let mut d1 = vec![0.0; n];
    let mut d2 = vec![0.0; n];
    let closed_single = w.closed && w.pieces.len() == 1;
    let s_of = |i: usize| w.panels[i].s;
    for r in &w.pieces {
        let len = r.end - r.start;
        for i in r.clone() {
            // Stencil (a, b, c) around i.
            let (a, b, c, sa, sb, sc);
            if closed_single {
                let per: Real = w.panels.iter().map(|p| p.length).sum();
                let im = (i + n - 1) % n;
                let ip = (i + 1) % n;
                a = im;
                b = i;
                c = ip;
                sb = s_of(i);
                sa = if im < i { s_of(im) } else { s_of(im) - per };
                sc = if ip > i { s_of(ip) } else { s_of(ip) + per };
            } else if len < 3 {
                d1[i] = 0.0;
                d2[i] = 0.0;
                continue;
            } else {
                let m = if i == r.start {
                    i + 1
                } else if i + 1 == r.end {
                    i - 1
                } else {
                    i
                };
                a = m - 1;
                b = m;
                c = m + 1;
                sa = s_of(a);
                sb = s_of(b);
                sc = s_of(c);
            }
            let x = s_of(i);
            let (fa, fb, fc) = (v[a], v[b], v[c]);
            // Lagrange quadratic through (sa, fa), (sb, fb), (sc, fc).
            let da = (sa - sb) * (sa - sc);
            let db = (sb - sa) * (sb - sc);
            let dc = (sc - sa) * (sc - sb);
            d1[i] = fa * ((x - sb) + (x - sc)) / da
                + fb * ((x - sa) + (x - sc)) / db
                + fc * ((x - sa) + (x - sb)) / dc;
            d2[i] = 2.0 * (fa / da + fb / db + fc / dc);
        }
    }
    (d1, d2)
}

/// Everything about phi on the body that the later stages need.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyFlow {
    /// phi at the panels.
    pub phi: Vec<Real>,
    /// dphi/dn (= V . n).
    pub phi_n: Vec<Real>,
    /// dphi/ds.
    pub phi_s: Vec<Real>,
    /// d2phi/ds2.
    pub phi_ss: Vec<Real>,
}

impl BodyFlow {
    /// Derive the tangential derivatives from the solved panel values.
    pub fn new(w: &WettedSurface, phi: Vec<Real>, phi_n: Vec<Real>) -> Self {
        let (phi_s, phi_ss) = tangential_derivatives(w, &phi);
        Self {
            phi,
            phi_n,
            phi_s,
            phi_ss,
        }
    }

    /// grad phi at panel i.
    pub fn gradient(&self, w: &WettedSurface, i: usize) -> Vec2 {
        let p = &w.panels[i];
        p.t * self.phi_s[i] + p.n * self.phi_n[i]
    }
}

/// Body condition of the memory part of phi_t, eq. (21): everything in eq. (18) but the body
/// accelerations, `(Omega x n) . (U - grad phi) - n . ((V . grad) grad phi)`.
pub fn memory_neumann_bandyk(w: &WettedSurface, k: &Kinematics, f: &BodyFlow) -> Vec<Real> {
    w.panels
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let v = k.point_velocity(p.mid);
            let vs = v.dot(&p.t);
            let vn = v.dot(&p.n);
            let grad = f.gradient(w, i);
            let dphin_ds = k.omega - p.kappa * vs;
            let m =
                vs * (dphin_ds + p.kappa * f.phi_s[i]) - vn * (f.phi_ss[i] - p.kappa * f.phi_n[i]);
            (rot90(p.n) * k.omega).dot(&(k.u - grad)) - m
        })
        .collect()
}

/// The acceleration part of eq. (18): (dU/dt + dOmega/dt x r) . n.
pub fn acceleration_neumann(w: &WettedSurface, k: &Kinematics) -> Vec<Real> {
    w.panels
        .iter()
        .map(|p| (k.udot + rot90(p.mid - k.origin) * k.omegadot).dot(&p.n))
        .collect()
}
