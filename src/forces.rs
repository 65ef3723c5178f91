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
        let (gx, gw) = gauss_legendre(8);
        let mut normal = Vec::with_capacity(w.len());
        let mut z_normal = [0.0; 3];
        for p in &w.panels {
            let mut ni = [[0.0; 3]; 3];
            for ((q, n, ds), x) in p.quadrature(&gx, &gw).into_iter().zip(&gx) {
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
