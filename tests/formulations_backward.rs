//! Backward differencing of phi (Sect. 4.3): first order in the step thanks to the moving-node
//! correction, only the body pressure differenced, no history on the first step or after a
//! restored state.

#[path = "support/cases.rs"]
mod cases;

use accpot::{Formulation, Simulation};
use cases::{CASES, TEST_MESH};
use std::f64::consts::PI;

fn sim(f: Formulation, nt: usize) -> Simulation {
    let case = CASES.iter().find(|c| c.figure == 7).unwrap();
    let mut c = case.config(f, TEST_MESH);
    c.solver.step = 2.0 * PI / cases::SIGMA / nt as f64;
    Simulation::new(c).unwrap()
}

#[test]
fn first_order_against_the_solved_phi_t() {
    let t_end = 1.5 * 2.0 * PI / cases::SIGMA;
    let mut diffs = Vec::new();
    for nt in [40, 80] {
        let mut b = sim(Formulation::Bandyk, nt);
        let mut d = sim(Formulation::BackwardDifference, nt);
        b.step_to(t_end).unwrap();
        d.step_to(t_end).unwrap();
        // The free surface is stepped with the solved phi_t in both: identical states.
        assert_eq!(b.free_surface_state(), d.free_surface_state());
        let (fb, fd) = (b.outputs().force_phi_t[1], d.outputs().force_phi_t[1]);
        let diff = (fd - fb).abs() / fb.abs();
        println!(
            "NT = {nt}: heave force from phi_t {fb:.6e} (solved), {fd:.6e} (differenced): {diff:.3e}"
        );
        diffs.push(diff);
    }
    let order = (diffs[0] / diffs[1]).log2();
    println!("order {order:.2}");
    assert!((0.8..1.3).contains(&order), "observed order {order}");
}

#[test]
fn the_first_step_and_a_restored_state_use_the_solved_phi_t() {
    let nt = 40;
    let h = 2.0 * PI / cases::SIGMA / nt as f64;
    let mut b = sim(Formulation::Bandyk, nt);
    let mut d = sim(Formulation::BackwardDifference, nt);
    assert_eq!(b.outputs().force_phi_t, d.outputs().force_phi_t);
    for k in 1..=10 {
        b.step_to(k as f64 * h).unwrap();
        d.step_to(k as f64 * h).unwrap();
    }
    assert_ne!(b.outputs().force_phi_t, d.outputs().force_phi_t);
    let blob = d.save_state();
    let mut r = sim(Formulation::BackwardDifference, nt);
    r.restore_state(&blob).unwrap();
    b.step_to(11.0 * h).unwrap();
    r.step_to(11.0 * h).unwrap();
    let (fb, fr) = (b.outputs().force_phi_t, r.outputs().force_phi_t);
    for i in 0..3 {
        assert!((fb[i] - fr[i]).abs() <= 1e-9 * fb[1].abs(), "{fb:?} {fr:?}");
    }
    b.step_to(12.0 * h).unwrap();
    r.step_to(12.0 * h).unwrap();
    assert_ne!(b.outputs().force_phi_t, r.outputs().force_phi_t);
}
