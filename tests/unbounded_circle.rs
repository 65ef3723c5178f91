//! Circle R = 10 m in unbounded fluid (paper Sect. 4.1, Tables 1-2): the body condition of
//! phi_t (eq. 18) against the analytic solution, the solved phi_t, and the added mass.
#![allow(clippy::needless_range_loop)]

use accpot::body::{BodyFlow, acceleration_neumann, memory_neumann_bandyk, phi_neumann};
use accpot::bvp::{Bvp, FreeSurfaceBlock};
use accpot::geometry::{FreeSurfaceGrid, WettedSurface};
use accpot::math::{Real, Vec2};
use accpot::{Config, MotionMode, Simulation};
use std::f64::consts::PI;

#[path = "support/circle_table.rs"]
mod table;
use table::{R, circle, kinematics, nrms};

fn theta(p: Vec2) -> Real {
    p.y.atan2(p.x)
}

/// Analytic phi, its arclength derivatives and n . grad phi_t on the circle (n into the body).
fn analytic(w: &WettedSurface, t: Real) -> (BodyFlow, Vec<Real>, Vec<Real>) {
    let v = t.cos();
    let vd = -t.sin();
    let th: Vec<Real> = w.panels.iter().map(|p| theta(p.mid)).collect();
    let flow = BodyFlow {
        phi: th.iter().map(|t| -v * R * t.cos()).collect(),
        phi_n: th.iter().map(|t| -v * t.cos()).collect(),
        phi_s: th.iter().map(|t| v * t.sin()).collect(),
        phi_ss: th.iter().map(|t| v * t.cos() / R).collect(),
    };
    let phi_nt = th
        .iter()
        .map(|t| -vd * t.cos() - 2.0 * v * v * (2.0 * t).cos() / R)
        .collect();
    let phi_t = th
        .iter()
        .map(|t| -vd * R * t.cos() - v * v * (2.0 * t).cos())
        .collect();
    (flow, phi_nt, phi_t)
}

#[test]
fn body_condition_matches_analytic_to_round_off() {
    let w = circle(400);
    for rotation in [false, true] {
        for t in [0.0, PI / 4.0, PI / 2.0] {
            let k = kinematics(t, rotation);
            let (flow, exact, _) = analytic(&w, t);
            let mem = memory_neumann_bandyk(&w, &k, &flow);
            let acc = acceleration_neumann(&w, &k);
            let rhs: Vec<Real> = mem.iter().zip(&acc).map(|(a, b)| a + b).collect();
            let e = nrms(&rhs, &exact);
            println!("rotation {rotation} t = {t:.4}: nRMS(phi_nt) = {e:.3e}");
            assert!(e < 1e-12, "rotation {rotation} t {t}: {e}");
        }
    }
}

/// The whole chain: phi solved, its derivatives from the panels, phi_t solved with the same
/// factorisation.
fn solved_phi_t_error(n: usize, t: Real, rotation: bool) -> Real {
    let w = circle(n);
    let fs = FreeSurfaceGrid::empty();
    let block = FreeSurfaceBlock::new(&fs);
    let bvp = Bvp::new(&w, &fs, &block).unwrap();
    let k = kinematics(t, rotation);
    let b = phi_neumann(&w, &k);
    let sol = bvp.solve(&[&b], &[None]).unwrap().pop().unwrap();
    let flow = BodyFlow::new(&w, sol.body, b);
    let mem = memory_neumann_bandyk(&w, &k, &flow);
    let acc = acceleration_neumann(&w, &k);
    let rhs: Vec<Real> = mem.iter().zip(&acc).map(|(a, b)| a + b).collect();
    let phi_t = bvp.solve(&[&rhs], &[None]).unwrap().pop().unwrap().body;
    let (exact_flow, _, exact) = analytic(&w, t);
    if n == 400 && t == 0.0 && !rotation {
        println!(
            "N = 400: nRMS(phi) = {:.3e}, nRMS(phi_s) = {:.3e}, nRMS(phi_ss) = {:.3e}, nRMS(rhs) = {:.3e}",
            nrms(&flow.phi, &exact_flow.phi),
            nrms(&flow.phi_s, &exact_flow.phi_s),
            nrms(&flow.phi_ss, &exact_flow.phi_ss),
            nrms(&rhs, &analytic(&w, t).1)
        );
    }
    nrms(&phi_t, &exact)
}

#[test]
fn solved_phi_t_converges_at_second_order() {
    let mut last = f64::INFINITY;
    for n in [100, 200, 400] {
        let mut worst: Real = 0.0;
        for rotation in [false, true] {
            for t in [0.0, PI / 4.0, PI / 2.0] {
                worst = worst.max(solved_phi_t_error(n, t, rotation));
            }
        }
        println!("N = {n}: worst nRMS(phi_t) = {worst:.3e}");
        if last.is_finite() {
            // Second order: halving the panel size divides the error by about 4.
            assert!(worst < last / 3.5, "N = {n}: {worst:.3e} vs {last:.3e}");
        }
        last = worst;
    }
    // Measured 1.6e-5 at N = 400 (the paper reports about 2e-7 in single precision); the error
    // is that of constant-strength panels, O(h^2), not of the body condition (round-off above).
    assert!(last < 2.5e-5, "N = 400: {last:.3e}");
}

#[test]
fn added_mass_of_circle() {
    let mut c = Config::default();
    c.fluid.free_surface = false;
    c.mesh.body_panels = 150;
    c.motion[1].mode = MotionMode::Fixed;
    let s = Simulation::new(c).unwrap();
    let m = s.outputs().impulsive_added_mass;
    let scale = 1025.0 * PI * R * R;
    assert!(
        (m[0][0] / scale - 1.0).abs() < 1e-4,
        "a'22 = {}",
        m[0][0] / scale
    );
    assert!(
        (m[1][1] / scale - 1.0).abs() < 1e-4,
        "a'33 = {}",
        m[1][1] / scale
    );
    assert!(
        (m[1][0] / scale).abs() < 1e-12,
        "a'32 = {}",
        m[1][0] / scale
    );
    assert!(
        (m[0][1] / scale).abs() < 1e-12,
        "a'23 = {}",
        m[0][1] / scale
    );
    // Roll of a circle about its centre moves no fluid.
    assert!(m[2][2].abs() < 1e-9 * scale * R * R);
}
