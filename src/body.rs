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
//! with `V = U + Omega x r` the velocity of the body point. phi_s and phi_ss come from finite
//! differences of the panel values along the arclength within each smooth piece.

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

/// Finite-difference weights (Fornberg 1988) at `x0` for the nodes `x` (at most
/// [`STENCIL`]): returns the weights of the first and second derivatives (the first `x.len()`
/// entries).
fn fd_weights(x0: Real, x: &[Real]) -> ([Real; STENCIL], [Real; STENCIL]) {
    let n = x.len();
    assert!(n <= STENCIL, "a stencil of {n} nodes");
    // c[j][k]: weight of node j for derivative k (k = 0, 1, 2).
    let mut c = [[0.0; 3]; STENCIL];
    let mut c1 = 1.0;
    let mut c4 = x[0] - x0;
    c[0][0] = 1.0;
    for i in 1..n {
        let mn = i.min(2);
        let mut c2 = 1.0;
        let c5 = c4;
        c4 = x[i] - x0;
        for j in 0..i {
            let c3 = x[i] - x[j];
            c2 *= c3;
            if j == i - 1 {
                for k in (1..=mn).rev() {
                    c[i][k] = c1 * (k as Real * c[i - 1][k - 1] - c5 * c[i - 1][k]) / c2;
                }
                c[i][0] = -c1 * c5 * c[i - 1][0] / c2;
            }
            for k in (1..=mn).rev() {
                c[j][k] = (c4 * c[j][k] - k as Real * c[j][k - 1]) / c3;
            }
            c[j][0] *= c4 / c3;
        }
        c1 = c2;
    }
    (
        std::array::from_fn(|j| c[j][1]),
        std::array::from_fn(|j| c[j][2]),
    )
}

/// First and second derivatives along the arclength of panel values `v`, by finite differences
/// over five neighbouring panels of the same smooth piece (fourth order for the first
/// derivative on a smooth contour; one-sided stencils at the ends of a piece, three panels on
/// pieces too short for five).
pub fn tangential_derivatives(w: &WettedSurface, v: &[Real]) -> (Vec<Real>, Vec<Real>) {
    let n = w.len();
    let mut d1 = vec![0.0; n];
    let mut d2 = vec![0.0; n];
    for st in w.stencils.get_or_init(|| stencils(w)) {
        let idx = &st.idx[..st.len];
        d1[st.panel] = idx.iter().zip(&st.w1).map(|(&j, c)| c * v[j]).sum();
        d2[st.panel] = idx.iter().zip(&st.w2).map(|(&j, c)| c * v[j]).sum();
    }
    (d1, d2)
}

/// The finite-difference stencil of one panel: its neighbours and their weights for the first
/// and second derivatives along the arclength.
#[derive(Debug, Clone, PartialEq)]
pub struct Stencil {
    panel: usize,
    len: usize,
    idx: [usize; STENCIL],
    w1: [Real; STENCIL],
    w2: [Real; STENCIL],
}

/// Nodes of the widest finite-difference stencil.
const STENCIL: usize = 5;

/// The stencils of [`tangential_derivatives`] on `w` (none on pieces of fewer than three panels).
fn stencils(w: &WettedSurface) -> Vec<Stencil> {
    let n = w.len();
    let mut out = Vec::with_capacity(n);
    let closed_single = w.closed && w.pieces.len() == 1;
    let per: Real = if closed_single {
        w.panels.iter().map(|p| p.length).sum()
    } else {
        0.0
    };
    for r in &w.pieces {
        let len = r.end - r.start;
        let m = if closed_single || len >= 5 {
            5
        } else if len >= 3 {
            3
        } else {
            continue;
        };
        let half = m / 2;
        for i in r.clone() {
            let x0 = w.panels[i].s;
            let (mut idx, mut xs) = ([0; STENCIL], [0.0; STENCIL]);
            let start = if closed_single {
                0
            } else {
                i.saturating_sub(half).max(r.start).min(r.end - m)
            };
            for k in 0..m {
                let (j, s) = if closed_single {
                    let off = k as isize - half as isize;
                    let j = (i as isize + off).rem_euclid(n as isize) as usize;
                    let mut s = w.panels[j].s;
                    if off < 0 && j > i {
                        s -= per;
                    }
                    if off > 0 && j < i {
                        s += per;
                    }
                    (j, s)
                } else {
                    (start + k, w.panels[start + k].s)
                };
                idx[k] = j;
                xs[k] = s;
            }
            let (w1, w2) = fd_weights(x0, &xs[..m]);
            out.push(Stencil {
                panel: i,
                len: m,
                idx,
                w1,
                w2,
            });
        }
    }
    out
}

/// First and second derivatives of nodal values `v` along a line of ascending, distinct
/// positions `x`, by five-point finite differences (one-sided near the ends; three points on
/// lines of three or four nodes; zero on shorter lines).
pub fn line_derivatives(x: &[Real], v: &[Real]) -> (Vec<Real>, Vec<Real>) {
    let n = x.len();
    let mut d1 = vec![0.0; n];
    let mut d2 = vec![0.0; n];
    let m = if n >= 5 {
        5
    } else if n >= 3 {
        3
    } else {
        return (d1, d2);
    };
    for i in 0..n {
        let start = i.saturating_sub(m / 2).min(n - m);
        let (w1, w2) = fd_weights(x[i], &x[start..start + m]);
        d1[i] = (0..m).map(|k| w1[k] * v[start + k]).sum();
        d2[i] = (0..m).map(|k| w2[k] * v[start + k]).sum();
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fd_weights_are_exact_for_quartics() {
        let x = [0.0, 0.3, 0.7, 1.2, 1.5];
        let (w1, w2) = fd_weights(0.5, &x);
        let f = |x: Real| 1.0 + 2.0 * x - x * x + 0.5 * x.powi(3) - 0.25 * x.powi(4);
        let d1: Real = x.iter().zip(&w1).map(|(x, w)| w * f(*x)).sum();
        let d2: Real = x.iter().zip(&w2).map(|(x, w)| w * f(*x)).sum();
        let e1 = 2.0 - 2.0 * 0.5 + 1.5 * 0.25 - 0.125;
        let e2 = -2.0 + 3.0 * 0.5 - 3.0 * 0.25;
        assert!((d1 - e1).abs() < 1e-12, "{d1} {e1}");
        assert!((d2 - e2).abs() < 1e-11, "{d2} {e2}");
    }
}
