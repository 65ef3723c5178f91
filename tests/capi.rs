//! The native C API driven in process: results equal the library's, errors come as status codes
//! with messages, NULLs are handled, state blobs round-trip and corrupt ones are rejected.
#![cfg(feature = "capi")]

use accpot::capi::*;
use accpot::{Config, Inputs, MotionMode, Simulation};
use std::ffi::CStr;
use std::ptr::{null, null_mut};

fn last_error(s: *const AccpotSim) -> String {
    unsafe { CStr::from_ptr(accpot_last_error(s)) }
        .to_string_lossy()
        .into_owned()
}

fn outputs(s: *mut AccpotSim) -> AccpotOutputs {
    let mut o = AccpotOutputs::default();
    assert_eq!(
        unsafe { accpot_get_outputs(s, &mut o) },
        AccpotStatus::AccpotOk
    );
    o
}

#[test]
fn a_run_equals_the_library_run() {
    unsafe {
        let s = accpot_new();
        assert_eq!(
            accpot_set_parameter(s, c"section.radius".as_ptr(), 9.0),
            AccpotStatus::AccpotOk
        );
        assert_eq!(
            accpot_set_parameter_string(s, c"motion.heave.mode".as_ptr(), c"input".as_ptr()),
            AccpotStatus::AccpotOk
        );
        assert_eq!(accpot_init(s), AccpotStatus::AccpotOk, "{}", last_error(s));
        let mut c = Config::default();
        c.section.radius = 9.0;
        c.motion[1].mode = MotionMode::Input;
        let mut sim = Simulation::new(c).unwrap();
        let mut inputs = AccpotInputs::default();
        inputs.velocity[1] = 0.2;
        inputs.acceleration[1] = 0.5;
        assert_eq!(accpot_set_inputs(s, &inputs), AccpotStatus::AccpotOk);
        sim.set_inputs(Inputs {
            velocity: [0.0, 0.2, 0.0],
            acceleration: [0.0, 0.5, 0.0],
            ..Inputs::default()
        })
        .unwrap();
        for _ in 0..3 {
            assert_eq!(accpot_do_step(s, 0.05), AccpotStatus::AccpotOk);
            let t = sim.time() + 0.05;
            sim.step_to(t).unwrap();
        }
        let o = outputs(s);
        let r = sim.outputs();
        assert_eq!(o.time, r.time);
        assert_eq!(
            o.force_total.map(f64::to_bits),
            r.force_total.map(f64::to_bits)
        );
        assert_eq!(o.impulsive_added_mass, r.impulsive_added_mass);
        assert_eq!(o.probe_elevation, r.probe_elevation);
        let mut x = 0.0;
        assert_eq!(
            accpot_get_output(s, c"force.heave.memory".as_ptr(), &mut x),
            AccpotStatus::AccpotOk
        );
        assert_eq!(x, r.force_memory[1]);
        assert_eq!(accpot_time(s), r.time);
        accpot_free(s);
    }
}

#[test]
fn errors_are_status_codes_with_messages() {
    unsafe {
        accpot_free(null_mut());
        assert_eq!(accpot_init(null_mut()), AccpotStatus::AccpotInvalidArgument);
        assert_eq!(CStr::from_ptr(accpot_last_error(null())).to_bytes(), b"");
        assert!(accpot_time(null()).is_nan());
        let s = accpot_new();
        assert_eq!(accpot_do_step(s, 0.05), AccpotStatus::AccpotCallOrder);
        assert!(last_error(s).contains("accpot_init"));
        assert_eq!(
            accpot_set_parameter(s, c"no.such".as_ptr(), 1.0),
            AccpotStatus::AccpotInvalidArgument
        );
        assert!(last_error(s).contains("no.such"));
        assert_eq!(
            accpot_set_parameter(s, null(), 1.0),
            AccpotStatus::AccpotInvalidArgument
        );
        assert_eq!(
            accpot_set_parameter(s, c"mesh.body_panels".as_ptr(), 40.5),
            AccpotStatus::AccpotInvalidArgument
        );
        assert_eq!(
            accpot_set_parameter_string(s, c"section.shape".as_ptr(), c"triangle".as_ptr()),
            AccpotStatus::AccpotInvalidArgument
        );
        assert!(last_error(s).contains("circle, box, offsets"));
        assert_eq!(
            accpot_set_parameter(s, c"fluid.density".as_ptr(), f64::NAN),
            AccpotStatus::AccpotInvalidParameter
        );
        assert_eq!(
            accpot_set_parameter(s, c"section.radius".as_ptr(), -2.0),
            AccpotStatus::AccpotOk
        );
        assert_eq!(accpot_init(s), AccpotStatus::AccpotInvalidParameter);
        assert!(last_error(s).contains("section.radius"));
        // The failed init changed nothing: fix the parameter and go on.
        assert_eq!(
            accpot_set_parameter(s, c"section.radius".as_ptr(), 10.0),
            AccpotStatus::AccpotOk
        );
        assert_eq!(accpot_init(s), AccpotStatus::AccpotOk);
        assert_eq!(last_error(s), "");
        assert_eq!(accpot_init(s), AccpotStatus::AccpotCallOrder);
        assert_eq!(
            accpot_set_parameter(s, c"section.radius".as_ptr(), 9.0),
            AccpotStatus::AccpotCallOrder
        );
        let bad = AccpotInputs {
            acceleration: [f64::INFINITY, 0.0, 0.0],
            ..AccpotInputs::default()
        };
        assert_eq!(accpot_set_inputs(s, &bad), AccpotStatus::AccpotInvalidInput);
        assert_eq!(
            accpot_set_inputs(s, null()),
            AccpotStatus::AccpotInvalidArgument
        );
        assert_eq!(accpot_do_step(s, -1.0), AccpotStatus::AccpotInvalidInput);
        assert_eq!(
            accpot_get_outputs(s, null_mut()),
            AccpotStatus::AccpotInvalidArgument
        );
        assert_eq!(accpot_do_step(s, 0.05), AccpotStatus::AccpotOk);
        accpot_free(s);
    }
}

#[test]
fn states_round_trip_and_corrupt_blobs_are_rejected() {
    unsafe {
        let s = accpot_new();
        assert_eq!(accpot_init(s), AccpotStatus::AccpotOk);
        assert_eq!(accpot_do_step(s, 0.05), AccpotStatus::AccpotOk);
        let mut n = 0;
        assert_eq!(
            accpot_save_state(s, null_mut(), 0, &mut n),
            AccpotStatus::AccpotBufferTooSmall
        );
        assert!(n > 0);
        let mut blob = vec![0u8; n];
        assert_eq!(
            accpot_save_state(s, blob.as_mut_ptr(), n, &mut n),
            AccpotStatus::AccpotOk
        );
        let before = outputs(s);
        blob[0] ^= 0xff;
        assert_eq!(
            accpot_restore_state(s, blob.as_ptr(), n),
            AccpotStatus::AccpotState
        );
        assert!(!last_error(s).is_empty());
        blob[0] ^= 0xff;
        assert_eq!(
            accpot_restore_state(s, blob.as_ptr(), n - 1),
            AccpotStatus::AccpotState
        );
        assert_eq!(
            accpot_restore_state(s, blob.as_ptr(), n),
            AccpotStatus::AccpotOk
        );
        assert_eq!(outputs(s).force_total, before.force_total);
        assert_eq!(
            accpot_restore_state(s, null(), 4),
            AccpotStatus::AccpotInvalidArgument
        );
        accpot_free(s);
        assert!(!CStr::from_ptr(accpot_version()).to_bytes().is_empty());
    }
}

/// Kinematic inputs that are not one motion: `accpot_set_inputs` still succeeds and
/// `accpot_last_warning` names them; consistent inputs leave it empty.
#[test]
fn inconsistent_inputs_leave_a_warning() {
    let warning = |s: *const AccpotSim| {
        unsafe { CStr::from_ptr(accpot_last_warning(s)) }
            .to_string_lossy()
            .into_owned()
    };
    unsafe {
        assert_eq!(warning(null()), "");
        for consistent in [true, false] {
            let s = accpot_new();
            assert_eq!(
                accpot_set_parameter_string(s, c"motion.heave.mode".as_ptr(), c"input".as_ptr()),
                AccpotStatus::AccpotOk
            );
            assert_eq!(accpot_init(s), AccpotStatus::AccpotOk, "{}", last_error(s));
            // Constant acceleration 0.5 m/s2 from rest; the velocity left at 0 when inconsistent.
            for k in 0..4 {
                let t = 0.05 * k as f64;
                let mut i = AccpotInputs::default();
                i.position[1] = 0.25 * t * t;
                i.velocity[1] = if consistent { 0.5 * t } else { 0.0 };
                i.acceleration[1] = 0.5;
                assert_eq!(accpot_set_inputs(s, &i), AccpotStatus::AccpotOk);
                assert_eq!(accpot_do_step(s, 0.05), AccpotStatus::AccpotOk);
            }
            let w = warning(s);
            if consistent {
                assert_eq!(w, "");
                assert_eq!(accpot_warning_count(s), 0);
            } else {
                assert!(w.contains("input.heave.position changed by"), "{w}");
                assert!(w.contains("not the motion of one body"), "{w}");
                assert_eq!(accpot_warning_count(s), 1);
            }
            accpot_free(s);
        }
        assert_eq!(accpot_warning_count(null()), 0);
    }
}

/// Two degrees of freedom whose inputs are off in the same step: both warnings are kept, one per
/// line, and counted; later steps add none (once per degree of freedom).
#[test]
fn every_warning_of_a_step_is_kept_and_counted() {
    unsafe {
        let s = accpot_new();
        for dof in [c"motion.sway.mode", c"motion.heave.mode"] {
            assert_eq!(
                accpot_set_parameter_string(s, dof.as_ptr(), c"input".as_ptr()),
                AccpotStatus::AccpotOk
            );
        }
        assert_eq!(accpot_init(s), AccpotStatus::AccpotOk, "{}", last_error(s));
        let mut counts = Vec::new();
        for k in 0..5 {
            let t = 0.05 * k as f64;
            let mut i = AccpotInputs::default();
            // Constant accelerations from rest, the velocities left at 0.
            for d in [0, 1] {
                i.position[d] = 0.25 * t * t;
                i.acceleration[d] = 0.5;
            }
            assert_eq!(accpot_set_inputs(s, &i), AccpotStatus::AccpotOk);
            assert_eq!(accpot_do_step(s, 0.05), AccpotStatus::AccpotOk);
            counts.push(accpot_warning_count(s));
        }
        let w = CStr::from_ptr(accpot_last_warning(s))
            .to_string_lossy()
            .into_owned();
        let lines: Vec<&str> = w.lines().collect();
        assert_eq!(lines.len(), 2, "{w}");
        for dof in ["sway", "heave"] {
            let named = format!("input.{dof}.position changed by");
            assert!(lines.iter().any(|l| l.contains(&named)), "{w}");
        }
        // The first step starts the comparison; the second finds both; none after.
        assert_eq!(counts, [0, 2, 2, 2, 2]);
        accpot_free(s);
    }
}
