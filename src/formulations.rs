//! The phi_t formulations of the paper (Sects. 2.3 and 3), each evaluated from its own original
//! boundary condition (Sect. 4: "the original boundary conditions are used, even if they had been
//! proven equivalent"), and first-order backward differencing of phi for comparison.
//!
//! | formulation | unknown of the second problem | body condition (memory part) | free-surface value |
//! |---|---|---|---|
//! | `bandyk` | phi_t | eq. (21), curvilinear second derivatives | `-g zeta - nu phi` |
//! | `wu` | phi_t | eq. (29): `-U . d(grad phi)/dn + Omega . d(r x (U - grad phi))/dn` | same |
//! | `kang` | `d^B phi / dt = phi_t + V . grad phi` | eq. (32): `-n . (Omega x U)` | `phi_t + V . grad phi` |
//! | `tanizawa` | phi_t | eq. (34) with `1/R = kappa` | same as bandyk |
//! | `cointe` | phi_t | eq. (36), (s, n) components | same as bandyk |
//! | `backward_difference` | (phi^n - phi^{n-1}) / dt on the body | bandyk's, for the free-surface stepping only | same as bandyk |
//!
//! The Cartesian formulations (Wu, Tanizawa) need the Hessian `H` of phi on the body. It comes
//! from the same curvilinear data as eq. (18) (see [`crate::body`]): in the (t, n) frame of a
//! panel, `t.H.n = d phi_n/ds + kappa phi_s`, `n.H.n = -(phi_ss - kappa phi_n)`,
//! `t.H.t = -n.H.n` (Laplace), with `d phi_n/ds = Omega - kappa V_s` from the body condition.
//! So every formulation sees the same discrete derivatives; the terms are combined as each
//! original condition combines them.
//!
//! Kang's problem is posed for the time derivative following the body, `chi = d^B phi/dt`,
//! whose value on the free surface is `phi_t + V(x) . grad phi` with `V(x) = U + Omega x (x -
//! origin)` the velocity of the body frame at the free-surface node: the free-surface conditions
//! resolved in the body frame. After the solve, `phi_t = chi - V . grad phi` on the body, and the
//! free-surface stepping needs `(phi_t)_z = chi_z - d/dz (V . grad phi)
//! = chi_z + Omega phi_y - V_y (phi_z)_y + V_z phi_yy` on z = 0, with the y derivatives by finite
//! differences along the nodes. `V` grows linearly with the distance from the body when the body
//! rolls; this is where the formulation degrades (Sect. 3.2).
//!
//! Backward differencing: `phi_t = (phi^n(x) - phi^{n-1}(x)) / dt` at the same earth point `x`,
//! with `phi^{n-1}` carried from the previous collocation point to the current one by the
//! gradient correction `grad phi^{n-1} . (x^n - x^{n-1})` (Sect. 4.3). Panel `i` of one step
//! corresponds to panel `i` of the previous one (the panel counts per smooth piece are fixed).
//! The first step has no history and uses the solved (bandyk) phi_t. Only the body pressure is
//! differenced; the free-surface stepping keeps the solved phi_t.

use crate::body::{BodyFlow, Kinematics, line_derivatives, memory_neumann_bandyk};
use crate::config::Formulation;
use crate::error::{Error, Result};
use crate::geometry::{FreeSurfaceGrid, WettedSurface};
use crate::math::{Real, Vec2, cross, rot90};

/// The two independent components of the Hessian of phi at panel `i` in its (t, n) frame:
/// `(t.H.n, n.H.n)`; `t.H.t = -n.H.n`.
pub fn hessian_tn(w: &WettedSurface, k: &Kinematics, f: &BodyFlow, i: usize) -> (Real, Real) {
    let p = &w.panels[i];
    let vs = k.point_velocity(p.mid).dot(&p.t);
    let dphin_ds = k.omega - p.kappa * vs;
    (
        dphin_ds + p.kappa * f.phi_s[i],
        -(f.phi_ss[i] - p.kappa * f.phi_n[i]),
    )
}

/// `H n` (= `d(grad phi)/dn`) at panel `i`, earth axes.
pub fn hessian_normal(w: &WettedSurface, k: &Kinematics, f: &BodyFlow, i: usize) -> Vec2 {
    let p = &w.panels[i];
    let (htn, hnn) = hessian_tn(w, k, f, i);
    p.t * htn + p.n * hnn
}

/// Wu & Eatock Taylor, eq. (29) without the acceleration term:
/// `-U . d(grad phi)/dn + Omega . d(r x (U - grad phi))/dn`, with
/// `d(r x a)/dn = n x a + r x da/dn` and `d(grad phi)/dn = H n`.
pub fn memory_neumann_wu(w: &WettedSurface, k: &Kinematics, f: &BodyFlow) -> Vec<Real> {
    (0..w.len())
        .map(|i| {
            let p = &w.panels[i];
            let r = p.mid - k.origin;
            let hn = hessian_normal(w, k, f, i);
            let rel = k.u - f.gradient(w, i);
            // d/dn (r x (U - grad phi)) = n x (U - grad phi) + r x (0 - H n).
            let d_moment = cross(p.n, rel) - cross(r, hn);
            -k.u.dot(&hn) + k.omega * d_moment
        })
        .collect()
}

/// Tanizawa, eq. (34) without the acceleration term:
/// `(Omega x n) . (U - grad phi + V*) + |V*|^2 / R - n . grad(|grad phi|^2 / 2)`, with the
/// relative velocity `V* = U + Omega x r - grad phi`, `1/R = kappa` (positive with the centre in
/// the body) and `n . grad(|grad phi|^2/2) = grad phi . H n`.
pub fn memory_neumann_tanizawa(w: &WettedSurface, k: &Kinematics, f: &BodyFlow) -> Vec<Real> {
    (0..w.len())
        .map(|i| {
            let p = &w.panels[i];
            let grad = f.gradient(w, i);
            let vstar = k.point_velocity(p.mid) - grad;
            let omega_n = rot90(p.n) * k.omega;
            let hn = hessian_normal(w, k, f, i);
            omega_n.dot(&(k.u - grad + vstar)) + p.kappa * vstar.norm_squared() - grad.dot(&hn)
        })
        .collect()
}

/// Cointe et al. / van Daalen, eq. (36) without the acceleration term, in (s, n) components:
/// `-(Omega x n) . (Omega x r) + Omega_1 (v_s - phi_s) - (phi_s / R + phi_sn) v_s
/// + (phi_ss - phi_n / R) v_n`, with `phi_sn = d phi_n/ds = Omega - kappa v_s` and `1/R = kappa`.
///
/// The paper's `Omega_1 (v_s - phi_s)` is `(Omega x n) . (V - grad phi)`; `Omega x n` is
/// tangential, and with this crate's orientation (`n = e_x x t`) it equals `-Omega t`, so the
/// term is written `-Omega (v_s - phi_s)` here.
///
/// The curvature must be continuous on the wetted contour: a wetted surface with corners (the
/// box, offsets with chines) is rejected.
pub fn memory_neumann_cointe(w: &WettedSurface, k: &Kinematics, f: &BodyFlow) -> Result<Vec<Real>> {
    if w.pieces.len() > 1 {
        return Err(Error::parameter(
            "solver.formulation",
            "cointe",
            &format!(
                "the curvilinear formulation (eq. 36) needs the radius of curvature everywhere on the wetted surface, and this section's wetted contour has {} corners where it is singular: use bandyk, wu or tanizawa for sections with corners (box, chined offsets)",
                w.pieces.len() - 1
            ),
        ));
    }
    Ok((0..w.len())
        .map(|i| {
            let p = &w.panels[i];
            let r = p.mid - k.origin;
            let v = k.point_velocity(p.mid);
            let (vs, vn) = (v.dot(&p.t), v.dot(&p.n));
            let (ps, pn, pss) = (f.phi_s[i], f.phi_n[i], f.phi_ss[i]);
            let kappa = p.kappa;
            let omega_n_s = -k.omega; // (Omega x n) . t
            let omega_r_s = k.omega * cross(r, p.t); // (Omega x r) . t
            let phi_sn = k.omega - kappa * vs;
            -omega_n_s * omega_r_s + omega_n_s * (vs - ps) - (kappa * ps + phi_sn) * vs
                + (pss - kappa * pn) * vn
        })
        .collect())
}

/// Kang, eq. (32) without the acceleration term: `-n . (Omega x U)`, the body condition of
/// `d^B phi / dt`.
pub fn memory_neumann_kang(w: &WettedSurface, k: &Kinematics) -> Vec<Real> {
    w.panels
        .iter()
        .map(|p| -(rot90(k.u) * k.omega).dot(&p.n))
        .collect()
}

/// Neumann data of the memory part of the second problem (phi_t, or `d^B phi/dt` for Kang) on
/// the panels of `w` under `formulation`. Backward differencing uses bandyk's, for the
/// free-surface stepping.
pub fn memory_neumann(
    formulation: Formulation,
    w: &WettedSurface,
    k: &Kinematics,
    f: &BodyFlow,
) -> Result<Vec<Real>> {
    match formulation {
        Formulation::Bandyk | Formulation::BackwardDifference => Ok(memory_neumann_bandyk(w, k, f)),
        Formulation::Wu => Ok(memory_neumann_wu(w, k, f)),
        Formulation::Tanizawa => Ok(memory_neumann_tanizawa(w, k, f)),
        Formulation::Cointe => memory_neumann_cointe(w, k, f),
        Formulation::Kang => Ok(memory_neumann_kang(w, k)),
    }
}

/// grad phi = (phi_y, phi_z) at the free-surface nodes: phi_z from the phi problem, phi_y by
/// finite differences of the nodal phi along each side of the body; also `(phi_z)_y` and
/// `phi_yy`.
fn free_surface_gradients(
    fs: &FreeSurfaceGrid,
    phi: &[Real],
    phi_z: &[Real],
) -> (Vec<Real>, Vec<Real>, Vec<Real>) {
    let n = fs.len();
    let mut py = vec![0.0; n];
    let mut pyy = vec![0.0; n];
    let mut pzy = vec![0.0; n];
    let sides = if fs.gap {
        [0..fs.split, fs.split..n]
    } else {
        [0..n, n..n]
    };
    for r in sides {
        let x = &fs.y[r.clone()];
        let (d1, d2) = line_derivatives(x, &phi[r.clone()]);
        let (e1, _) = line_derivatives(x, &phi_z[r.clone()]);
        py[r.clone()].copy_from_slice(&d1);
        pyy[r.clone()].copy_from_slice(&d2);
        pzy[r].copy_from_slice(&e1);
    }
    (py, pyy, pzy)
}

/// Velocity of the body frame at the free-surface node `k` (on z = 0).
fn frame_velocity(fs: &FreeSurfaceGrid, k: &Kinematics, node: usize) -> Vec2 {
    k.point_velocity(Vec2::new(fs.y[node], 0.0))
}

/// Kang: turn the free-surface value of phi_t into that of `d^B phi/dt = phi_t + V . grad phi`.
pub fn kang_free_surface_value(
    fs: &FreeSurfaceGrid,
    k: &Kinematics,
    phi: &[Real],
    phi_z: &[Real],
    value: &mut [Real],
) {
    let (py, _, _) = free_surface_gradients(fs, phi, phi_z);
    for (m, v) in value.iter_mut().enumerate() {
        let vel = frame_velocity(fs, k, m);
        *v += vel.x * py[m] + vel.y * phi_z[m];
    }
}

/// Kang: `V . grad phi` on the body panels, to subtract from `d^B phi/dt` for phi_t.
pub fn kang_body_convection(w: &WettedSurface, k: &Kinematics, f: &BodyFlow) -> Vec<Real> {
    (0..w.len())
        .map(|i| k.point_velocity(w.panels[i].mid).dot(&f.gradient(w, i)))
        .collect()
}

/// Kang: turn `(d^B phi/dt)_z` on the free surface into `(phi_t)_z`, in place:
/// `(phi_t)_z = chi_z + Omega phi_y - V_y (phi_z)_y + V_z phi_yy`.
pub fn kang_free_surface_dz(
    fs: &FreeSurfaceGrid,
    k: &Kinematics,
    phi: &[Real],
    phi_z: &[Real],
    chi_z: &mut [Real],
) {
    let (py, pyy, pzy) = free_surface_gradients(fs, phi, phi_z);
    for (m, c) in chi_z.iter_mut().enumerate() {
        let vel = frame_velocity(fs, k, m);
        *c += k.omega * py[m] - vel.x * pzy[m] + vel.y * pyy[m];
    }
}

/// phi, its gradient and the collocation points on the body at one time.
#[derive(Debug, Clone, PartialEq)]
struct Snapshot {
    time: Real,
    mids: Vec<Vec2>,
    phi: Vec<Real>,
    grad: Vec<Vec2>,
}

/// The body history that backward differencing needs: the last accepted time and the latest
/// evaluation.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct History {
    previous: Option<Snapshot>,
    current: Option<Snapshot>,
}

impl History {
    /// Record the evaluation of phi on the body at `time` and return the backward difference
    /// `(phi^n - phi^{n-1}) / dt` on the panels, with phi^{n-1} moved to the current collocation
    /// points by its gradient, or `None` when there is no earlier time (the first step).
    ///
    /// Several evaluations at the same time (the predictor-corrector) replace each other; the
    /// last one at a time becomes the history when a later time is evaluated. A time earlier
    /// than the recorded one (after a failed step or a restored state) discards the history.
    pub fn backward_difference(
        &mut self,
        time: Real,
        w: &WettedSurface,
        f: &BodyFlow,
    ) -> Option<Vec<Real>> {
        let eps = 1e-12 * (1.0 + time.abs());
        if let Some(c) = &self.current {
            if c.time < time - eps {
                self.previous = self.current.take();
            } else if c.time > time + eps {
                self.previous = None;
                self.current = None;
            }
        }
        if self.previous.as_ref().is_some_and(|p| p.time >= time - eps) {
            self.previous = None;
        }
        let now = Snapshot {
            time,
            mids: w.panels.iter().map(|p| p.mid).collect(),
            phi: f.phi.clone(),
            grad: (0..w.len()).map(|i| f.gradient(w, i)).collect(),
        };
        let out = self.previous.as_ref().map(|p| {
            let dt = time - p.time;
            (0..now.phi.len())
                .map(|i| {
                    let x = now.mids[i];
                    let j = if p.phi.len() == now.phi.len() {
                        i
                    } else {
                        (0..p.mids.len())
                            .min_by(|&a, &b| {
                                (p.mids[a] - x)
                                    .norm_squared()
                                    .total_cmp(&(p.mids[b] - x).norm_squared())
                            })
                            .expect("a previous panel")
                    };
                    let old = p.phi[j] + p.grad[j].dot(&(x - p.mids[j]));
                    (now.phi[i] - old) / dt
                })
                .collect()
        });
        self.current = Some(now);
        out
    }
}
