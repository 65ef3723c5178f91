//! Steps beyond the explicit free-surface limit (the Newton iteration with the frozen Jacobian,
//! `src/implicit.rs`) and the automatic default step: the same coefficients as fine fixed-point
//! steps, no growth over a long run at a step far beyond the limit, and the step rules.

use accpot::analysis::forced_coefficients;
use accpot::{Config, Dof, ErrorKind, Simulation};
use std::f64::consts::PI;

const SIGMA: f64 = 1.6;

fn period() -> f64 {
    2.0 * PI / SIGMA
}

#[test]
fn the_default_step_is_twenty_per_period_and_beyond_the_explicit_limit() {
    let s = Simulation::new(Config::default()).unwrap();
    let h = s.step();
    assert!((h - period() / 20.0).abs() < 1e-12, "{h}");
    assert!(h > s.stable_step(), "{h} {}", s.stable_step());
    assert!(s.newton_steps());
    // Steps computed as differences of growing times differ in their last bits; they share one
    // Jacobian (a coarse grid, 2000 steps to t = 393 s).
    let mut c = Config::default();
    c.mesh.body_panels = 40;
    c.mesh.fs_nodes_per_wavelength = 10.0;
    let mut coarse = Simulation::new(c).unwrap();
    assert!(coarse.newton_steps());
    let hc = coarse.step();
    let distinct: std::collections::BTreeSet<u64> = (1..=2000)
        .map(|k| (k as f64 * hc - (k - 1) as f64 * hc).to_bits())
        .collect();
    for k in 1..=2000 {
        coarse.step_to(k as f64 * hc).unwrap();
    }
    println!(
        "{} distinct step lengths, {} Jacobian(s)",
        distinct.len(),
        coarse.free_surface_jacobians()
    );
    assert!(distinct.len() > 1);
    assert_eq!(coarse.free_surface_jacobians(), 1);
}

#[test]
fn equal_communication_steps_stay_single_internal_steps_at_large_times() {
    // A master stepping by `solver.step` to growing times: each communication step is one
    // internal step, also where the times' round-off exceeds 1e-12 of the step (beyond about
    // t = 4000 s at 0.2 s, where every other one used to be split into two half steps). The
    // unbounded fluid keeps the 30000 steps (5900 s) cheap.
    let mut c = Config::default();
    c.fluid.free_surface = false;
    c.mesh.body_panels = 16;
    let mut s = Simulation::new(c).unwrap();
    let h = s.step();
    let n = 30_000;
    for k in 1..=n {
        s.step_to(k as f64 * h).unwrap();
    }
    assert!(s.time() > 4000.0);
    assert_eq!(
        s.profile().steps,
        n as u64,
        "internal steps for {n} communication steps"
    );
    // A communication step longer than `solver.step` by more than round-off is still split.
    let t = s.time();
    s.step_to(t + h * (1.0 + 1e-9)).unwrap();
    assert_eq!(s.profile().steps, n as u64 + 2);
}

#[test]
fn heave_coefficients_beyond_the_explicit_limit_equal_those_of_fine_steps() {
    let c = Config::default();
    let fine = forced_coefficients(&c, Dof::Heave, 7, 80).unwrap();
    let limit = Simulation::new(c.clone()).unwrap().stable_step();
    for (nt, tol_a, tol_b) in [(20, 1e-4, 2e-4), (12, 1e-4, 1e-3)] {
        assert!(period() / nt as f64 > limit, "NT {nt} is beyond the limit");
        let r = forced_coefficients(&c, Dof::Heave, 7, nt).unwrap();
        let da = r.added_mass[1] / fine.added_mass[1] - 1.0;
        let db = r.damping[1] / fine.damping[1] - 1.0;
        println!(
            "NT {nt} (step {:.3} s, explicit limit {limit:.3} s) against NT 80: a33 {da:+.2e}, b33 {db:+.2e}",
            period() / nt as f64
        );
        assert!(da.abs() < tol_a && db.abs() < tol_b, "NT {nt}: {da} {db}");
    }
}

#[test]
fn a_step_far_beyond_the_explicit_limit_stays_bounded_over_many_periods() {
    // T/8 = 3.35 times the explicit limit, 90 periods: the heave force amplitude of the last
    // period equals that of period 60 (the start-up transient, and its reflection from the
    // beach eight wavelengths out, which returns around period 32, have decayed by then, as at
    // fine steps; the fixed-point iteration is unstable beyond omega h = 2.07).
    let mut c = Config::default();
    c.solver.step = period() / 8.0;
    let mut s = Simulation::new(c).unwrap();
    assert!(s.step() > 3.0 * s.stable_step());
    let mut amp = Vec::new();
    let mut f = Vec::new();
    let mut top: f64 = 0.0;
    for k in 1..=90 * 8 {
        s.step_to(k as f64 * period() / 8.0).unwrap();
        f.push(s.outputs().force_total[1]);
        let (zeta, _) = s.free_surface_state();
        top = top.max(zeta.iter().fold(0.0, |m: f64, z| m.max(z.abs())));
        if k % 8 == 0 {
            // First harmonic over the period.
            let (mut a, mut b) = (0.0, 0.0);
            for (j, v) in f.iter().enumerate() {
                let w = 2.0 * PI * (j + 1) as f64 / 8.0;
                a += v * w.cos();
                b += v * w.sin();
            }
            amp.push(2.0 / 8.0 * a.hypot(b));
            f.clear();
        }
    }
    let change = amp[89] / amp[59] - 1.0;
    println!(
        "T/8: heave force amplitude period 10 {:.6e}, 30 {:.6e}, 40 {:.6e}, 60 {:.6e}, 90 {:.6e} (90 against 60: {change:+.2e}); largest elevation {top:.4} m",
        amp[9], amp[29], amp[39], amp[59], amp[89]
    );
    assert!(change.abs() < 1e-4, "{change}");
    assert!(top < 0.2, "{top}");
}

#[test]
fn too_few_steps_per_period_are_refused_naming_the_limit() {
    let mut c = Config::default();
    c.solver.step = period() / 4.0;
    let e = Simulation::new(c).expect_err("4 steps a period");
    assert_eq!(e.kind(), ErrorKind::InvalidParameter);
    let m = e.to_string();
    assert!(
        m.contains("solver.step") && m.contains("at least 5 steps"),
        "{m}"
    );
    let mut c = Config::default();
    c.solver.step = period() / 5.0 * (1.0 - 1e-9);
    assert!(Simulation::new(c).is_ok());
}

#[test]
fn unbounded_fluid_takes_twenty_steps_per_forcing_period() {
    let mut c = Config::default();
    c.fluid.free_surface = false;
    let s = Simulation::new(c).unwrap();
    assert!((s.step() - period() / 20.0).abs() < 1e-12, "{}", s.step());
}

#[test]
fn a_released_box_decays_for_300_seconds_at_the_default_step() {
    // Free heave of the box B = 20 m, T = 10 m from 0.2 m at the automatic step (20 per natural
    // period). The short waves of the release run into the beach, where they become grid-scale
    // while they are damped; that must not be taken for an instability (it was, at t = 190 s).
    let mut c = Config::default();
    c.section.shape = accpot::SectionShape::Box;
    c.motion[1].mode = accpot::MotionMode::Free;
    c.motion[1].initial_position = 0.2;
    let mut s = Simulation::new(c).unwrap();
    let h = s.step();
    let mut peak = [0.0f64; 3];
    let n = (300.0 / h).ceil() as usize;
    for k in 1..=n {
        let t = k as f64 * h;
        s.step_to(t).unwrap();
        let x = s.outputs().position[1].abs();
        let w = if t < 60.0 {
            0
        } else if t < 240.0 {
            1
        } else {
            2
        };
        peak[w] = peak[w].max(x);
    }
    println!(
        "step {h:.3} s: largest heave before 60 s {:.4} m, 60-240 s {:.2e} m, after 240 s {:.2e} m",
        peak[0], peak[1], peak[2]
    );
    assert!(peak[2] < peak[1] && peak[1] < 0.05 * peak[0], "{peak:?}");
}

#[test]
fn varying_steps_build_few_jacobians_and_restore_bit_for_bit() {
    // An adaptive master's communication steps, a different length every step: the Jacobians of
    // a few ladder lengths instead of one a step, and a state saved half way and restored into
    // a fresh simulation continues with the same bits (the step chosen after the restore
    // depends on the length of the step before it, which the state keeps).
    let mut c = Config::default();
    c.mesh.body_panels = 40;
    c.mesh.fs_nodes_per_wavelength = 10.0;
    let mut s = Simulation::new(c.clone()).unwrap();
    let h = 0.4 * s.step();
    let times: Vec<f64> = (0..160)
        .scan(0.0, |t, k| {
            *t += h * (1.0 + 0.08 * (0.9 * k as f64).sin());
            Some(*t)
        })
        .collect();
    let mut saved = None;
    let mut forces = Vec::new();
    for (k, &t) in times.iter().enumerate() {
        s.step_to(t).unwrap();
        if k == 79 {
            saved = Some(s.save_state());
        }
        if k >= 80 {
            forces.push(s.outputs().force_total);
        }
    }
    println!(
        "{} steps of {} distinct lengths, {} Jacobians",
        times.len(),
        times.len(),
        s.free_surface_jacobians()
    );
    assert!(
        s.free_surface_jacobians() <= 12,
        "{}",
        s.free_surface_jacobians()
    );
    let mut r = Simulation::new(c).unwrap();
    r.restore_state(&saved.unwrap()).unwrap();
    for (&t, f) in times[80..].iter().zip(&forces) {
        r.step_to(t).unwrap();
        assert_eq!(r.outputs().force_total, *f, "at t = {t}");
    }
}

#[test]
fn varying_communication_steps_split_into_internal_steps_build_no_jacobian_each() {
    // Communication steps of about 1.5 `solver.step`, each split into two equal internal steps,
    // of a different length every time: the second internal step repeats the first's length,
    // but a length that has not lasted `SETTLED_STEPS` steps still takes the ladder's Jacobian
    // (before, every communication step built one). A length kept from then on gets its own.
    let mut c = Config::default();
    c.mesh.body_panels = 40;
    c.mesh.fs_nodes_per_wavelength = 10.0;
    let mut s = Simulation::new(c).unwrap();
    let span = 1.5 * s.step();
    let mut t = 0.0;
    for k in 0..60 {
        t += span * (1.0 + 0.05 * (0.7 * k as f64).sin());
        s.step_to(t).unwrap();
    }
    assert_eq!(s.profile().steps, 120);
    let built = s.free_surface_jacobians();
    println!("60 communication steps of two internal steps: {built} Jacobians");
    assert!(built <= 4, "{built}");
    // A length kept from then on (two internal steps of 0.65 `solver.step` a communication
    // step): the ladder's Jacobian until it has lasted SETTLED_STEPS internal steps, then its
    // own, built once (and the ladder's, if none was near): one or two in all, none after.
    let settled = accpot::implicit::SETTLED_STEPS;
    for _ in 0..settled {
        t += 1.3 * s.step();
        s.step_to(t).unwrap();
    }
    let after = s.free_surface_jacobians() - built;
    assert!((1..=2).contains(&after), "{after}");
    for _ in 0..settled {
        t += 1.3 * s.step();
        s.step_to(t).unwrap();
    }
    assert_eq!(s.free_surface_jacobians() - built, after);
}
