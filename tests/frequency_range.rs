//! The forced heave of the half-immersed circle over a range of frequencies against Ursell's
//! multipole solution (`tests/support/ursell.rs`), itself checked against the independent
//! reference of the paper's case (`tests/data/paper-cases.json`, sigma = 1.6 rad/s).

#[path = "support/ursell.rs"]
mod ursell;

use accpot::analysis::forced_coefficients;
use accpot::demo::reference;
use accpot::{Config, Dof, MotionMode};

const RADIUS: f64 = 10.0;
const G: f64 = 9.81;
const RHO: f64 = 1025.0;

#[test]
fn ursell_matches_the_reference_at_the_paper_case() {
    let (a_ref, b_ref) = reference("semicircle", 1, 1).unwrap();
    let mut last = (0.0, 0.0);
    for terms in [8, 16, 32] {
        let (a, b) = ursell::heave(RADIUS, 1.6, G, terms);
        println!(
            "{terms} multipoles: a33/rho {a:.6} ({:+.2e}), b33/rho {b:.6} ({:+.2e})",
            a / a_ref - 1.0,
            b / b_ref - 1.0
        );
        last = (a, b);
    }
    assert!((last.0 / a_ref - 1.0).abs() < 1e-5, "{last:?}");
    assert!((last.1 / b_ref - 1.0).abs() < 1e-4, "{last:?}");
}

/// Added mass within 0.1% and damping within 1% of Ursell's from KR = 0.16 to 5.9 at the default
/// mesh and 50 steps a period (observed at most 0.055% and 0.66%, the damping's error growing
/// with the frequency as the damping itself falls; docs/method.md, "Accuracy over frequency").
#[test]
fn heave_over_a_range_of_frequencies_matches_ursell() {
    let mut worst = (0.0f64, 0.0f64);
    for sigma in [0.4, 0.6, 0.8, 1.2, 1.6, 2.0, 2.4] {
        let mut c = Config::default();
        for m in c.motion.iter_mut() {
            m.mode = MotionMode::Fixed;
            m.amplitude = 0.0;
        }
        let m = &mut c.motion[Dof::Heave.index()];
        m.mode = MotionMode::Harmonic;
        m.frequency = sigma;
        m.amplitude = 0.1;
        let r = forced_coefficients(&c, Dof::Heave, 7, 50).unwrap();
        let (a, b) = (r.added_mass[1] / RHO, r.damping[1] / RHO);
        let (a_u, b_u) = ursell::heave(RADIUS, sigma, G, 32);
        let (ea, eb) = (a / a_u - 1.0, b / b_u - 1.0);
        println!(
            "sigma {sigma}: KR {:.3}, a33/rho {a:.5} (Ursell {a_u:.5}, {:+.3}%), b33/rho {b:.5} (Ursell {b_u:.5}, {:+.3}%)",
            sigma * sigma * RADIUS / G,
            100.0 * ea,
            100.0 * eb,
        );
        assert!(ea.abs() < 1e-3, "sigma {sigma}: a33 {a} against {a_u}");
        assert!(eb.abs() < 1e-2, "sigma {sigma}: b33 {b} against {b_u}");
        worst = (worst.0.max(ea.abs()), worst.1.max(eb.abs()));
    }
    println!(
        "largest errors: a33 {:.3}%, b33 {:.3}%",
        100.0 * worst.0,
        100.0 * worst.1
    );
}
