//! Ursell's multipole solution for the heave of a half-immersed circular cylinder in deep water
//! (F. Ursell, "On the heaving motion of a circular cylinder on the surface of a fluid", Q J
//! Mech Appl Math 2, 1949): the frequency-domain added mass and damping at any frequency, an
//! independent reference for the time-domain solver.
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
//! The complex coefficients make `dphi/dr = W cos theta` on r = a in the least-squares sense at
//! collocation points on the quarter circle (heave is symmetric), and the force is the integral
//! of the pressure `i sigma rho phi`. The series converges algebraically (the waterline corner):
//! at the paper's case (a = 10 m, sigma = 1.6 rad/s) 32 multipoles give the added mass to 3e-6 and
//! the damping to 5e-5 of the reference in `tests/data/paper-cases.json`.
#![allow(dead_code)]

use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::{FRAC_PI_2, PI};

type C = Complex<f64>;

/// Euler's constant.
const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

/// The exponential integral E1(z) by its power series (principal branch; `z` with a negative
/// zero imaginary part lies on the lower side of the cut), accurate for |z| up to about 15.
fn e1(z: C) -> C {
    let mut sum = C::new(0.0, 0.0);
    let mut term = C::new(1.0, 0.0);
    for n in 1..200 {
        term = -term * z / n as f64;
        let add = term / n as f64;
        sum += add;
        if add.norm() < 1e-18 * sum.norm().max(1.0) {
            break;
        }
    }
    -EULER_GAMMA - z.ln() - sum
}

/// The source's regular standing part and its irregular part at (x >= 0, y > 0), with their
/// gradients: (phi_s, d/dx, d/dy), (phi_c, d/dx, d/dy).
fn source(x: f64, y: f64, k: f64) -> ([f64; 3], [f64; 3]) {
    let e = (-k * y).exp();
    let (s, c) = (k * x).sin_cos();
    let phi_s = [PI * e * c, -PI * k * e * s, -PI * k * e * c];
    // -0.0 for x = 0: the lower side of E1's cut, the limit of x -> 0+.
    let z = C::new(-k * y, -(k * x));
    let f = z.exp() * e1(z);
    let fp = f - C::new(1.0, 0.0) / z;
    let phi_c = [
        PI * e * s - f.re,
        PI * k * e * c - (fp * C::new(0.0, -k)).re,
        -PI * k * e * s - (fp * -k).re,
    ];
    (phi_s, phi_c)
}

/// Added mass and damping over rho (m^2, m^2/s) of a half-immersed circle of radius `a` heaving
/// at `sigma` under gravity `g`, with `terms` multipoles and twice as many collocation points
/// per unknown pair.
pub fn heave(a: f64, sigma: f64, g: f64, terms: usize) -> (f64, f64) {
    let k = sigma * sigma / g;
    let ka = k * a;
    let points = 6 * terms + 8;
    let unknowns = 2 + 2 * terms;
    // Unknowns: c0 = p + i q, c_m = alpha_m + i beta_m; rows: real and imaginary parts of
    // dphi/dr - cos theta at each point (W = 1).
    let mut a_mat = DMatrix::<f64>::zeros(2 * points, unknowns);
    let mut rhs = DVector::<f64>::zeros(2 * points);
    for j in 0..points {
        let t = (j as f64 + 0.5) * FRAC_PI_2 / points as f64;
        let (st, ct) = t.sin_cos();
        let (ps, pc) = source(a * st, a * ct, k);
        let dr = |p: [f64; 3]| st * p[1] + ct * p[2];
        let (c, s) = (dr(pc), dr(ps));
        let (re, im) = (2 * j, 2 * j + 1);
        // (p + i q)(c - i s) = p c + q s + i (q c - p s).
        a_mat[(re, 0)] = c;
        a_mat[(re, 1)] = s;
        a_mat[(im, 0)] = -s;
        a_mat[(im, 1)] = c;
        for m in 1..=terms {
            let n = 2 * m;
            let f = -(n as f64 * (n as f64 * t).cos() + ka * ((n - 1) as f64 * t).cos()) / a;
            a_mat[(re, 1 + m)] = f;
            a_mat[(im, 1 + terms + m)] = f;
        }
        rhs[re] = ct;
    }
    let x = a_mat
        .svd(true, true)
        .solve(&rhs, 1e-14)
        .expect("the least-squares system has a solution");
    let c0 = C::new(x[0], x[1]);
    // P = integral of phi cos theta ds over the wetted half circle (twice the quarter), by the
    // Gauss-Legendre rule on panels of the quarter.
    let (gx, gw) = gauss_legendre_5();
    let panels = 64;
    let mut p = C::new(0.0, 0.0);
    for i in 0..panels {
        let h = FRAC_PI_2 / panels as f64;
        for (u, w) in gx.iter().zip(&gw) {
            let t = h * (i as f64 + 0.5 + 0.5 * u);
            let (st, ct) = t.sin_cos();
            let (ps, pc) = source(a * st, a * ct, k);
            let mut phi = c0 * C::new(pc[0], -ps[0]);
            for m in 1..=terms {
                let n = 2 * m;
                let f = (n as f64 * t).cos() + ka / (n - 1) as f64 * ((n - 1) as f64 * t).cos();
                phi += C::new(x[1 + m], x[1 + terms + m]) * f;
            }
            p += phi * (ct * 0.5 * h * w);
        }
    }
    p *= 2.0 * a;
    // F = -integral p n_y ds = -i sigma rho P = i sigma a33 - b33 per unit W.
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
