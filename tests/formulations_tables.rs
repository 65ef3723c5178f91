//! Tables 1 and 2 of the paper (Sect. 4.1) for every formulation: circle R = 10 m in unbounded
//! fluid, sway with V = cos t, 400 panels, t = 0, pi/4, pi/2, without and with a rotation
//! Omega = dOmega/dt = 1. Each formulation's own body condition (eqs. 29, 32, 34, 36) against
//! the analytic one, and the phi_t solved from it.
#![allow(clippy::needless_range_loop)]

#[path = "support/circle_table.rs"]
mod circle_table;

use accpot::Formulation;
use circle_table::{FORMULATIONS, TIMES, row};

#[test]
fn body_conditions_match_analytic_to_round_off() {
    for rotation in [false, true] {
        for t in TIMES {
            for f in FORMULATIONS {
                let r = row(f, 400, t, rotation);
                println!(
                    "rotation {rotation} t = {t:.4} {:>9}: nRMS(rhs) = {:.3e} nRMS(phi_t) = {:.3e}",
                    f.name(),
                    r.rhs_error,
                    r.phi_t_error
                );
                // Round-off in double precision (the paper's 1e-8 .. 2e-6 are single precision).
                assert!(
                    r.rhs_error < 1e-12,
                    "{} {rotation} {t}: {}",
                    f.name(),
                    r.rhs_error
                );
            }
        }
    }
}

#[test]
fn solved_phi_t_is_as_accurate_for_every_formulation() {
    for rotation in [false, true] {
        for t in TIMES {
            let bandyk = row(Formulation::Bandyk, 400, t, rotation);
            for f in FORMULATIONS {
                let r = row(f, 400, t, rotation);
                // The panel discretisation error of phi (1.6e-5 at N = 400, see
                // tests/unbounded_circle.rs) dominates; the formulations differ only by
                // round-off, Kang by the numerical gradient it subtracts.
                assert!(
                    r.phi_t_error < 2.5e-5,
                    "{} {rotation} {t}: {}",
                    f.name(),
                    r.phi_t_error
                );
                // Kang's phi_t = chi - V . grad phi is at least as accurate (the paper's Table 1
                // shows the same at t = 0); the others agree with bandyk to round-off.
                let ok = if f == Formulation::Kang {
                    r.phi_t_error <= bandyk.phi_t_error + 1e-12
                } else {
                    (r.phi_t_error - bandyk.phi_t_error).abs() < 1e-12
                };
                assert!(
                    ok,
                    "{} {rotation} {t}: {} vs bandyk {}",
                    f.name(),
                    r.phi_t_error,
                    bandyk.phi_t_error
                );
                assert!((r.a22 - 1.0).abs() < 1e-4, "a'22 = {}", r.a22);
                assert!(r.a32.abs() < 1e-10, "a'32 = {}", r.a32);
                if let Some(a) = r.a22_phi_t {
                    assert!((a - 1.0).abs() < 1e-3, "{} a'22 from phi_t = {a}", f.name());
                }
            }
        }
    }
}
