//! Large-amplitude forced heave of the circle R = 10 m with 150 body panels (paper Sect. 4.3,
//! Figs. 12-14): amplitudes 0.2 R, 0.4 R and 0.6 R at sigma^2 R / g = 0.5 and 1.5, phi_t from
//! the acceleration potential (bandyk, T/100 and T/200) against first-order backward
//! differencing (T/100 and T/300), each with the exact waterline cut (the default) and with the
//! paper's fixed panels.
//!
//! Writes one CSV per run (time, heave, the phi_t part and the total of the heave force, the
//! number of wetted panels) and one PNG per amplitude (top row: fixed panels as in the paper;
//! bottom row: exact waterline), and prints per case the smoothness of each series, the
//! distance of backward differencing from the direct solution away from panel switches, the
//! agreement of the direct solution at T/100 and T/200, and the mean and first three harmonics
//! of the total heave force.
//!
//!     cargo run --release --example large_amplitude [-- OUT_DIR [AMPLITUDES_OVER_R]]
//!
//! OUT_DIR defaults to `out/large-amplitude`; AMPLITUDES_OVER_R is a comma-separated list
//! (default `0.2,0.4,0.6`).
#[macro_use]
#[path = "support/out.rs"]
mod out;

use accpot::analysis::harmonics;
use accpot::config::Waterline;
use accpot::plot::{Panel, Series, draw};
use accpot::{Config, Formulation, Simulation};
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

const R: f64 = 10.0;

/// A labelled curve: label, times, values.
type Curve = (String, Vec<f64>, Vec<f64>);

/// One forced-heave run.
struct Run {
    t: Vec<f64>,
    heave: Vec<f64>,
    phi_t: Vec<f64>,
    total: Vec<f64>,
    wetted: Vec<usize>,
}

fn run(amp: f64, sigma: f64, nt: usize, f: Formulation, wl: Waterline, t_end: f64) -> Run {
    let period = 2.0 * PI / sigma;
    let h = period / nt as f64;
    let mut c = Config::default();
    c.motion[1].amplitude = amp;
    c.motion[1].frequency = sigma;
    c.solver.step = h;
    c.solver.formulation = f;
    c.mesh.waterline = wl;
    let mut s = Simulation::new(c).expect("a valid case");
    let n = (t_end / h).ceil() as usize;
    let mut r = Run {
        t: Vec::with_capacity(n + 1),
        heave: Vec::with_capacity(n + 1),
        phi_t: Vec::with_capacity(n + 1),
        total: Vec::with_capacity(n + 1),
        wetted: Vec::with_capacity(n + 1),
    };
    for k in 0..=n {
        if k > 0
            && let Err(e) = s.step_to(k as f64 * h)
        {
            eprintln!("  stopped: {e}");
            break;
        }
        let o = s.outputs();
        r.t.push(o.time);
        r.heave.push(o.position[1]);
        r.phi_t.push(o.force_phi_t[1]);
        r.total.push(o.force_total[1]);
        r.wetted.push(s.geometry().map_or(0, |g| g.wetted.len()));
    }
    r
}

fn write_csv(path: &Path, r: &Run) {
    let mut text = String::from(
        "time,body.heave.position,force.heave.phi_t,force.heave.total,wetted_panels\n",
    );
    for k in 0..r.t.len() {
        let _ = writeln!(
            text,
            "{:.6},{:.6},{:.3},{:.3},{}",
            r.t[k], r.heave[k], r.phi_t[k], r.total[k], r.wetted[k]
        );
    }
    std::fs::write(path, text).expect("write the CSV");
}

/// Largest second difference of `f` over its range, on samples with `t >= t0`.
fn roughness(t: &[f64], f: &[f64], t0: f64) -> f64 {
    let idx: Vec<usize> = (1..f.len().saturating_sub(1))
        .filter(|&k| t[k] >= t0)
        .collect();
    let lo = idx.iter().map(|&k| f[k]).fold(f64::INFINITY, f64::min);
    let hi = idx.iter().map(|&k| f[k]).fold(f64::NEG_INFINITY, f64::max);
    let d2 = idx
        .iter()
        .map(|&k| (f[k + 1] - 2.0 * f[k] + f[k - 1]).abs())
        .fold(0.0, f64::max);
    d2 / (hi - lo)
}

/// RMS of `a` (every `stride`-th sample) minus `b` over samples with `t >= t0`, skipping those
/// within one step of a change of the wetted-panel count in either run, relative to the range of
/// `b`; and the number of samples skipped.
fn distance(a: &Run, stride: usize, b: &Run, t0: f64) -> (f64, usize) {
    let switch = |r: &Run, k: usize, s: usize| {
        let lo = k.saturating_sub(s);
        let hi = (k + s).min(r.wetted.len() - 1);
        r.wetted[lo..=hi].iter().any(|&w| w != r.wetted[k])
    };
    let (mut sum, mut n, mut skipped) = (0.0, 0, 0);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..b.t.len() {
        if b.t[k] < t0 || k * stride >= a.t.len() {
            continue;
        }
        lo = lo.min(b.phi_t[k]);
        hi = hi.max(b.phi_t[k]);
        if switch(b, k, 1) || switch(a, k * stride, stride) {
            skipped += 1;
            continue;
        }
        let d = a.phi_t[k * stride] - b.phi_t[k];
        sum += d * d;
        n += 1;
    }
    ((sum / n.max(1) as f64).sqrt() / (hi - lo), skipped)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = PathBuf::from(args.first().map_or("out/large-amplitude", |s| s.as_str()));
    let amps: Vec<f64> = args
        .get(1)
        .map_or("0.2,0.4,0.6", |s| s.as_str())
        .split(',')
        .map(|x| x.parse().expect("an amplitude over R"))
        .collect();
    std::fs::create_dir_all(&out).expect("create the output directory");
    let g = 9.81;
    // The paper's time windows of Figs. 12-14.
    let cases = [(0.5, 28.0, 38.0), (1.5, 15.0, 21.0)];
    let mut report = String::new();
    for &a_over_r in &amps {
        let amp = a_over_r * R;
        let mut panels_fixed = Vec::new();
        let mut panels_exact = Vec::new();
        let mut keep = Vec::new();
        for &(k, w0, w1) in &cases {
            let sigma = (k * g / R).sqrt();
            let period = 2.0 * PI / sigma;
            // Whole periods for the harmonics, ending at the window's end.
            // (after the start-up ramp of two periods)
            let periods = ((w1 - 2.0 * period) / period).floor().clamp(1.0, 2.0) as usize;
            let t_h = w1 - periods as f64 * period;
            let _ = writeln!(
                report,
                "\nheave amplitude {a_over_r} R = {amp} m, sigma^2 R/g = {k} (sigma = {sigma:.4} rad/s, T = {period:.3} s); statistics over t >= {t_h:.2} s"
            );
            let mut runs = Vec::new();
            for wl in [Waterline::FixedPanels, Waterline::Exact] {
                for (f, nt) in [
                    (Formulation::Bandyk, 100),
                    (Formulation::Bandyk, 200),
                    (Formulation::BackwardDifference, 100),
                    (Formulation::BackwardDifference, 300),
                ] {
                    let name = format!(
                        "a{a_over_r}_k{k}_{}_{}_T{nt}",
                        wl.name(),
                        if f == Formulation::Bandyk {
                            "direct"
                        } else {
                            "bd"
                        }
                    );
                    eprintln!("{name}");
                    let r = run(amp, sigma, nt, f, wl, w1);
                    write_csv(&out.join(format!("{name}.csv")), &r);
                    runs.push((wl, f, nt, r));
                }
            }
            for (wl, f, nt, r) in &runs {
                let range = {
                    let v: Vec<f64> = (0..r.t.len())
                        .filter(|&i| r.t[i] >= t_h)
                        .map(|i| r.phi_t[i])
                        .collect();
                    v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                        - v.iter().cloned().fold(f64::INFINITY, f64::min)
                };
                let switches = (1..r.wetted.len())
                    .filter(|&i| r.t[i] >= t_h && r.wetted[i] != r.wetted[i - 1])
                    .count();
                let _ = writeln!(
                    report,
                    "  {:12} {:19} T/{nt:<3}  phi_t force range {:9.1} kN/m, max |second difference| / range {:.4}, wetted-panel changes {switches}",
                    wl.name(),
                    f.name(),
                    range / 1e3,
                    roughness(&r.t, &r.phi_t, t_h),
                );
            }
            for wl in [Waterline::FixedPanels, Waterline::Exact] {
                let get = |f: Formulation, nt: usize| {
                    &runs
                        .iter()
                        .find(|x| x.0 == wl && x.1 == f && x.2 == nt)
                        .expect("run")
                        .3
                };
                let d100 = get(Formulation::Bandyk, 100);
                let d200 = get(Formulation::Bandyk, 200);
                let (e100, s100) =
                    distance(get(Formulation::BackwardDifference, 100), 1, d100, t_h);
                let (e300, s300) =
                    distance(get(Formulation::BackwardDifference, 300), 3, d100, t_h);
                let (e200, _) = distance(d200, 2, d100, t_h);
                let _ = writeln!(
                    report,
                    "  {:12} RMS distance from direct T/100 over its range, away from panel switches: backward T/100 {e100:.4} ({s100} samples skipped), backward T/300 {e300:.4} ({s300} skipped), direct T/200 {e200:.2e}",
                    wl.name()
                );
                let hm = harmonics(&d100.t, &d100.total, sigma, t_h, periods, 3);
                let _ = writeln!(
                    report,
                    "  {:12} total heave force, direct T/100: mean {:.1} kN/m (rho g A at rest {:.1}), 1st {:.1}, 2nd {:.1}, 3rd {:.1} kN/m",
                    wl.name(),
                    hm[0] / 1e3,
                    1025.0 * g * PI * R * R / 2.0 / 1e3,
                    hm[1] / 1e3,
                    hm[2] / 1e3,
                    hm[3] / 1e3
                );
            }
            keep.push((k, w0, w1, runs));
        }
        out!("{report}");
        report.clear();
        // Series in kN/m over the paper's window.
        let mut data: Vec<Vec<Curve>> = Vec::new();
        for (_, w0, w1, runs) in &keep {
            for wl in [Waterline::FixedPanels, Waterline::Exact] {
                let mut series = Vec::new();
                for (f, nt, label) in [
                    (Formulation::Bandyk, 100, "acc pot, dt = T/100"),
                    (Formulation::BackwardDifference, 100, "num diff, dt = T/100"),
                    (Formulation::BackwardDifference, 300, "num diff, dt = T/300"),
                ] {
                    let r = &runs
                        .iter()
                        .find(|x| x.0 == wl && x.1 == f && x.2 == nt)
                        .expect("run")
                        .3;
                    let idx: Vec<usize> = (0..r.t.len())
                        .filter(|&i| r.t[i] >= *w0 - 1e-9 && r.t[i] <= *w1 + 1e-9)
                        .collect();
                    series.push((
                        label.to_string(),
                        idx.iter().map(|&i| r.t[i]).collect(),
                        idx.iter().map(|&i| r.phi_t[i] / 1e3).collect(),
                    ));
                }
                data.push(series);
            }
        }
        let titles: Vec<String> = keep
            .iter()
            .flat_map(|(k, ..)| {
                let sigma = (k * g / R).sqrt();
                [
                    format!("fixed panels, a = {amp} m, sigma = {sigma:.3} rad/s"),
                    format!("exact waterline, a = {amp} m, sigma = {sigma:.3} rad/s"),
                ]
            })
            .collect();
        for (k, (series, title)) in data.iter().zip(&titles).enumerate() {
            let p = Panel {
                title,
                y_label: "f3, only the phi_t term [kN/m]",
                x_label: "time [s]",
                series: series
                    .iter()
                    .map(|(l, x, y)| Series { label: l, x, y })
                    .collect(),
            };
            // Row 0: fixed panels; row 1: exact; columns: the two frequencies.
            let (row, col) = (k % 2, k / 2);
            if row == 0 {
                panels_fixed.push((col, p));
            } else {
                panels_exact.push((col, p));
            }
        }
        let mut all: Vec<Panel> = Vec::new();
        for (_, p) in panels_fixed.drain(..) {
            all.push(p);
        }
        for (_, p) in panels_exact.drain(..) {
            all.push(p);
        }
        let png = out.join(format!(
            "fig{}_heave_{a_over_r}R.png",
            11 + (a_over_r / 0.2).round() as usize
        ));
        draw(&png, 1000, 640, 2, &all).expect("draw the figure");
        outln!("wrote {}", png.display());
    }
}
