//! Ursell's multipole solution for the heave of a half-immersed circular cylinder in deep water
//! (F. Ursell, "On the heaving motion of a circular cylinder on the surface of a fluid", Q J
//! Mech Appl Math 2, 1949), and its antisymmetric counterpart for sway: the frequency-domain
//! added mass and damping at any frequency, an independent reference for the time-domain
//! solver.
//!
//! Axes of this file only: x horizontal, y positive downwards, fluid y > 0, polar angle theta
//! from the downward vertical (x = r sin theta, y = r cos theta); time factor e^{-i sigma t};
//! K = sigma^2 / g. The potential of a heave velocity W (downwards) is a wave source at the
//! centre and wave-free multipoles,
//!
//! ```text
//! phi = c0 (phi_c - i phi_s) + sum_m c_m [ (a/r)^2m cos 2m theta + Ka/(2m-1) (a/r)^(2m-1) cos (2m-1) theta ],
//! phi_s = pi e^{-Ky} cos Kx,   phi_c = pi e^{-Ky} sin K|x| - Re[e^z E1(z)],   z = -K (y + i|x|),
//! ```
//!
//! every term satisfying K phi + phi_y = 0 on y = 0; `phi_c - i phi_s` radiates outgoing waves.
//! In sway (velocity U along +x) the wave term is the source's x-derivative, a horizontal wave
//! dipole, and the multipoles are `(a/r)^(2m+1) sin (2m+1) theta + Ka/(2m) (a/r)^2m sin 2m theta`.
//! The complex coefficients make `dphi/dr = W cos theta` (`U sin theta`) on r = a in the
//! least-squares sense at collocation points on the quarter circle (the problems are symmetric
//! and antisymmetric), and the force is the integral of the pressure `i sigma rho phi`. The
//! series converges algebraically with the number of multipoles: at the paper's case (a = 10 m,
//! sigma = 1.6 rad/s) 32 give a33 to 1.8e-6, b33 to 3.7e-5, a22 to 2.3e-5 and b22 to 2.2e-5 of the
//! reference in `tests/data/paper-cases.json`.
#![allow(dead_code)]

use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::{FRAC_PI_2, PI};

type C = Complex<f64>;

use super::e1::e1;

/// The symmetric (heave) or antisymmetric (sway) problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Heave: a wave source and the multipoles of even order.
    Heave,
    /// Sway: a horizontal wave dipole (the source's x-derivative) and those of odd order.
    Sway,
}

/// The wave term's irregular part (`c`) and regular part (`s`) at (x >= 0, y > 0), each as
/// (value, d/dx, d/dy): the source `phi_c`, `phi_s` for heave, their x-derivatives for sway.
fn wave(mode: Mode, x: f64, y: f64, k: f64) -> ([f64; 3], [f64; 3]) {
    let e = PI * (-k * y).exp();
    let (s, c) = (k * x).sin_cos();
    // -0.0 for x = 0: the lower side of E1's cut, the limit of x -> 0+.
    let z = C::new(-k * y, -(k * x));
    let f = z.exp() * e1(z);
    let fp = f - C::new(1.0, 0.0) / z;
    match mode {
        Mode::Heave => (
            [
                e * s - f.re,
                k * e * c - (fp * C::new(0.0, -k)).re,
                -k * e * s + k * fp.re,
            ],
            [e * c, -k * e * s, -k * e * c],
        ),
        Mode::Sway => {
            let fpp = fp + C::new(1.0, 0.0) / (z * z);
            let k2 = k * k;
            (
                [
                    k * e * c - (fp * C::new(0.0, -k)).re,
                    -k2 * e * s + k2 * fpp.re,
                    -k2 * e * c - (fpp * C::new(0.0, k2)).re,
                ],
                [-k * e * s, -k2 * e * c, k2 * e * s],
            )
        }
    }
}

/// Multipole `m` (from 1) on r = a at angle `t`: (value, d/dr).
fn multipole(mode: Mode, m: usize, ka: f64, a: f64, t: f64) -> (f64, f64) {
    let (n, l) = match mode {
        Mode::Heave => (2 * m, 2 * m - 1),
        Mode::Sway => (2 * m + 1, 2 * m),
    };
    let (nf, lf) = (n as f64, l as f64);
    let trig = |q: f64| match mode {
        Mode::Heave => q.cos(),
        Mode::Sway => q.sin(),
    };
    (
        trig(nf * t) + ka / lf * trig(lf * t),
        -(nf * trig(nf * t) + ka * trig(lf * t)) / a,
    )
}

/// Added mass and damping over rho (m^2, m^2/s) of a half-immersed circle of radius `a` heaving
/// at `sigma` under gravity `g`, with `terms` multipoles.
pub fn heave(a: f64, sigma: f64, g: f64, terms: usize) -> (f64, f64) {
    solve(Mode::Heave, a, sigma, g, terms)
}

/// The same in sway.
pub fn sway(a: f64, sigma: f64, g: f64, terms: usize) -> (f64, f64) {
    solve(Mode::Sway, a, sigma, g, terms)
}

/// The least-squares solution with `terms` multipoles and `6 terms + 8` collocation points on
/// the quarter circle, then the force.
fn solve(mode: Mode, a: f64, sigma: f64, g: f64, terms: usize) -> (f64, f64) {
    let k = sigma * sigma / g;
    let ka = k * a;
    let points = 6 * terms + 8;
    let unknowns = 2 + 2 * terms;
    // The body's normal velocity per unit velocity: cos theta in heave, sin theta in sway.
    let normal = |t: f64| match mode {
        Mode::Heave => t.cos(),
        Mode::Sway => t.sin(),
    };
    // Unknowns: c0 = p + i q, c_m = alpha_m + i beta_m; rows: real and imaginary parts of
    // dphi/dr - normal velocity at each point (unit velocity).
    let mut a_mat = DMatrix::<f64>::zeros(2 * points, unknowns);
    let mut rhs = DVector::<f64>::zeros(2 * points);
    for j in 0..points {
        let t = (j as f64 + 0.5) * FRAC_PI_2 / points as f64;
        let (st, ct) = t.sin_cos();
        let (pc, ps) = wave(mode, a * st, a * ct, k);
        let dr = |p: [f64; 3]| st * p[1] + ct * p[2];
        let (c, s) = (dr(pc), dr(ps));
        let (re, im) = (2 * j, 2 * j + 1);
        // (p + i q)(c - i s) = p c + q s + i (q c - p s).
        a_mat[(re, 0)] = c;
        a_mat[(re, 1)] = s;
        a_mat[(im, 0)] = -s;
        a_mat[(im, 1)] = c;
        for m in 1..=terms {
            let f = multipole(mode, m, ka, a, t).1;
            a_mat[(re, 1 + m)] = f;
            a_mat[(im, 1 + terms + m)] = f;
        }
        rhs[re] = normal(t);
    }
    let x = a_mat
        .svd(true, true)
        .solve(&rhs, 1e-14)
        .expect("the least-squares system has a solution");
    let c0 = C::new(x[0], x[1]);
    // P = integral of phi times the normal's component over the wetted half circle (twice the
    // quarter), by the Gauss-Legendre rule on panels of the quarter.
    let (gx, gw) = gauss_legendre_5();
    let panels = 64;
    let mut p = C::new(0.0, 0.0);
    for i in 0..panels {
        let h = FRAC_PI_2 / panels as f64;
        for (u, w) in gx.iter().zip(&gw) {
            let t = h * (i as f64 + 0.5 + 0.5 * u);
            let (st, ct) = t.sin_cos();
            let (pc, ps) = wave(mode, a * st, a * ct, k);
            let mut phi = c0 * C::new(pc[0], -ps[0]);
            for m in 1..=terms {
                phi += C::new(x[1 + m], x[1 + terms + m]) * multipole(mode, m, ka, a, t).0;
            }
            p += phi * (normal(t) * 0.5 * h * w);
        }
    }
    p *= 2.0 * a;
    // F = -integral p n ds = -i sigma rho P = i sigma a - b per unit velocity.
    (-p.re, -sigma * p.im)
}

/// The five-point Gauss-Legendre rule on [-1, 1].
fn gauss_legendre_5() -> ([f64; 5], [f64; 5]) {
    let a = (5.0 - 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0;
    let b = (5.0 + 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0;
    let wa = (322.0 + 13.0 * 70f64.sqrt()) / 900.0;
    let wb = (322.0 - 13.0 * 70f64.sqrt()) / 900.0;
    ([-b, -a, 0.0, a, b], [wb, wa, 128.0 / 225.0, wa, wb])
}
