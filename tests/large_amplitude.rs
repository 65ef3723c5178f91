//! Large-amplitude forced heave (paper Sect. 4.3, Figs. 12-14): the circle R = 10 m with 150
//! body panels heaving 0.4 R = 4 m at sigma^2 R / g = 1.5, the case of Fig. 13 (right), cut to
//! one period of ramp and one analysed period. `examples/large_amplitude.rs` runs every case of
//! the figures over the paper's time windows.
//!
//! Smoothness criterion: `S(h) = max |F(t+h) - 2 F(t) + F(t-h)| / (max F - min F)` over the
//! analysed period. For a smooth series `S = O(h^2)`: about `(2 pi / N)^2 / 2 = 0.002` times the
//! harmonic content at N = 100 steps a period, and a quarter of it at twice the steps. A force
//! that jumps (a panel switched on) keeps a second difference of the size of the jump at every
//! step size, so `S` does not fall as `h^2`.
#![allow(clippy::needless_range_loop)]

use accpot::analysis::first_harmonic;
use accpot::config::Waterline;
use accpot::{Config, ErrorKind, Formulation, Simulation};
use std::f64::consts::PI;
use std::sync::OnceLock;

const R: f64 = 10.0;
const AMPLITUDE: f64 = 0.4 * R;

fn sigma() -> f64 {
    (1.5 * 9.81 / R).sqrt()
}

fn period() -> f64 {
    2.0 * PI / sigma()
}

fn config(nt: usize, f: Formulation, wl: Waterline) -> Config {
    let mut c = Config::default();
    c.motion[1].amplitude = AMPLITUDE;
    c.motion[1].frequency = sigma();
    c.ramp_time = period();
    c.solver.step = period() / nt as f64;
    c.solver.formulation = f;
    c.mesh.waterline = wl;
    c
}

/// A run over two periods (the first is the ramp): time, phi_t part and total heave force,
/// number of wetted panels, at every step.
struct Run {
    nt: usize,
    t: Vec<f64>,
    phi_t: Vec<f64>,
    total: Vec<f64>,
    wetted: Vec<usize>,
}

impl Run {
    fn new(nt: usize, f: Formulation, wl: Waterline) -> Self {
        let mut s = Simulation::new(config(nt, f, wl)).expect("valid case");
        let h = period() / nt as f64;
        let mut r = Run {
            nt,
            t: vec![],
            phi_t: vec![],
            total: vec![],
            wetted: vec![],
        };
        for k in 0..=2 * nt {
            if k > 0 {
                s.step_to(k as f64 * h)
                    .expect("the large-amplitude case runs");
            }
            let o = s.outputs();
            r.t.push(o.time);
            r.phi_t.push(o.force_phi_t[1]);
            r.total.push(o.force_total[1]);
            r.wetted.push(s.geometry().unwrap().wetted.len());
        }
        r
    }

    /// Indices of the analysed (second) period.
    fn analysed(&self) -> std::ops::RangeInclusive<usize> {
        self.nt..=2 * self.nt
    }

    fn range(&self, f: &[f64]) -> f64 {
        let v = &f[self.analysed()];
        v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - v.iter().cloned().fold(f64::INFINITY, f64::min)
    }

    /// |second difference| at step k over the range.
    fn d2(&self, f: &[f64], k: usize) -> f64 {
        (f[k + 1] - 2.0 * f[k] + f[k - 1]).abs() / self.range(f)
    }

    /// The smoothness criterion S over the analysed period, after the step at the end of the
    /// ramp (where the third derivative of the prescribed motion jumps, which leaves a kink).
    fn roughness(&self, f: &[f64]) -> f64 {
        (self.nt + 1..2 * self.nt)
            .map(|k| self.d2(f, k))
            .fold(0.0, f64::max)
    }

    /// True when the wetted-panel count changes within `s` steps of step k.
    fn near_switch(&self, k: usize, s: usize) -> bool {
        let lo = k.saturating_sub(s);
        let hi = (k + s).min(self.wetted.len() - 1);
        self.wetted[lo..=hi].iter().any(|&w| w != self.wetted[k])
    }
}

/// RMS of the phi_t force of `a` minus that of `b` at b's steps of the analysed period (a's step
/// divides b's), over b's range, leaving out steps within one of b's steps of a panel switch.
fn distance(a: &Run, b: &Run) -> f64 {
    let stride = a.nt / b.nt;
    let (mut sum, mut n) = (0.0, 0);
    for k in b.analysed() {
        if b.near_switch(k, 1) || a.near_switch(k * stride, stride) {
            continue;
        }
        assert!((a.t[k * stride] - b.t[k]).abs() < 1e-9);
        let d = a.phi_t[k * stride] - b.phi_t[k];
        sum += d * d;
        n += 1;
    }
    assert!(n > b.nt / 2, "too few samples away from switches: {n}");
    (sum / n as f64).sqrt() / b.range(&b.phi_t)
}

/// The runs, each computed once and shared by the tests.
fn runs(key: usize) -> &'static Run {
    static RUNS: [OnceLock<Run>; 6] = [const { OnceLock::new() }; 6];
    let (nt, f, wl) = [
        (100, Formulation::Bandyk, Waterline::Exact),
        (200, Formulation::Bandyk, Waterline::Exact),
        (100, Formulation::BackwardDifference, Waterline::Exact),
        (300, Formulation::BackwardDifference, Waterline::Exact),
        (100, Formulation::Bandyk, Waterline::FixedPanels),
        (200, Formulation::Bandyk, Waterline::FixedPanels),
    ][key];
    RUNS[key].get_or_init(|| Run::new(nt, f, wl))
}

const DIRECT_100: usize = 0;
const DIRECT_200: usize = 1;
const BACKWARD_100: usize = 2;
const BACKWARD_300: usize = 3;
const FIXED_100: usize = 4;
const FIXED_200: usize = 5;

#[test]
fn direct_solution_is_smooth_and_converges_with_the_step() {
    let (d1, d2) = (runs(DIRECT_100), runs(DIRECT_200));
    // h^2 gives a quarter when the step halves, a jump gives one.
    for (name, f1, f2, bound, ratio) in [
        ("phi_t", &d1.phi_t, &d2.phi_t, 5e-3, 0.3),
        ("total", &d1.total, &d2.total, 1e-2, 0.3),
    ] {
        let (s1, s2) = (d1.roughness(f1), d2.roughness(f2));
        println!("exact waterline, {name}: S(T/100) = {s1:.5}, S(T/200) = {s2:.5}");
        assert!(s1 < bound, "{name}: S(T/100) = {s1}");
        assert!(s2 < ratio * s1, "{name}: S(T/200) = {s2} against {s1}");
    }
    // The direct solutions at T/100 and T/200 agree closely.
    let e = distance(d2, d1);
    println!("direct T/200 against T/100: RMS {e:.2e} of the range");
    assert!(e < 1e-4, "{e}");
    // The criterion sees the jumps of the fixed panels: S does not fall with the step.
    let (f1, f2) = (runs(FIXED_100), runs(FIXED_200));
    let (s1, s2) = (f1.roughness(&f1.total), f2.roughness(&f2.total));
    println!("fixed panels, total: S(T/100) = {s1:.5}, S(T/200) = {s2:.5}");
    assert!(s2 > 0.5 * s1, "fixed panels: S(T/200) = {s2} against {s1}");
}

#[test]
fn the_force_never_jumps_when_a_panel_becomes_wet() {
    // The steps at which a fixed panel switches on or off: there the fixed-panel force jumps,
    // the exact-waterline force does not.
    let (fixed, exact) = (runs(FIXED_100), runs(DIRECT_100));
    let switches: Vec<usize> = (fixed.nt + 5..2 * fixed.nt - 4)
        .filter(|&k| fixed.wetted[k] != fixed.wetted[k - 1])
        .collect();
    assert!(switches.len() > 20, "{} switches", switches.len());
    assert!(exact.wetted.iter().all(|&w| w == exact.wetted[0]));
    // A jump at step k shows as a second difference at k - 1 and k well above those three steps
    // away; on a smooth series the two differ by O(h^4).
    let excess = |r: &Run, f: &[f64]| {
        switches
            .iter()
            .flat_map(|&k| [k - 1, k])
            .map(|k| r.d2(f, k) - 0.5 * (r.d2(f, k - 3) + r.d2(f, k + 3)))
            .fold(0.0, f64::max)
    };
    let jump_fixed = excess(fixed, &fixed.total);
    let jump_exact = excess(exact, &exact.total);
    println!(
        "largest excess of |second difference| / range at the {} switches over the steps three away: fixed panels {jump_fixed:.2e}, exact {jump_exact:.2e}",
        switches.len()
    );
    assert!(jump_exact < 1e-3, "{jump_exact}");
    assert!(jump_fixed > 5e-3, "{jump_fixed}");
}

#[test]
fn backward_differencing_converges_towards_the_direct_solution() {
    let direct = runs(DIRECT_100);
    let e100 = distance(runs(BACKWARD_100), direct);
    let e300 = distance(runs(BACKWARD_300), direct);
    println!(
        "backward differencing against direct T/100, RMS over the range: T/100 {e100:.4}, T/300 {e300:.4}"
    );
    // First order in the step: a third at T/300, measured against a reference of its own
    // (small) error.
    assert!(e300 < 0.5 * e100, "{e300} {e100}");
    assert!(e100 < 0.05, "{e100}");
}

#[test]
fn harmonics_of_the_total_heave_force() {
    // Mean and first three harmonics over the analysed period; with them the series is
    // reproduced to within a small part of its range (the higher harmonics are small).
    let r = runs(DIRECT_100);
    let idx = r.analysed();
    let t = &r.t[idx.clone()];
    let f = &r.total[idx];
    let t0 = t[0];
    let mean = {
        let mut m = 0.0;
        for k in 1..t.len() {
            m += 0.5 * (t[k] - t[k - 1]) * (f[k] + f[k - 1]);
        }
        m / period()
    };
    let c: Vec<(f64, f64)> = (1..=3)
        .map(|k| first_harmonic(t, f, k as f64 * sigma(), 0.0, t0, k))
        .collect();
    let amp: Vec<f64> = c.iter().map(|(s, c)| s.hypot(*c)).collect();
    let area = PI * R * R / 2.0;
    println!(
        "total heave force: mean {:.1} kN/m (rho g A at rest {:.1}), harmonics 1-3: {:.1} {:.1} {:.1} kN/m",
        mean / 1e3,
        1025.0 * 9.81 * area / 1e3,
        amp[0] / 1e3,
        amp[1] / 1e3,
        amp[2] / 1e3
    );
    let mut worst: f64 = 0.0;
    for k in 0..t.len() {
        let mut v = mean;
        for (j, (s, cc)) in c.iter().enumerate() {
            let w = (j + 1) as f64 * sigma() * t[k];
            v += s * w.sin() + cc * w.cos();
        }
        worst = worst.max((v - f[k]).abs());
    }
    println!(
        "largest residual of the four-term series: {:.2e} of the range",
        worst / r.range(&r.total)
    );
    assert!(worst < 0.03 * r.range(&r.total), "{worst}");
    // At this amplitude the force is strongly nonlinear: a second harmonic of the order of the
    // first.
    assert!(amp[1] > 0.3 * amp[0], "{amp:?}");
}

fn coarse(amplitude: f64, phase: f64) -> Config {
    let mut c = Config::default();
    c.mesh.body_panels = 60;
    c.mesh.fs_nodes_per_wavelength = 12.0;
    c.mesh.fs_wavelengths = 2.0;
    c.mesh.beach_wavelengths = 2.0;
    c.motion[1].amplitude = amplitude;
    c.motion[1].frequency = sigma();
    c.motion[1].phase = phase;
    c.ramp_time = 0.0;
    c.solver.step = period() / 50.0;
    c
}

#[test]
fn motions_that_leave_the_model_are_reported() {
    // Heave beyond the radius: upwards the circle leaves the water, downwards it submerges
    // although it pierced the free surface at rest. Either stops the run with an error that says
    // so, at the step it happens, and leaves the simulation at its last good step.
    for (phase, what) in [(0.0, "out of the water"), (PI, "completely submerged")] {
        let mut s = Simulation::new(coarse(1.2 * R, phase)).unwrap();
        let h = period() / 50.0;
        let mut err = None;
        for k in 1..=50 {
            if let Err(e) = s.step_to(k as f64 * h) {
                err = Some((k, e));
                break;
            }
        }
        let (k, e) = err.expect("the run stops");
        println!("{what}: step {k}, {e}");
        assert_eq!(e.kind(), ErrorKind::Numerical);
        assert!(e.to_string().contains(what), "{e}");
        // Stopped when |heave| passed R: x = 1.2 R sin(sigma t) reaches R at t = 0.157 T.
        let t_cross = (1.0 / 1.2f64).asin() / sigma();
        assert!((k as f64 * h - t_cross).abs() <= 2.0 * h, "step {k}");
        assert!((s.time() - (k - 1) as f64 * h).abs() < 1e-9);
    }
    // Within the radius the same coarse case runs through.
    let mut s = Simulation::new(coarse(0.9 * R, PI)).unwrap();
    s.step_to(period()).unwrap();
}

#[test]
fn a_coarse_step_that_fails_before_the_body_leaves_the_water_says_it_would() {
    // The circle at the defaults heaved at 1 rad/s with T/20 and the default ramp: at 1.2 R the
    // free-surface iteration stops converging before the circle leaves the water, and the error
    // says where the motion goes instead of pointing at the step (a smaller one would only
    // postpone the end); at 0.9 R (which a finer step runs through) the iteration fails too, and
    // the error points at the step.
    let run = |amplitude: f64| {
        let mut c = Config::default();
        c.motion[1].amplitude = amplitude;
        c.motion[1].frequency = 1.0;
        c.solver.step = 2.0 * PI / 20.0;
        let h = c.solver.step;
        let mut s = Simulation::new(c).unwrap();
        let e = (1..=60)
            .find_map(|k| s.step_to(k as f64 * h).err())
            .expect("the run stops");
        println!("{amplitude} m: {e}");
        assert_eq!(e.kind(), ErrorKind::Numerical);
        assert!(e.to_string().contains("does not converge"), "{e}");
        e.to_string()
    };
    let m = run(1.2 * R);
    assert!(
        m.contains("motion.heave.amplitude = 12 lifts the section's lowest point (z = -10.0000 m at rest) out of the water")
            && m.contains("reduce the motion")
            && !m.contains("solver.step"),
        "{m}"
    );
    let m = run(0.9 * R);
    assert!(
        !m.contains("out of the water") && m.contains("reduce solver.step"),
        "{m}"
    );
}
