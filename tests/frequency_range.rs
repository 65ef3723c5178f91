//! The forced heave and sway of the half-immersed circle over a range of frequencies against
//! Ursell's multipole solution (`tests/support/ursell.rs`), itself checked against the independent
//! reference of the paper's case (`tests/data/paper-cases.json`, sigma = 1.6 rad/s).

#[path = "support/e1.rs"]
mod e1;
#[path = "support/forced.rs"]
mod forced;
#[path = "support/ursell.rs"]
mod ursell;

use accpot::analysis::forced_coefficients;
use accpot::demo::reference;
use accpot::{Dof, SectionShape};

const RADIUS: f64 = 10.0;
const G: f64 = 9.81;
const RHO: f64 = 1025.0;

/// With 8, 16 and 32 multipoles against the reference; 32 within 1e-5 (a33) and 1e-4 (b33, a22,
/// b22).
#[test]
fn ursell_matches_the_reference_at_the_paper_case() {
    for (name, j, solve, tolerance_a) in [
        (
            "33",
            1,
            ursell::heave as fn(f64, f64, f64, usize) -> (f64, f64),
            1e-5,
        ),
        ("22", 0, ursell::sway, 1e-4),
    ] {
        let (a_ref, b_ref) = reference("semicircle", j, j).unwrap();
        let mut last = (0.0, 0.0);
        for terms in [8, 16, 32] {
            let (a, b) = solve(RADIUS, 1.6, G, terms);
            println!(
                "{terms} multipoles: a{name}/rho {a:.6} ({:+.2e}), b{name}/rho {b:.6} ({:+.2e})",
                a / a_ref - 1.0,
                b / b_ref - 1.0
            );
            last = (a, b);
        }
        assert!((last.0 / a_ref - 1.0).abs() < tolerance_a, "{last:?}");
        assert!((last.1 / b_ref - 1.0).abs() < 1e-4, "{last:?}");
    }
}

/// The time-domain coefficients of `dof` forced at 0.1 m (default settings, 50 steps a period,
/// 7 periods) against Ursell's at each frequency: the largest relative errors (a, b).
fn against_ursell(dof: Dof, sigmas: &[f64]) -> Vec<(f64, f64, f64)> {
    let i = dof.index();
    sigmas
        .iter()
        .map(|&sigma| {
            let c = forced::config(SectionShape::Circle, dof, sigma);
            let r = forced_coefficients(&c, dof, 7, 50).unwrap();
            let (a, b) = (r.added_mass[i] / RHO, r.damping[i] / RHO);
            let (a_u, b_u) = match dof {
                Dof::Heave => ursell::heave(RADIUS, sigma, G, 32),
                _ => ursell::sway(RADIUS, sigma, G, 32),
            };
            let (ea, eb) = (a / a_u - 1.0, b / b_u - 1.0);
            println!(
                "{} sigma {sigma}: KR {:.3}, a/rho {a:.5} (Ursell {a_u:.5}, {:+.3}%), b/rho {b:.5} (Ursell {b_u:.5}, {:+.3}%)",
                dof.name(),
                sigma * sigma * RADIUS / G,
                100.0 * ea,
                100.0 * eb,
            );
            (sigma, ea, eb)
        })
        .collect()
}

const SIGMAS: [f64; 7] = [0.4, 0.6, 0.8, 1.2, 1.6, 2.0, 2.4];

/// Added mass within 0.1% and damping within 1% of Ursell's from KR = 0.16 to 5.9 at the default
/// mesh and 50 steps a period (observed at most 0.055% and 0.66%, the damping's error growing
/// with the frequency as the damping itself falls; docs/method.md, "Accuracy over frequency").
#[test]
fn heave_over_a_range_of_frequencies_matches_ursell() {
    for (sigma, ea, eb) in against_ursell(Dof::Heave, &SIGMAS) {
        assert!(ea.abs() < 1e-3, "sigma {sigma}: a33 off by {ea:+.3e}");
        assert!(eb.abs() < 1e-2, "sigma {sigma}: b33 off by {eb:+.3e}");
    }
}

/// The same bounds in sway (observed at most 0.064% and 0.36%, the damping's largest error at
/// the lowest frequency, where the sway damping is small).
#[test]
fn sway_over_a_range_of_frequencies_matches_ursell() {
    for (sigma, ea, eb) in against_ursell(Dof::Sway, &SIGMAS) {
        assert!(ea.abs() < 1e-3, "sigma {sigma}: a22 off by {ea:+.3e}");
        assert!(eb.abs() < 1e-2, "sigma {sigma}: b22 off by {eb:+.3e}");
    }
}
