//! The steady response of the free semicircle in heave to a harmonic external force against
//! linear theory with Ursell's added mass and damping (`tests/support/ursell.rs`): the
//! free-motion path (eqs. 11-12 with M* on the left-hand side, the memory force, the body's
//! time integration) against an independent reference, where `tests/free_motion.rs` compares
//! free decays with the solver's own forced-motion coefficients.

#[path = "support/e1.rs"]
mod e1;
#[path = "support/ursell.rs"]
mod ursell;

use accpot::analysis::first_harmonic;
use accpot::motion::ramp;
use accpot::{Config, Dof, Inputs, MotionMode, Simulation};
use std::f64::consts::PI;

const RHO: f64 = 1025.0;
const G: f64 = 9.81;
const RADIUS: f64 = 10.0;
/// The force's start-up ramp: about four natural periods (7.3 s), so that the free oscillation
/// it starts is small, and has decayed (damping ratio about 0.16) when the analysis begins.
const RAMP: f64 = 30.0;
/// Time from the end of the ramp to the analysed window (the last three periods).
const SETTLE: f64 = 45.0;

/// The mass per unit length of the neutrally buoyant semicircle over rho.
fn mass() -> f64 {
    0.5 * PI * RADIUS * RADIUS
}

/// Linear theory: `(m + a) x'' + b x' + c x = f sin(sigma t)` with Ursell's a(sigma), b(sigma),
/// c = rho g B, in steady state: x = X_s sin(sigma t) + X_c cos(sigma t); (X_s, X_c).
fn linear(sigma: f64, f: f64) -> (f64, f64) {
    let (a, b) = ursell::heave(RADIUS, sigma, G, 32);
    let k = RHO * (G * 2.0 * RADIUS - sigma * sigma * (mass() + a));
    let d = RHO * sigma * b;
    let den = k * k + d * d;
    (f * k / den, -f * d / den)
}

/// The force amplitude that moves the body by 0.1 m at `sigma` in linear theory.
fn force_for_a_tenth_of_a_metre(sigma: f64) -> f64 {
    let (xs, xc) = linear(sigma, 1.0);
    0.1 / xs.hypot(xc)
}

/// The time-domain response (X_s, X_c) to `f0 sin(sigma t)` (ramped over RAMP), as a host
/// drives the FMU: `nt` communication steps a period, equal to the solver's steps, the force
/// held over each at its value at the step's middle; the heave's first harmonic over three
/// periods from RAMP + SETTLE.
fn time_domain(sigma: f64, f0: f64, nt: usize) -> (f64, f64) {
    let mut c = Config::default();
    for m in c.motion.iter_mut() {
        m.mode = MotionMode::Fixed;
        m.amplitude = 0.0;
    }
    c.motion[Dof::Heave.index()].mode = MotionMode::Free;
    // The free surface sized for the radiated waves, those of the force.
    c.mesh.wave_frequency = sigma;
    let period = 2.0 * PI / sigma;
    let h = period / nt as f64;
    c.solver.step = h;
    let start = ((RAMP + SETTLE) / period).ceil() as usize;
    let mut s = Simulation::new(c).unwrap();
    let (mut t, mut x) = (vec![0.0], vec![0.0]);
    for k in 0..nt * (start + 3) {
        let tm = (k as f64 + 0.5) * h;
        let mut inputs = Inputs::default();
        inputs.external[Dof::Heave.index()] = f0 * ramp(tm, RAMP).0 * (sigma * tm).sin();
        s.set_inputs(inputs).unwrap();
        s.step_to((k + 1) as f64 * h).unwrap();
        t.push(s.time());
        x.push(s.outputs().position[Dof::Heave.index()]);
    }
    first_harmonic(&t, &x, sigma, 0.0, start as f64 * period, 3)
}

/// The relative amplitude error and the phase error (rad) of the time-domain response at
/// `sigma` with `nt` steps a period against linear theory for the force it applied: a force held
/// over each step at its midpoint value has the first harmonic `sinc(sigma h / 2)` of the
/// sine's, in phase with it.
fn response_error(sigma: f64, nt: usize) -> (f64, f64) {
    let f0 = force_for_a_tenth_of_a_metre(sigma);
    let (xs, xc) = time_domain(sigma, f0, nt);
    let q = PI / nt as f64;
    let (ls, lc) = linear(sigma, f0 * q.sin() / q);
    let (amplitude, phase) = (xs.hypot(xc), xc.atan2(xs));
    let (l_amplitude, l_phase) = (ls.hypot(lc), lc.atan2(ls));
    let (ea, ep) = (amplitude / l_amplitude - 1.0, phase - l_phase);
    println!(
        "sigma {sigma} rad/s, {nt} steps a period: amplitude {amplitude:.6} m (linear theory {l_amplitude:.6}, {:+.3}%), phase {phase:.5} rad (linear theory {l_phase:.5}, {ep:+.2e})",
        100.0 * ea
    );
    (ea, ep)
}

/// Below the natural frequency (about 0.88 rad/s) and near it, at 50 steps a period: the
/// amplitude within 0.3% and the phase within 6e-3 rad (observed +0.228%, -1.35e-3 rad at 0.6;
/// +0.160%, -4.70e-3 rad at 0.85 rad/s); at 100 steps a period the errors are a quarter of that
/// or less (+0.029%, -1.19e-3 rad at 0.85 rad/s; +0.058%, -4.0e-4 at 0.6): second order in the
/// step, that of the body's time integration (its velocity by the trapezoidal rule,
/// docs/method.md), where the forced motions' free surface converges at fourth order.
#[test]
fn free_heave_response_up_to_resonance_matches_linear_theory() {
    for sigma in [0.6, 0.85] {
        let (ea, ep) = response_error(sigma, 50);
        assert!(
            ea.abs() < 3e-3 && ep.abs() < 6e-3,
            "sigma {sigma}: {ea} {ep}"
        );
        let (fa, fp) = response_error(sigma, 100);
        assert!(
            fa.abs() < 0.3 * ea.abs() && fp.abs() < 0.3 * ep.abs(),
            "sigma {sigma}: {fa} {fp} at 100 steps a period after {ea} {ep} at 50"
        );
    }
}

/// Above the natural frequency, at 50 steps a period: the amplitude within 0.3% and the phase
/// within 6e-3 rad (observed -0.240%, -1.43e-3 rad at 1.1; -0.072%, -4.5e-5 rad at 1.6 rad/s).
#[test]
fn free_heave_response_above_resonance_matches_linear_theory() {
    for sigma in [1.1, 1.6] {
        let (ea, ep) = response_error(sigma, 50);
        assert!(
            ea.abs() < 3e-3 && ep.abs() < 6e-3,
            "sigma {sigma}: {ea} {ep}"
        );
    }
}
