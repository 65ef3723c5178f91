//! Tables 1 and 2 of the paper (Sect. 4.1) in its layout, for every formulation with a body
//! condition: circle R = 10 m in unbounded fluid, sway with V = cos t, 400 panels.
//!
//! ```text
//! cargo run --release --example tables [-- <panels>]
//! ```
//!
//! nRMS(phi_nt): each formulation's right-hand side from the analytic potential against the
//! analytic one (for Kang, n . grad(d^B phi/dt)), normalised by the range of n . grad phi_t.
//! nRMS(phi_t): phi solved, its derivatives from the panels, phi_t solved from the right-hand
//! side (Kang: d^B phi/dt solved, then phi_t = d^B phi/dt - V . grad phi). a'22, a'32 from the
//! impulsive potential (eq. 27); where the acceleration is not zero also a'22 from the solved
//! phi_t divided by the acceleration.

#[macro_use]
#[path = "support/out.rs"]
mod out;

#[path = "../tests/support/circle_table.rs"]
mod circle_table;

use circle_table::{FORMULATIONS, TIMES, row};

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(400);
    for (table, rotation) in [(1, false), (2, true)] {
        let w = if rotation { 1 } else { 0 };
        outln!(
            "\nTable {table}: comparison of methods to the analytic solution, Omega = dOmega/dt = {w}, N = {n}"
        );
        out!("{:<6} {:<14}", "t", "value");
        for f in FORMULATIONS {
            out!(" {:>16}", f.name());
        }
        outln!();
        for (k, t) in TIMES.iter().enumerate() {
            let rows: Vec<_> = FORMULATIONS
                .iter()
                .map(|&f| row(f, n, *t, rotation))
                .collect();
            let tl = ["0", "pi/4", "pi/2"][k];
            out!("{tl:<6} {:<14}", "nRMS(phi_nt)");
            for r in &rows {
                out!(" {:>16.4e}", r.rhs_error);
            }
            out!("\n{:<6} {:<14}", "", "nRMS(phi_t)");
            for r in &rows {
                out!(" {:>16.4e}", r.phi_t_error);
            }
            out!("\n{:<6} {:<14}", "", "a'22, a'32");
            for r in &rows {
                out!(" {:>16}", format!("{:.5}, {:.0e}", r.a22, r.a32.abs()));
            }
            if rows[0].a22_phi_t.is_some() {
                out!("\n{:<6} {:<14}", "", "a'22 (phi_t)");
                for r in &rows {
                    out!(" {:>16.6}", r.a22_phi_t.unwrap_or(f64::NAN));
                }
            }
            outln!();
        }
    }
}
