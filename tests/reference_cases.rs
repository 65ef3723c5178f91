//! Forced motions of the paper's free-surface sections (Sect. 4.2) at sigma = 1.6 rad/s against
//! the independent frequency-domain reference (`tests/data/paper-cases.json`), at the default
//! settings, plus mesh convergence, the energy flux of the radiated waves and the symmetries.
#![allow(clippy::needless_range_loop)]

#[path = "support/forced.rs"]
mod forced;

use accpot::analysis::{ANALYSIS_PERIODS, Coefficients, first_harmonic, forced_coefficients};
use accpot::demo::reference;
use accpot::{Config, Dof, SectionShape};
use std::f64::consts::PI;

const SIGMA: f64 = 1.6;

fn config(shape: SectionShape, dof: Dof) -> Config {
    forced::config(shape, dof, SIGMA)
}

fn run(shape: SectionShape, dof: Dof) -> Coefficients {
    forced_coefficients(&config(shape, dof), dof, 7, 50).unwrap()
}

/// Check the forced column against the reference: 2% on added mass, 3% on damping, for every
/// entry the reference gives as non-zero; entries zero by symmetry must vanish.
fn check(name: &str, c: &Coefficients, j: usize) {
    let rho = 1025.0;
    let diag = reference(name, j, j).unwrap();
    for i in 0..3 {
        let (a_ref, b_ref) = reference(name, i, j).unwrap();
        let (a, b) = (c.added_mass[i] / rho, c.damping[i] / rho);
        println!(
            "{name} {i}{j}: a = {a:.5} (ref {a_ref:.5}, {:+.3}%), b = {b:.5} (ref {b_ref:.5}, {:+.3}%)",
            100.0 * (a / a_ref - 1.0),
            100.0 * (b / b_ref - 1.0)
        );
        if a_ref == 0.0 {
            // Zero by symmetry in linear theory. The body-exact run at 0.1 m keeps a
            // second-order part (the heave force of a swaying section is even in the sway) whose
            // slow start-up transient leaks into the first harmonic: for the box's a32, -2.2e-3,
            // +3.3e-3, -2.2e-3 of a22 analysing periods 5-7, 8-10, 11-13 (half of that at 0.05 m);
            // `symmetry_zeros_vanish_in_the_linear_limit` checks the linear limit.
            assert!(a.abs() < 4e-3 * diag.0.abs(), "{name} a{i}{j} = {a}");
            assert!(b.abs() < 4e-3 * diag.1.abs(), "{name} b{i}{j} = {b}");
            continue;
        }
        assert!(
            (a / a_ref - 1.0).abs() < 0.02,
            "{name} a{i}{j} = {a} vs {a_ref}"
        );
        assert!(
            (b / b_ref - 1.0).abs() < 0.03,
            "{name} b{i}{j} = {b} vs {b_ref}"
        );
    }
}

#[test]
fn semicircle_sway() {
    check("semicircle", &run(SectionShape::Circle, Dof::Sway), 0);
}

/// The first free-surface node a quarter of the near spacing from the waterline (the default)
/// against half of it: half a spacing leaves a first-order error in the sway added mass and the
/// heave damping (+0.55% and +0.77% at the default mesh, docs/method.md).
#[test]
fn first_node_clearance() {
    let (a_ref, _) = reference("semicircle", 0, 0).unwrap();
    let (_, b_ref) = reference("semicircle", 1, 1).unwrap();
    let near = |c: &Config| {
        let lambda = 2.0 * PI * c.fluid.gravity / (SIGMA * SIGMA);
        lambda / c.mesh.fs_nodes_per_wavelength / c.mesh.fs_refinement
    };
    let mut errors = Vec::new();
    for half in [false, true] {
        let mut sway = config(SectionShape::Circle, Dof::Sway);
        let mut heave = config(SectionShape::Circle, Dof::Heave);
        if half {
            sway.mesh.fs_clearance = 0.5 * near(&sway);
            heave.mesh.fs_clearance = 0.5 * near(&heave);
        }
        let a = forced_coefficients(&sway, Dof::Sway, 7, 50)
            .unwrap()
            .added_mass[0]
            / 1025.0;
        let b = forced_coefficients(&heave, Dof::Heave, 7, 50)
            .unwrap()
            .damping[1]
            / 1025.0;
        let e = (a / a_ref - 1.0, b / b_ref - 1.0);
        println!(
            "first node at h/{}: a22 {:+.3e}, b33 {:+.3e}",
            if half { 2 } else { 4 },
            e.0,
            e.1
        );
        errors.push(e);
    }
    assert!(
        errors[0].0.abs() < 1e-3 && errors[0].1.abs() < 3e-3,
        "{errors:?}"
    );
    assert!(errors[1].0 > 3e-3 && errors[1].1 > 5e-3, "{errors:?}");
}

#[test]
fn semicircle_heave() {
    check("semicircle", &run(SectionShape::Circle, Dof::Heave), 1);
}

#[test]
fn semicircle_roll_is_zero() {
    // Roll about the centre of a circle moves no fluid: every coefficient vanishes.
    let c = run(SectionShape::Circle, Dof::Roll);
    for i in 0..3 {
        assert!(c.added_mass[i].abs() < 1e-6, "a{i}4 = {}", c.added_mass[i]);
        assert!(c.damping[i].abs() < 1e-6, "b{i}4 = {}", c.damping[i]);
    }
}

#[test]
fn box_sway_and_roll_are_symmetric() {
    let sway = run(SectionShape::Box, Dof::Sway);
    let roll = run(SectionShape::Box, Dof::Roll);
    check("box", &sway, 0);
    check("box", &roll, 2);
    // a24 = a42 and b24 = b42.
    let (a24, a42) = (roll.added_mass[0], sway.added_mass[2]);
    let (b24, b42) = (roll.damping[0], sway.damping[2]);
    println!("a24 = {a24:.6e}, a42 = {a42:.6e}; b24 = {b24:.6e}, b42 = {b42:.6e}");
    assert!((a24 / a42 - 1.0).abs() < 0.01, "a24 {a24} a42 {a42}");
    assert!((b24 / b42 - 1.0).abs() < 0.01, "b24 {b24} b42 {b42}");
}

#[test]
fn box_heave() {
    check("box", &run(SectionShape::Box, Dof::Heave), 1);
}

#[test]
fn heave_converges_with_the_mesh() {
    let (a_ref, b_ref) = reference("semicircle", 1, 1).unwrap();
    let mut errors = Vec::new();
    for (panels, npl, refine) in [(100, 20.0, 8.0), (150, 25.0, 10.0), (300, 40.0, 12.0)] {
        let mut c = config(SectionShape::Circle, Dof::Heave);
        c.mesh.body_panels = panels;
        c.mesh.fs_nodes_per_wavelength = npl;
        c.mesh.fs_refinement = refine;
        let r = forced_coefficients(&c, Dof::Heave, 7, 60).unwrap();
        let ea = (r.added_mass[1] / 1025.0 / a_ref - 1.0).abs();
        let eb = (r.damping[1] / 1025.0 / b_ref - 1.0).abs();
        println!("{panels} panels, {npl} nodes per wavelength: |error| a33 {ea:.2e}, b33 {eb:.2e}");
        errors.push(eb);
    }
    assert!(errors[2] < errors[1] && errors[1] < errors[0], "{errors:?}");
}

#[test]
fn damping_matches_radiated_energy_flux() {
    // Deep water, both sides: b = rho g^2 (A_left^2 + A_right^2) / (2 sigma^3 X^2).
    let mut c = config(SectionShape::Box, Dof::Sway);
    c.probes = [-60.0, -45.0, 45.0, 60.0];
    let periods = 16;
    let r = forced_coefficients(&c, Dof::Sway, periods, 50).unwrap();
    let t: Vec<f64> = r.series.iter().map(|o| o.time).collect();
    let t0 = (periods - ANALYSIS_PERIODS) as f64 * 2.0 * PI / SIGMA;
    let amp = |k: usize| {
        let z: Vec<f64> = r.series.iter().map(|o| o.probe_elevation[k]).collect();
        let (s, c) = first_harmonic(&t, &z, SIGMA, 0.0, t0, ANALYSIS_PERIODS);
        (s * s + c * c).sqrt()
    };
    let g = 9.81;
    let x = 0.1;
    for (l, rr) in [(0, 3), (1, 2)] {
        let (al, ar) = (amp(l), amp(rr));
        let b_flux = 1025.0 * g * g * (al * al + ar * ar) / (2.0 * SIGMA.powi(3) * x * x);
        let b = r.damping[0];
        println!(
            "probes {l},{rr}: A = {al:.5}, {ar:.5} m; b22 from waves {b_flux:.5e}, from forces {b:.5e}"
        );
        assert!((b_flux / b - 1.0).abs() < 0.03, "{b_flux} vs {b}");
    }
}

#[test]
fn symmetry_zeros_vanish_in_the_linear_limit() {
    // The heave force of a swaying symmetric section is even in the sway: its first harmonic is a
    // second-order (transient) effect that must shrink in proportion to the amplitude, leaving
    // nothing of an asymmetric discretisation.
    for shape in [SectionShape::Circle, SectionShape::Box] {
        let mut rel = Vec::new();
        for amp in [1e-4, 1e-6] {
            let mut c = config(shape, Dof::Sway);
            c.motion[0].amplitude = amp;
            let r = forced_coefficients(&c, Dof::Sway, 6, 40).unwrap();
            let ra = (r.added_mass[1] / r.added_mass[0]).abs();
            let rb = (r.damping[1] / r.damping[0]).abs();
            println!("{shape:?} amplitude {amp:e}: |a32/a22| = {ra:.2e}, |b32/b22| = {rb:.2e}");
            rel.push(ra.max(rb));
        }
        assert!(rel[1] < 1e-7, "{shape:?}: {rel:?}");
        assert!(
            rel[1] < rel[0] / 50.0,
            "{shape:?}: not proportional to the amplitude: {rel:?}"
        );
    }
}

/// The radiated wave of a heaving section, fitted to the first-harmonic free-surface elevation
/// of the last of `periods` periods over three wavelengths from 35 m out (right side): outgoing and
/// incoming waves plus an algebraic near field, `Z(y) = c1 e^{iky} + c2 e^{-iky} + sum_n
/// d_n (ky)^-n`, n = 2..4. Returns (damping over rho from the energy flux of both sides,
/// incoming / outgoing amplitude, relative residual of the fit).
fn radiated_heave_wave(shape: SectionShape, periods: usize) -> (f64, f64, f64) {
    use nalgebra::{Complex, DMatrix, DVector};
    let c = config(shape, Dof::Heave);
    let (g, amp) = (c.fluid.gravity, c.motion[Dof::Heave.index()].amplitude);
    let mut sim = accpot::Simulation::new(c).unwrap();
    let n = 20;
    let dt = 2.0 * PI / SIGMA / n as f64;
    let nodes = sim.free_surface().y.len();
    let mut z = vec![Complex::new(0.0, 0.0); nodes];
    for k in 1..=periods * n {
        let t = k as f64 * dt;
        sim.step_to(t).unwrap();
        if k > (periods - 1) * n {
            let (zeta, _) = sim.free_surface_state();
            for (zi, v) in z.iter_mut().zip(zeta) {
                *zi +=
                    Complex::new(v * (SIGMA * t).cos(), v * (SIGMA * t).sin()) * (2.0 / n as f64);
            }
        }
    }
    let fs = sim.free_surface();
    let k = SIGMA * SIGMA / g;
    let rows: Vec<usize> = (0..nodes)
        .filter(|&i| fs.y[i] > 35.0 && fs.y[i] < 35.0 + 3.0 * 2.0 * PI / k && fs.nu[i] == 0.0)
        .collect();
    let a = DMatrix::from_fn(rows.len(), 5, |r, j| {
        let ky = k * fs.y[rows[r]];
        match j {
            0 => Complex::new(0.0, ky).exp(),
            1 => Complex::new(0.0, -ky).exp(),
            _ => Complex::new(ky.powi(-(j as i32)), 0.0),
        }
    });
    let b = DVector::from_fn(rows.len(), |r, _| z[rows[r]]);
    let x = a.clone().svd(true, true).solve(&b, 1e-14).unwrap();
    let residual = (&a * &x - &b).norm() / b.norm();
    let out = x[0].norm();
    let damping = g * g * out * out / (SIGMA.powi(3) * amp * amp);
    (damping, x[1].norm() / out, residual)
}

#[test]
fn heave_damping_matches_the_fitted_radiated_wave() {
    // The damping of the box in heave is 1/650 of its in-phase force, and the radiated wave is a
    // small remainder next to the body's algebraic near field: the energy flux of the fitted wave
    // checks it independently of the force (the first free-surface node at half a spacing gave
    // +5.7% here, first order in the spacing; docs/method.md). The fit takes three wavelengths
    // from 35 m out after 50 periods, when the start-up's slower components, which come back
    // from the beach, have left them (after 30 periods the fit residual was still 1.3e-3). The
    // incoming wave is what the beach reflects: 5.6e-6 (box) and 5.0e-6 (semicircle) of the
    // outgoing one with the smoothstep profile, 1.8e-3 and 2.0e-3 with a cosine profile.
    for (shape, name, tol) in [
        (SectionShape::Box, "box", 0.01),
        (SectionShape::Circle, "semicircle", 0.005),
    ] {
        let (_, b_ref) = reference(name, 1, 1).unwrap();
        let (b, refl, res) = radiated_heave_wave(shape, 50);
        println!(
            "{name}: b33 from the radiated wave {b:.5} (ref {b_ref:.5}, {:+.3}%), incoming / outgoing {refl:.2e}, fit residual {res:.1e}",
            100.0 * (b / b_ref - 1.0)
        );
        assert!(
            res < 1e-3,
            "{name}: the fit does not describe the free surface: {res}"
        );
        assert!(refl < 5e-5, "{name}: the beach reflects {refl}");
        assert!((b / b_ref - 1.0).abs() < tol, "{name}: {b} vs {b_ref}");
    }
}
