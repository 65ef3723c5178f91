//! The Tables 1-2 harness (paper Sect. 4.1): circle R = 10 m in unbounded fluid, sway with
//! V = cos t, optionally a rotation Omega = dOmega/dt = 1 (which does not disturb the flow about
//! a circle). Shared by `tests/formulations_tables.rs` and `examples/tables.rs`.
#![allow(dead_code)]

use accpot::Formulation;
use accpot::body::{BodyFlow, Kinematics, acceleration_neumann, modes, phi_neumann};
use accpot::bvp::{Bvp, FreeSurfaceBlock};
use accpot::forces::{ForceWeights, impulsive_added_mass};
use accpot::formulations::{kang_body_convection, memory_neumann};
use accpot::geometry::{FreeSurfaceGrid, Pose, Section, WettedSurface};
use accpot::math::{Real, Vec2, rot90};
use std::f64::consts::PI;

/// Radius \[m].
pub const R: Real = 10.0;
/// The times of the tables.
pub const TIMES: [Real; 3] = [0.0, PI / 4.0, PI / 2.0];
/// The formulations with a body condition (backward differencing has none at one instant).
pub const FORMULATIONS: [Formulation; 5] = [
    Formulation::Bandyk,
    Formulation::Wu,
    Formulation::Kang,
    Formulation::Tanizawa,
    Formulation::Cointe,
];

/// RMS error, eq. (41).
pub fn rms(x: &[Real], exact: &[Real]) -> Real {
    let n = x.len() as Real;
    (x.iter()
        .zip(exact)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<Real>()
        / n)
        .sqrt()
}

/// `max - min` of `v`.
pub fn range(v: &[Real]) -> Real {
    let (lo, hi) = v
        .iter()
        .fold((Real::INFINITY, Real::NEG_INFINITY), |(l, h), v| {
            (l.min(*v), h.max(*v))
        });
    hi - lo
}

/// Normalised RMS error of eqs. (41)-(42).
pub fn nrms(x: &[Real], exact: &[Real]) -> Real {
    rms(x, exact) / range(exact)
}

/// The closed circle with `n` panels.
pub fn circle(n: usize) -> WettedSurface {
    let s = Section::circle(R, 0.0);
    let pose = Pose {
        origin: Vec2::zeros(),
        angle: 0.0,
    };
    let plan = WettedSurface::plan(&s, &pose, false, n).unwrap();
    WettedSurface::build(&s, &pose, false, &plan, n).unwrap()
}

/// Sway with V = cos t, and optionally Omega = dOmega/dt = 1.
pub fn kinematics(t: Real, rotation: bool) -> Kinematics {
    let w = if rotation { 1.0 } else { 0.0 };
    Kinematics {
        origin: Vec2::zeros(),
        angle: 0.0,
        u: Vec2::new(t.cos(), 0.0),
        omega: w,
        udot: Vec2::new(-t.sin(), 0.0),
        omegadot: w,
    }
}

/// The analytic flow of eq. (39) at a point: (grad phi, H) with H = [[a, b], [b, -a]].
fn analytic_derivatives(v: Real, x: Vec2) -> (Vec2, Real, Real) {
    // w(zeta) = -V R^2 / zeta, zeta = y + i z; w' = phi_y - i phi_z, w'' = phi_yy - i phi_yz.
    let (y, z) = (x.x, x.y);
    let r2 = y * y + z * z;
    // 1/zeta^2 and 1/zeta^3.
    let (re2, im2) = ((y * y - z * z) / (r2 * r2), (-2.0 * y * z) / (r2 * r2));
    let (re3, im3) = ((y * re2 + z * im2) / r2, (y * im2 - z * re2) / r2);
    let w1 = (v * R * R * re2, v * R * R * im2);
    let w2 = (-2.0 * v * R * R * re3, -2.0 * v * R * R * im3);
    (Vec2::new(w1.0, -w1.1), w2.0, -w2.1)
}

/// Analytic phi with its arclength derivatives, n . grad phi_t, phi_t and the right-hand side of
/// `formulation`'s second problem (n . grad (d^B phi/dt) for Kang).
pub fn analytic(
    w: &WettedSurface,
    k: &Kinematics,
    t: Real,
    formulation: Formulation,
) -> (BodyFlow, Vec<Real>, Vec<Real>) {
    let v = t.cos();
    let vd = -t.sin();
    let th: Vec<Real> = w.panels.iter().map(|p| p.mid.y.atan2(p.mid.x)).collect();
    let flow = BodyFlow {
        phi: th.iter().map(|t| -v * R * t.cos()).collect(),
        phi_n: th.iter().map(|t| -v * t.cos()).collect(),
        phi_s: th.iter().map(|t| v * t.sin()).collect(),
        phi_ss: th.iter().map(|t| v * t.cos() / R).collect(),
    };
    let phi_t = th
        .iter()
        .map(|t| -vd * R * t.cos() - v * v * (2.0 * t).cos())
        .collect();
    let rhs = w
        .panels
        .iter()
        .zip(&th)
        .map(|(p, t)| {
            let phi_nt = -vd * t.cos() - 2.0 * v * v * (2.0 * t).cos() / R;
            if formulation == Formulation::Kang {
                // n . grad(phi_t + V . grad phi) = n . grad phi_t + n . H V + (Omega x n) . grad phi.
                let (grad, a, b) = analytic_derivatives(v, p.mid);
                let vel = k.point_velocity(p.mid);
                let hv = Vec2::new(a * vel.x + b * vel.y, b * vel.x - a * vel.y);
                phi_nt + p.n.dot(&hv) + (rot90(p.n) * k.omega).dot(&grad)
            } else {
                phi_nt
            }
        })
        .collect();
    (flow, rhs, phi_t)
}

/// One column of the tables.
#[derive(Debug, Clone, Copy)]
pub struct Row {
    /// nRMS of the right-hand side from the analytic phi.
    pub rhs_error: Real,
    /// nRMS of the solved phi_t (phi solved, derivatives from the panels).
    pub phi_t_error: Real,
    /// a'22 from the impulsive potential (eq. 27).
    pub a22: Real,
    /// a'32 from the impulsive potential.
    pub a32: Real,
    /// a'22 from the solved phi_t divided by the acceleration (None where it is zero).
    pub a22_phi_t: Option<Real>,
}

fn rhs_of(f: Formulation, w: &WettedSurface, k: &Kinematics, flow: &BodyFlow) -> Vec<Real> {
    let mem = memory_neumann(f, w, k, flow).unwrap();
    let acc = acceleration_neumann(w, k);
    mem.iter().zip(&acc).map(|(a, b)| a + b).collect()
}

/// The figures of one formulation with `n` panels at time `t`.
pub fn row(f: Formulation, n: usize, t: Real, rotation: bool) -> Row {
    let w = circle(n);
    let k = kinematics(t, rotation);
    let (exact_flow, exact_rhs, exact_phi_t) = analytic(&w, &k, t, f);
    // Normalised by the range of n . grad phi_t for every formulation: Kang's right-hand side
    // n . (dU/dt + dOmega/dt x r - Omega x U) vanishes identically at t = 0 without rotation.
    let (_, exact_phi_nt, _) = analytic(&w, &k, t, Formulation::Bandyk);
    let rhs_error = rms(&rhs_of(f, &w, &k, &exact_flow), &exact_rhs) / range(&exact_phi_nt);
    let fs = FreeSurfaceGrid::empty();
    let block = FreeSurfaceBlock::new(&fs);
    let bvp = Bvp::new(&w, &fs, &block).unwrap();
    let b = phi_neumann(&w, &k);
    let sol = bvp.solve(&[&b], &[None]).unwrap().pop().unwrap();
    let flow = BodyFlow::new(&w, sol.body, b);
    let rhs = rhs_of(f, &w, &k, &flow);
    let md: Vec<[Real; 3]> = w.panels.iter().map(|p| modes(p, k.origin)).collect();
    let cols: Vec<Vec<Real>> = (0..3).map(|i| md.iter().map(|m| m[i]).collect()).collect();
    let sols = bvp
        .solve(
            &[&rhs, &cols[0], &cols[1], &cols[2]],
            &[None, None, None, None],
        )
        .unwrap();
    let mut phi_t = sols[0].body.clone();
    if f == Formulation::Kang {
        for (x, c) in phi_t.iter_mut().zip(kang_body_convection(&w, &k, &flow)) {
            *x -= c;
        }
    }
    let rho = 1025.0;
    let scale = rho * PI * R * R;
    let weights = ForceWeights::new(&w, k.origin);
    let psi = [
        sols[1].body.clone(),
        sols[2].body.clone(),
        sols[3].body.clone(),
    ];
    let m = impulsive_added_mass(&weights, &w, rho, &psi);
    let force = weights.integrate(rho, &w, &phi_t);
    let a22_phi_t = (k.udot.x.abs() > 0.1).then(|| -force[0] / (scale * k.udot.x));
    Row {
        rhs_error,
        phi_t_error: nrms(&phi_t, &exact_phi_t),
        a22: m[0][0] / scale,
        a32: m[1][0] / scale,
        a22_phi_t,
    }
}
