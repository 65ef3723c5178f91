//! Free motions: the coupled equations of motion with the impulsive added mass on the left-hand
//! side (paper Sects. 2.2 and 2.4).
#![allow(clippy::needless_range_loop)]

use accpot::analysis::forced_coefficients;
use accpot::{Config, Dof, Inputs, MotionMode, SectionShape, Simulation};
use std::f64::consts::PI;

const RHO: f64 = 1025.0;
const G: f64 = 9.81;

fn free(shape: SectionShape, dof: Dof) -> Config {
    let mut c = Config::default();
    c.section.shape = shape;
    for m in c.motion.iter_mut() {
        m.mode = MotionMode::Fixed;
        m.amplitude = 0.0;
    }
    c.motion[dof.index()].mode = MotionMode::Free;
    c
}

#[test]
fn unbounded_circle_accelerates_at_f_over_total_mass() {
    // A circle in unbounded fluid pushed from rest by a constant force accelerates at exactly
    // F / (m + rho pi R^2), however light it is.
    for ratio in [1.0, 0.01] {
        let mut c = free(SectionShape::Circle, Dof::Sway);
        c.fluid.free_surface = false;
        let added = RHO * PI * 100.0;
        c.body.mass = ratio * added;
        let mut s = Simulation::new(c).unwrap();
        let f = 5.0e4;
        let mut i = Inputs::default();
        i.external[0] = f;
        s.set_inputs(i).unwrap();
        let m_star = s.outputs().impulsive_added_mass[0][0];
        let expected = f / (ratio * added + m_star);
        assert!((m_star / added - 1.0).abs() < 1e-4);
        for k in 1..=40 {
            s.step_to(k as f64 * 0.05).unwrap();
            let o = s.outputs();
            let a = o.acceleration[0];
            assert!(
                (a / expected - 1.0).abs() < 1e-9,
                "mass ratio {ratio}, step {k}: {a} vs {expected}"
            );
            let t = o.time;
            assert!((o.velocity[0] / (expected * t) - 1.0).abs() < 1e-9);
            assert!((o.position[0] / (0.5 * expected * t * t) - 1.0).abs() < 1e-9);
        }
    }
}

/// Natural period from upward zero crossings of the motion after the first one.
fn period_and_decay(t: &[f64], x: &[f64]) -> (f64, Vec<f64>) {
    let mut up = Vec::new();
    for k in 1..x.len() {
        if x[k - 1] < 0.0 && x[k] >= 0.0 {
            up.push(t[k - 1] + (t[k] - t[k - 1]) * (-x[k - 1]) / (x[k] - x[k - 1]));
        }
    }
    let mut peaks = Vec::new();
    for k in 1..x.len() - 1 {
        if x[k] > x[k - 1] && x[k] >= x[k + 1] && x[k] > 0.0 {
            peaks.push(x[k]);
        }
    }
    // The first cycle after release still carries the start (the impulsive response): use the
    // second.
    (up[2] - up[1], peaks)
}

/// Linear prediction of the natural frequency and damping ratio of one free degree of freedom
/// from the solver's own forced-motion coefficients: omega^2 (m + a(omega)) = c, with a and b
/// interpolated over a sweep of forced runs (amplitude 0.1 m, or 1 degree for roll).
fn predicted(shape: SectionShape, dof: Dof, m: f64, c: f64, sweep: &[f64; 3]) -> (f64, f64) {
    let i = dof.index();
    let mut a = Vec::new();
    let mut b = Vec::new();
    for &w in sweep {
        let mut cfg = Config::default();
        cfg.section.shape = shape;
        for d in cfg.motion.iter_mut() {
            d.mode = MotionMode::Fixed;
            d.amplitude = 0.0;
        }
        cfg.motion[i].mode = MotionMode::Harmonic;
        cfg.motion[i].frequency = w;
        cfg.motion[i].amplitude = if dof == Dof::Roll {
            1f64.to_radians()
        } else {
            0.1
        };
        let r = forced_coefficients(&cfg, dof, 7, 40).unwrap();
        a.push(r.added_mass[i]);
        b.push(r.damping[i]);
    }
    let interp = |v: &[f64], w: f64| {
        let k = if w < sweep[1] { 0 } else { 1 };
        v[k] + (v[k + 1] - v[k]) * (w - sweep[k]) / (sweep[k + 1] - sweep[k])
    };
    let mut wn = sweep[1];
    for _ in 0..100 {
        wn = (c / (m + interp(&a, wn))).sqrt();
    }
    let zeta = interp(&b, wn) / (2.0 * wn * (m + interp(&a, wn)));
    (wn, zeta)
}

/// The heave prediction: restoring rho g B.
fn predicted_heave(shape: SectionShape, m: f64, beam: f64, sweep: &[f64; 3]) -> (f64, f64) {
    predicted(shape, Dof::Heave, m, RHO * G * beam, sweep)
}

/// Period (second cycle) and positive peaks of a free decay of `dof` released from `offset`.
fn decay_of(mut c: Config, dof: Dof, offset: f64, dt: f64, steps: usize) -> (f64, Vec<f64>) {
    let i = dof.index();
    c.motion[i].initial_position = offset;
    c.solver.step = dt;
    let mut s = Simulation::new(c).unwrap();
    let (mut t, mut x) = (vec![0.0], vec![offset]);
    for k in 1..=steps {
        s.step_to(k as f64 * dt).unwrap();
        t.push(s.time());
        x.push(s.outputs().position[i]);
    }
    period_and_decay(&t, &x)
}

fn decay(shape: SectionShape, offset: f64, dt: f64, steps: usize) -> (f64, Vec<f64>) {
    decay_of(free(shape, Dof::Heave), Dof::Heave, offset, dt, steps)
}

#[test]
fn box_heave_decay_matches_the_linear_prediction() {
    let (wn, zeta) = predicted_heave(SectionShape::Box, RHO * 200.0, 20.0, &[0.60, 0.68, 0.76]);
    let (period, peaks) = decay(SectionShape::Box, 0.2, 0.1, 500);
    let predicted = 2.0 * PI / wn;
    let measured_zeta = (peaks[0] / peaks[2]).ln() / (4.0 * PI);
    println!(
        "box: natural period {period:.4} s, linear prediction {predicted:.4} s ({:+.2}%); damping ratio from the decay {measured_zeta:.5}, predicted {zeta:.5}",
        100.0 * (period / predicted - 1.0)
    );
    assert!(
        (period / predicted - 1.0).abs() < 0.02,
        "{period} vs {predicted}"
    );
    assert!(
        (measured_zeta / zeta - 1.0).abs() < 0.15,
        "{measured_zeta} vs {zeta}"
    );
}

#[test]
fn box_roll_decay_matches_the_linear_prediction() {
    // Box B = 20, T = 10, free in roll about the body origin (sway and heave held), neutrally
    // buoyant, centre of gravity 7 m below the waterline (GM = KB + BM - KG = 5 + 3.33 - 3),
    // radius of gyration 7 m, released at 5 degrees.
    let m = RHO * 200.0;
    let (zg, k) = (-7.0, 7.0);
    let mut c = free(SectionShape::Box, Dof::Roll);
    c.body.mass = m;
    c.body.inertia = m * k * k;
    c.body.cog_z = zg;
    // Restoring about the origin: the pressure part rho g (B^3/12 - A T/2) and the weight's
    // moment -m g z_G; inertia about the origin.
    let c44 = RHO * G * (20f64.powi(3) / 12.0 - 200.0 * 5.0) - m * G * zg;
    let i44 = m * (k * k + zg * zg);
    let (wn, zeta) = predicted(SectionShape::Box, Dof::Roll, i44, c44, &[0.55, 0.65, 0.75]);
    let (period, peaks) = decay_of(c, Dof::Roll, 5f64.to_radians(), 0.1, 400);
    let predicted = 2.0 * PI / wn;
    let measured_zeta = (peaks[0] / peaks[2]).ln() / (4.0 * PI);
    println!(
        "box roll: natural period {period:.4} s, linear prediction {predicted:.4} s ({:+.2}%); damping ratio from the decay {measured_zeta:.5}, predicted {zeta:.5}",
        100.0 * (period / predicted - 1.0)
    );
    assert!(
        (period / predicted - 1.0).abs() < 0.02,
        "{period} vs {predicted}"
    );
    assert!(
        (measured_zeta / zeta - 1.0).abs() < 0.15,
        "{measured_zeta} vs {zeta}"
    );
}

#[test]
fn semicircle_heave_decay() {
    // The semicircle is heavily damped (zeta about 0.16) and its added mass varies fast with
    // frequency, so its decay is not quite that of one oscillator (the first cycle, still carrying
    // the release, runs 4% short). Its second cycle converges with the length of the free surface,
    // although no wave reaches the beach within the decay (the heaving section's flux returns
    // through the free surface far out): the period is 1.11% below the single-frequency
    // prediction with 4 wavelengths, 2.5% with 8 (the default), 2.8% with 16 and 24. Checked: the
    // default against twice its length, and that converged period against the prediction, which
    // is off by those 2.8%.
    let (wn, zeta) = predicted_heave(
        SectionShape::Circle,
        RHO * 50.0 * PI,
        20.0,
        &[0.70, 0.80, 0.90],
    );
    let (period, peaks) = decay(SectionShape::Circle, 0.2, 0.1, 250);
    let mut long = free(SectionShape::Circle, Dof::Heave);
    long.mesh.fs_wavelengths *= 2.0;
    let (converged, _) = decay_of(long, Dof::Heave, 0.2, 0.1, 250);
    let predicted = 2.0 * PI / wn;
    println!(
        "semicircle: second period {period:.4} s, with twice the free surface {converged:.4} s ({:+.2}%), single-frequency prediction {predicted:.4} s ({:+.2}%), predicted damping ratio {zeta:.4}; peaks {peaks:?}",
        100.0 * (period / converged - 1.0),
        100.0 * (converged / predicted - 1.0)
    );
    assert!(
        (period / converged - 1.0).abs() < 0.005,
        "{period} vs {converged}"
    );
    assert!(
        (converged / predicted - 1.0).abs() < 0.03,
        "{converged} vs {predicted}"
    );
    assert!(peaks.windows(2).all(|w| w[1] < w[0]), "{peaks:?}");
}

#[test]
fn light_body_is_stable_only_with_the_coupled_formulation() {
    // A tethered buoy: m / M*33 = 0.01, held in equilibrium by a constant downward force,
    // released 0.1 m above it.
    let run = |explicit: bool| run_buoy(explicit, 0.01);
    let coupled = run(false).expect("the coupled formulation is stable");
    assert!(coupled <= 0.1 + 1e-9, "{coupled}");
    let naive = run(true);
    println!("coupled: largest |heave| {coupled:.4} m; explicit: {naive:?}");
    assert!(
        naive.is_err(),
        "the naive explicit coupling should diverge: {naive:?}"
    );
}

#[test]
fn explicit_coupling_needs_a_body_heavier_than_its_added_mass() {
    // The naive coupling feeds -M* a_(n-1) back as a force on m alone: the error grows by
    // -M*/m per step, so it is stable only for m > M*; the coupled one is stable for every ratio.
    for (ratio, stable) in [(0.5, false), (0.9, false), (1.2, true), (2.0, true)] {
        let r = run_buoy(true, ratio);
        println!("explicit, m / M*33 = {ratio}: {r:?}");
        assert_eq!(r.is_ok(), stable, "mass ratio {ratio}: {r:?}");
        assert!(
            run_buoy(false, ratio).is_ok(),
            "coupled, mass ratio {ratio}"
        );
    }
}

fn run_buoy(explicit: bool, ratio: f64) -> Result<f64, String> {
    let mut c = free(SectionShape::Circle, Dof::Heave);
    let m33 = 0.5 * RHO * PI * 100.0;
    c.body.mass = ratio * m33;
    c.motion[1].initial_position = 0.1;
    let mut s = Simulation::new(c).map_err(|e| e.to_string())?;
    s.set_explicit_coupling(explicit);
    let mut i = Inputs::default();
    i.external[1] = ratio * m33 * G - RHO * G * 50.0 * PI;
    s.set_inputs(i).map_err(|e| e.to_string())?;
    let mut largest: f64 = 0.0;
    for k in 1..=200 {
        s.step_to(k as f64 * 0.05).map_err(|e| e.to_string())?;
        largest = largest.max(s.outputs().position[1].abs());
        if largest.is_nan() || largest > 1.0 {
            return Err(format!("diverged at step {k}"));
        }
    }
    Ok(largest)
}

#[test]
fn kirchhoff_box_keeps_its_energy() {
    // The box 30 m x 20 m in unbounded fluid, free in sway, heave and roll with initial
    // velocities in all three, neutrally buoyant, centre of gravity at the centroid (the body
    // origin), no load: the Munk moment makes it tumble (more than two radians in 50 s), and the
    // kinetic energy of body and fluid, (1/2) U (M + M*) U = (1/2) U M U + (1/2) rho oint phi
    // dphi/dn, stays constant. Measured largest drift: 4.7e-7 at the default step over 1000
    // steps (1.2e-7 at half the step, second order in the step; the same at 300 and 600 panels);
    // with the pressure integral of phi_t^M and |grad phi|^2 / 2 as the memory force instead,
    // 8e-2 to 9e-2 at every step and panel count (the corners).
    let mut c = Config::default();
    c.section.shape = SectionShape::Box;
    c.section.beam = 30.0;
    c.fluid.free_surface = false;
    let v0 = [0.5, 0.3, 0.05];
    for i in 0..3 {
        c.motion[i].mode = MotionMode::Free;
        c.motion[i].amplitude = 0.0;
        c.motion[i].initial_velocity = v0[i];
    }
    let dt = 0.05;
    c.solver.step = dt;
    let mut s = Simulation::new(c).unwrap();
    let rb = s.rigid_body_properties();
    assert_eq!(rb.cog, accpot::math::Vec2::zeros());
    let energy = |s: &Simulation| {
        let o = s.outputs();
        let (m, _) = rb.mass_matrix(o.position[2]);
        let mut e = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                e += 0.5 * o.velocity[i] * (m[i][j] + o.impulsive_added_mass[i][j]) * o.velocity[j];
            }
        }
        e
    };
    let e0 = energy(&s);
    let mut drift: f64 = 0.0;
    for k in 1..=1000 {
        s.step_to(k as f64 * dt).unwrap();
        drift = drift.max((energy(&s) / e0 - 1.0).abs());
    }
    let o = s.outputs();
    println!(
        "after {} s: position {:?}, velocity {:?}, largest energy drift {drift:.2e}",
        o.time, o.position, o.velocity
    );
    assert!(
        o.position[2].abs() > 2.0,
        "the box tumbles: {:?}",
        o.position
    );
    assert!(drift < 1e-6, "{drift}");
}
