//! What the paper found in its convergence study (Sect. 4.2, Figs. 3-11), on a coarse grid
//! (80 body panels, 16 free-surface nodes per wavelength, no refinement next to the body) and a
//! few NT; `examples/convergence.rs` runs the full sweeps at the paper's resolution.

#[path = "support/cases.rs"]
mod cases;

use accpot::analysis::Coefficients;
use accpot::{Config, ErrorKind, Formulation, SectionShape, Simulation};
use cases::{CASES, Case, Mesh, PAPER_MESH, TEST_MESH};

fn case(figure: usize) -> Case {
    *CASES
        .iter()
        .find(|c| c.figure == figure)
        .expect("a figure of the study")
}

fn run(c: &Case, f: Formulation, mesh: Mesh, nt: usize) -> Coefficients {
    c.run(f, mesh, nt)
        .unwrap_or_else(|e| panic!("{} {} NT = {nt}: {e}", c.name, f.name()))
}

/// The six coefficients (a'_i then b'_i) of the forced column.
fn coefficients(c: &Coefficients) -> [f64; 6] {
    let (a, b) = (c.added_mass_nd, c.damping_nd);
    [a[0], a[1], a[2], b[0], b[1], b[2]]
}

/// Every coefficient within 0.5% of the reference, or within 0.002 of it where the reference
/// is below 0.002 (the coefficients that are zero by theory).
fn assert_converged(name: &str, x: &[f64; 6], reference: &[f64; 6]) {
    for k in 0..6 {
        let (v, r) = (x[k], reference[k]);
        let ok = if r.abs() < 0.002 {
            (v - r).abs() < 0.002
        } else {
            (v / r - 1.0).abs() < 0.005
        };
        assert!(
            ok,
            "{name}: coefficient {k} = {v:.6} against {r:.6} at NT = 300"
        );
    }
}

fn spawn<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> std::thread::JoinHandle<T> {
    std::thread::spawn(f)
}

#[test]
fn semicircle_heave_converges_at_once_and_backward_differencing_does_not() {
    let c = case(7);
    let reference = spawn(move || run(&c, Formulation::Bandyk, TEST_MESH, 300));
    let b20 = run(&c, Formulation::Bandyk, TEST_MESH, 20);
    let d20 = run(&c, Formulation::BackwardDifference, TEST_MESH, 20);
    let r = coefficients(&reference.join().unwrap());
    let (b, d) = (coefficients(&b20), coefficients(&d20));
    println!("bandyk NT = 300: {r:.5?}\nbandyk NT = 20: {b:.5?}\nbackward NT = 20: {d:.5?}");
    assert_converged("bandyk", &b, &r);
    // a'33 and b'33: backward differencing is off by far more than 0.5% at the same NT.
    let eb = (d[4] / r[4] - 1.0).abs();
    let ea = (d[1] / r[1] - 1.0).abs();
    println!("backward differencing at NT = 20: a'33 {ea:.3e}, b'33 {eb:.3e}");
    assert!(eb > 0.5, "b'33 error of backward differencing {eb}");
    assert!(ea > 0.01, "a'33 error of backward differencing {ea}");
}

#[test]
fn submerged_circle_damping_vanishes() {
    // No free surface: the time step enters only through the body motion, so the
    // acceleration potential is exact at any NT while backward differencing lags by dt/2.
    let mesh = Mesh {
        body_panels: 40,
        fs_nodes_per_wavelength: 16.0,
    };
    for figure in [3, 4] {
        let c = case(figure);
        let reference = coefficients(&run(&c, Formulation::Bandyk, mesh, 300));
        for f in [
            Formulation::Bandyk,
            Formulation::Wu,
            Formulation::Kang,
            Formulation::Tanizawa,
        ] {
            let x = coefficients(&run(&c, f, mesh, 20));
            println!("fig. {figure} {} NT = 20: {x:.5?}", f.name());
            assert_converged(f.name(), &x, &reference);
            assert!(x[3].abs() < 0.002, "{}: b'22 = {}", f.name(), x[3]);
        }
        let d = coefficients(&run(&c, Formulation::BackwardDifference, mesh, 20));
        println!("fig. {figure} backward NT = 20: {d:.5?}");
        assert!(d[3] > 0.1, "backward differencing: b'22 = {}", d[3]);
    }
}

#[test]
fn bandyk_wu_tanizawa_and_cointe_agree_to_round_off() {
    let handles: Vec<_> = [5usize, 6, 9, 11]
        .into_iter()
        .map(|figure| {
            spawn(move || {
                let c = case(figure);
                let b = coefficients(&run(&c, Formulation::Bandyk, TEST_MESH, 20));
                let mut others = vec![Formulation::Wu, Formulation::Tanizawa];
                if c.shape == SectionShape::Circle {
                    others.push(Formulation::Cointe);
                }
                for f in others {
                    let x = coefficients(&run(&c, f, TEST_MESH, 20));
                    for k in 0..6 {
                        let scale = b[k].abs().max(1e-3);
                        assert!(
                            (x[k] - b[k]).abs() < 1e-9 * scale,
                            "fig. {figure} {}: coefficient {k} {} against bandyk {}",
                            f.name(),
                            x[k],
                            b[k]
                        );
                    }
                }
            })
        })
        .collect();
    for h in handles {
        h.join().unwrap();
    }
}

#[test]
fn cointe_rejects_a_section_with_corners() {
    let mut c = Config::default();
    c.section.shape = SectionShape::Box;
    c.solver.formulation = Formulation::Cointe;
    let e = Simulation::new(c).expect_err("the box has corners");
    assert_eq!(e.kind(), ErrorKind::InvalidParameter);
    let m = e.to_string();
    assert!(
        m.contains("solver.formulation") && m.contains("corners"),
        "{m}"
    );
}

#[test]
fn kang_breaks_down_with_roll_and_reports_it() {
    // Without roll Kang's body-frame problem gives the same coefficients.
    let c5 = case(5);
    let b = coefficients(&run(&c5, Formulation::Bandyk, PAPER_MESH, 20));
    let k = coefficients(&run(&c5, Formulation::Kang, PAPER_MESH, 20));
    for i in 0..6 {
        assert!(
            (k[i] - b[i]).abs() < 1e-3 * b[i].abs().max(1.0),
            "{i}: {k:?} {b:?}"
        );
    }
    // With the added roll (45 degrees at 0.6 sigma) the free-surface conditions resolved in
    // the body frame blow up on the paper's grid, and the run says so (the free-surface
    // iteration stops converging, or the solution grows).
    for figure in [6, 8] {
        let c = case(figure);
        let e = c
            .run(Formulation::Kang, PAPER_MESH, 20)
            .expect_err("kang with roll blows up");
        println!("fig. {figure}: {e}");
        assert_eq!(e.kind(), ErrorKind::Numerical);
        let m = e.to_string();
        assert!(
            (m.contains("blew up") || m.contains("blowing up") || m.contains("does not converge"))
                && m.contains("solver.step"),
            "{m}"
        );
    }
    // The box in 1 degree of roll does not blow up but is off by far more than round-off.
    let c11 = case(11);
    let b = coefficients(&run(&c11, Formulation::Bandyk, TEST_MESH, 20));
    let k = coefficients(&run(&c11, Formulation::Kang, TEST_MESH, 20));
    let dev = (k[0] / b[0] - 1.0).abs();
    println!("box roll, a'24: kang {} bandyk {} ({dev:.2e})", k[0], b[0]);
    assert!(dev > 1e-4, "a'24 deviation {dev}");
}

#[test]
fn cointe_and_tanizawa_on_offsets_use_the_smooth_curvature() {
    // A circle R = 10 m given as a 96-sided polygon: no corners, the curvature is the smooth
    // estimate between the vertices.
    let dir = std::env::temp_dir().join(format!("accpot-formulations-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("circle.txt");
    let mut text = String::from("symmetric\n");
    for k in 0..=48 {
        let a = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * k as f64 / 48.0;
        text.push_str(&format!(
            "{:.9} {:.9}\n",
            10.0 * a.cos().abs(),
            10.0 * a.sin()
        ));
    }
    std::fs::write(&path, text).unwrap();
    let c = case(7);
    let coeffs = |f: Formulation| {
        let mut cfg = c.config(f, TEST_MESH);
        cfg.section.shape = SectionShape::Offsets;
        cfg.section.offsets_file = Some(path.clone());
        coefficients(
            &accpot::analysis::forced_coefficients(&cfg, c.forced, cases::PERIODS, 20)
                .unwrap_or_else(|e| panic!("{}: {e}", f.name())),
        )
    };
    let b = coeffs(Formulation::Bandyk);
    println!("offsets circle, bandyk NT = 20: {b:.5?}");
    for f in [Formulation::Cointe, Formulation::Tanizawa, Formulation::Wu] {
        let x = coeffs(f);
        for k in 0..6 {
            assert!(
                (x[k] - b[k]).abs() < 1e-9 * b[k].abs().max(1e-3),
                "{}: coefficient {k} {} against {}",
                f.name(),
                x[k],
                b[k]
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
