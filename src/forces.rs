//! Pressure integration over the wetted body: forces and moment per unit length, each split
//! into its parts, the impulsive added mass M* (eq. 27) and the memory force F* (eq. 28).
//!
//! `F_i = int p n_i dS`, `p = -rho (phi_t + |grad phi|^2 / 2 + g z)`, n into the body,
//! `n_i = (n_y, n_z, (r x n)_x)` with r from the body origin. A panel quantity v (phi_t,
//! |grad phi|^2, psi) is reconstructed on each panel as the quadratic
//! `v_m + v' (s - s_m) + v'' (s - s_m)^2 / 2` from the tangential derivatives of the panel
//! values, and `int (s - s_m)^k n_i dS` (k = 0, 1, 2) and the hydrostatic `int z n_i dS` are
//! integrated by Gauss quadrature over the panel's true shape.

use crate::body::tangential_derivatives;
use crate::geometry::WettedSurface;
use crate::math::{Real, Vec2, cross, gauss_legendre};

/// Panel integrals the force stage needs, for one geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceWeights {
    /// `int_panel (s - s_m)^k n_i ds` per panel, k = 0, 1, 2.
    pub normal: Vec<[[Real; 3]; 3]>,
    /// `int_S z n_i ds` over the whole wetted surface.
    pub z_normal: [Real; 3],
}

impl ForceWeights {
    /// Integrate over the panels of `w`, moments about `origin`.
    pub fn new(w: &WettedSurface, origin: Vec2) -> Self {
        static RULE: std::sync::OnceLock<(Vec<Real>, Vec<Real>)> = std::sync::OnceLock::new();
        let (gx, gw) = RULE.get_or_init(|| gauss_legendre(8));
        let mut normal = Vec::with_capacity(w.len());
        let mut z_normal = [0.0; 3];
        for p in &w.panels {
            let mut ni = [[0.0; 3]; 3];
            for ((q, n, ds), x) in p.quadrature(gx, gw).zip(gx) {
                let m = [n.x, n.y, cross(q - origin, n)];
                let off = (x - 0.5) * p.length;
                for k in 0..3 {
                    ni[0][k] += m[k] * ds;
                    ni[1][k] += off * m[k] * ds;
                    ni[2][k] += 0.5 * off * off * m[k] * ds;
                    z_normal[k] += q.y * m[k] * ds;
                }
            }
            normal.push(ni);
        }
        Self { normal, z_normal }
    }

    /// `-rho int v n_i dS` for panel values `v` on the wetted surface `w`.
    pub fn integrate(&self, rho: Real, w: &WettedSurface, v: &[Real]) -> [Real; 3] {
        let (d1, d2) = tangential_derivatives(w, v);
        let mut f = [0.0; 3];
        for (p, ni) in self.normal.iter().enumerate() {
            for k in 0..3 {
                f[k] -= rho * (v[p] * ni[0][k] + d1[p] * ni[1][k] + d2[p] * ni[2][k]);
            }
        }
        f
    }

    /// The hydrostatic part `-rho g int z n_i dS`.
    pub fn hydrostatic(&self, rho: Real, g: Real) -> [Real; 3] {
        self.z_normal.map(|v| -rho * g * v)
    }

    /// Submerged area `-int z n_z dS`.
    pub fn submerged_area(&self) -> Real {
        -self.z_normal[1]
    }
}

/// The impulsive added mass `M*_ij = rho int psi_j n_i dS`.
pub fn impulsive_added_mass(
    weights: &ForceWeights,
    w: &WettedSurface,
    rho: Real,
    psi: &[Vec<Real>; 3],
) -> [[Real; 3]; 3] {
    let mut m = [[0.0; 3]; 3];
    for (j, pj) in psi.iter().enumerate() {
        let f = weights.integrate(rho, w, pj);
        for i in 0..3 {
            m[i][j] = -f[i];
        }
    }
    m
}

/// The memory force of a rigid body in unbounded fluid from the fluid's impulse (Kirchhoff):
/// with the impulse `P = M* U` (linear part, earth axes) and `L` (its moment about the body
/// origin), the fluid acts on the body with `F = -dP/dt` and `M = -dL/dt - U x P`. `M*` turns
/// with the body, `dM*/dt = Omega (K M* - M* K)` with `K` the generator of the rotation, so
/// `F = -M* dU/dt + F*` with `F* = -(dM*/dt) U - (0, 0, U x P)`, returned here (the impulsive
/// part `-M* dU/dt` is not included, nor the hydrostatic force). `M*` is symmetrised first; then
/// `U . F* = -(1/2) U . (dM*/dt) U` exactly, and the kinetic energy of body and fluid
/// `(1/2) U (M + M*) U` is an invariant of the equations of motion.
///
/// For the exact potential this is the pressure integral of `-rho (phi_t^M + |grad phi|^2 / 2)`;
/// on panels the two differ by the discretisation error, and at a convex corner, where the
/// second derivatives of phi in the phi_t^M body condition are not integrable, by much more.
pub fn impulse_memory_force(mstar: &[[Real; 3]; 3], u: [Real; 3]) -> [Real; 3] {
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = 0.5 * (mstar[i][j] + mstar[j][i]);
        }
    }
    let omega = u[2];
    // (K M)_ij: rows (-M_1j, M_0j, 0); (M K)_ij: columns (M_i1, -M_i0, 0).
    let mut mdot = [[0.0; 3]; 3];
    for j in 0..3 {
        mdot[0][j] -= m[1][j];
        mdot[1][j] += m[0][j];
    }
    for row in 0..3 {
        mdot[row][0] -= m[row][1];
        mdot[row][1] += m[row][0];
    }
    let p = [0, 1].map(|i| (0..3).map(|j| m[i][j] * u[j]).sum::<Real>());
    let mut f = [0.0; 3];
    for i in 0..3 {
        f[i] = -omega * (0..3).map(|j| mdot[i][j] * u[j]).sum::<Real>();
    }
    f[2] -= u[0] * p[1] - u[1] * p[0];
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The impulse force of a turning, translating body does no work on the kinetic energy of
    /// body and fluid: `U . F* = -(1/2) U . (dM*/dt) U`.
    #[test]
    fn impulse_force_conserves_the_kinetic_energy() {
        let m = [[3.0, 0.4, -1.2], [0.5, 7.0, 0.3], [-1.0, 0.2, 40.0]];
        let u = [0.5, -0.3, 0.07];
        let f = impulse_memory_force(&m, u);
        // d/dt of (1/2) U M*(theta) U at fixed U, by differences of the turned matrix.
        let turned = |a: Real| {
            let (c, s) = (a.cos(), a.sin());
            let q = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
            let mut r = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    for k in 0..3 {
                        for l in 0..3 {
                            r[i][j] += q[i][k] * 0.5 * (m[k][l] + m[l][k]) * q[j][l];
                        }
                    }
                }
            }
            let mut e = 0.0;
            for i in 0..3 {
                for j in 0..3 {
                    e += 0.5 * u[i] * r[i][j] * u[j];
                }
            }
            e
        };
        let h = 1e-5;
        let de = (turned(h * u[2]) - turned(-h * u[2])) / (2.0 * h);
        let work: Real = (0..3).map(|i| u[i] * f[i]).sum();
        assert!((work + de).abs() < 1e-8 * de.abs().max(1.0), "{work} {de}");
        // Pure translation of a body with M* diagonal in its axes: no force, the Munk moment.
        let d = [[2.0, 0.0, 0.0], [0.0, 5.0, 0.0], [0.0, 0.0, 9.0]];
        assert_eq!(
            impulse_memory_force(&d, [0.4, 0.1, 0.0]),
            [0.0, 0.0, -0.4 * 0.5 + 0.1 * 0.8]
        );
    }
}
