//! The paper's temporal convergence study (Sect. 4.2, Figs. 3-11): linear coefficients against
//! the number of steps per period NT, one curve per formulation, sigma = 1.6 rad/s.
//!
//! ```text
//! cargo run --release --example convergence -- [--cases fig05,fig07] [--nt 12,15,20,300]
//!     [--formulations bandyk,wu,...] [--mesh paper|test] [--out out/convergence]
//!     [--cost no] [--from-csv yes] [--png 1500x800]
//! ```
//!
//! Writes `<out>/<case>.csv` (formulation, NT, a'_i, b'_i, wall time, status) and
//! `<out>/<case>.png` (six panels, a' above b', as the paper lays them out), then the
//! equal-accuracy cost of backward differencing for the semicircle in heave (issue 6, point 3).
//! `--from-csv yes` redraws the figures from the CSV files of an earlier run.
//! The free surface has no refinement next to the body (`mesh.fs_refinement = 1`); the sweep
//! takes the NTs the solver accepts (at least 5 steps per period).

#[macro_use]
#[path = "support/out.rs"]
mod out;

#[path = "../tests/support/cases.rs"]
mod cases;

use accpot::Formulation;
use accpot::plot::{Panel, Series, draw};
use cases::{CASES, Case, Mesh, PAPER_MESH, TEST_MESH};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// One curve: label, NT values, coefficient values.
type Curve = (String, Vec<f64>, Vec<f64>);

const NT_DEFAULT: [usize; 14] = [5, 6, 8, 10, 12, 15, 20, 25, 30, 50, 75, 100, 200, 300];

struct Point {
    nt: usize,
    a: [f64; 3],
    b: [f64; 3],
    seconds: f64,
    status: String,
}

fn run_point(case: &Case, f: Formulation, mesh: Mesh, nt: usize) -> Point {
    let t0 = Instant::now();
    match case.run(f, mesh, nt) {
        Ok(c) => Point {
            nt,
            a: c.added_mass_nd,
            b: c.damping_nd,
            seconds: t0.elapsed().as_secs_f64(),
            status: "ok".into(),
        },
        Err(e) => Point {
            nt,
            a: [f64::NAN; 3],
            b: [f64::NAN; 3],
            seconds: t0.elapsed().as_secs_f64(),
            status: e.to_string().replace(',', ";"),
        },
    }
}

fn parse_list<T>(s: &str, f: impl Fn(&str) -> Option<T>) -> Vec<T> {
    s.split(',')
        .map(|x| f(x.trim()).unwrap_or_else(|| panic!("cannot read `{x}`")))
        .collect()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let mut case_names: Option<Vec<String>> = None;
    let mut nts: Vec<usize> = NT_DEFAULT.to_vec();
    let mut forms: Vec<Formulation> = Formulation::ALL.to_vec();
    let mut mesh = PAPER_MESH;
    let mut out = PathBuf::from("out/convergence");
    let mut cost = true;
    let mut from_csv = false;
    let mut png_size = (1500u32, 800u32);
    while let Some(a) = args.next() {
        let v = args.next().unwrap_or_default();
        match a.as_str() {
            "--cases" => case_names = Some(v.split(',').map(String::from).collect()),
            "--nt" => nts = parse_list(&v, |x| x.parse().ok()),
            "--formulations" => forms = parse_list(&v, Formulation::parse),
            "--mesh" => mesh = if v == "test" { TEST_MESH } else { PAPER_MESH },
            "--out" => out = PathBuf::from(v),
            "--cost" => cost = v != "no",
            "--from-csv" => from_csv = v == "yes",
            "--png" => {
                let (w, h) = v.split_once('x').expect("--png WIDTHxHEIGHT");
                png_size = (w.parse().expect("width"), h.parse().expect("height"));
            }
            _ => panic!("unknown argument {a}"),
        }
    }
    std::fs::create_dir_all(&out).expect("output directory");
    outln!(
        "mesh: {} body panels, {} free-surface nodes per wavelength, mesh.fs_refinement = 1",
        mesh.body_panels,
        mesh.fs_nodes_per_wavelength
    );
    // The deeply submerged circle has no free-surface stepping; its closed contour of arcs is the
    // costly part of the assembly, so it is run with 80 panels.
    let submerged_mesh = Mesh {
        body_panels: mesh.body_panels.min(80),
        ..mesh
    };
    let mut order: Vec<&Case> = CASES.iter().filter(|c| c.free_surface).collect();
    order.extend(CASES.iter().filter(|c| !c.free_surface));
    for case in order.into_iter().filter(|c| {
        case_names
            .as_ref()
            .is_none_or(|n| n.iter().any(|n| c.name.starts_with(n.as_str())))
    }) {
        let mesh = if case.free_surface {
            mesh
        } else {
            submerged_mesh
        };
        // The NTs the solver accepts on this grid (at least 5 steps per period; on grids above
        // 1000 free-surface nodes, within the explicit stability limit).
        let t = 2.0 * std::f64::consts::PI / cases::SIGMA;
        let list: Vec<usize> = nts
            .iter()
            .copied()
            .filter(|&n| {
                let mut cfg = case.config(Formulation::Bandyk, mesh);
                cfg.solver.step = t / n as f64;
                accpot::Simulation::new(cfg).is_ok()
            })
            .collect();
        outln!(
            "\nFig. {} {}: {} body panels, NT = {list:?}",
            case.figure,
            case.title,
            mesh.body_panels
        );
        let csv_path = out.join(format!("{}.csv", case.name));
        if from_csv {
            let text = std::fs::read_to_string(&csv_path).expect("the CSV of an earlier run");
            draw_figure(case, &read_csv(&text), &out, png_size);
            continue;
        }
        let mut results: Vec<(Formulation, Vec<Point>)> = Vec::new();
        for &f in &forms {
            // Two runs at a time.
            let mut pts: Vec<Point> = Vec::new();
            for chunk in list.chunks(2) {
                let r: Vec<Point> = std::thread::scope(|s| {
                    let hs: Vec<_> = chunk
                        .iter()
                        .map(|&nt| s.spawn(move || run_point(case, f, mesh, nt)))
                        .collect();
                    hs.into_iter().map(|h| h.join().expect("run")).collect()
                });
                pts.extend(r);
            }
            for p in &pts {
                outln!(
                    "  {:>19} NT {:>3}: a' = [{:>9.5}, {:>9.5}, {:>9.5}]  b' = [{:>9.5}, {:>9.5}, {:>9.5}]  {:6.1} s  {}",
                    f.name(),
                    p.nt,
                    p.a[0],
                    p.a[1],
                    p.a[2],
                    p.b[0],
                    p.b[1],
                    p.b[2],
                    p.seconds,
                    if p.status == "ok" { "" } else { &p.status }
                );
            }
            results.push((f, pts));
        }
        let mut csv = String::from("formulation,nt,a2,a3,a4,b2,b3,b4,seconds,status\n");
        for (f, pts) in &results {
            for p in pts {
                let _ = writeln!(
                    csv,
                    "{},{},{:.8e},{:.8e},{:.8e},{:.8e},{:.8e},{:.8e},{:.3},{}",
                    f.name(),
                    p.nt,
                    p.a[0],
                    p.a[1],
                    p.a[2],
                    p.b[0],
                    p.b[1],
                    p.b[2],
                    p.seconds,
                    p.status
                );
            }
        }
        std::fs::write(&csv_path, csv).expect("csv");
        draw_figure(case, &results, &out, png_size);
    }
    if cost && !from_csv {
        equal_accuracy_cost(mesh);
    }
}

/// Read the CSV written by an earlier run.
fn read_csv(text: &str) -> Vec<(Formulation, Vec<Point>)> {
    let mut results: Vec<(Formulation, Vec<Point>)> = Vec::new();
    for line in text.lines().skip(1) {
        let c: Vec<&str> = line.splitn(10, ',').collect();
        let f = Formulation::parse(c[0]).expect("a formulation");
        let num = |k: usize| c[k].parse::<f64>().unwrap_or(f64::NAN);
        let p = Point {
            nt: c[1].parse().expect("NT"),
            a: [num(2), num(3), num(4)],
            b: [num(5), num(6), num(7)],
            seconds: num(8),
            status: c[9].to_string(),
        };
        match results.iter_mut().find(|(g, _)| *g == f) {
            Some((_, v)) => v.push(p),
            None => results.push((f, vec![p])),
        }
    }
    results
}

/// Six panels, a' above b', one curve per formulation. Panels whose values are all below 0.002
/// (zero by theory) are drawn on the range +-0.01 as the paper does, instead of magnifying the
/// round-off.
fn draw_figure(
    case: &Case,
    results: &[(Formulation, Vec<Point>)],
    out: &std::path::Path,
    size: (u32, u32),
) {
    {
        let j = case.forced.index() + 2;
        let names = ["sway", "heave", "roll"];
        let mut data: Vec<(String, String, Vec<Curve>)> = Vec::new();
        for (kind, get) in [("a", 0usize), ("b", 1usize)] {
            for i in 0..3 {
                let title = format!(
                    "{} coefficients due to {}: {kind}'{}{}",
                    ["Sway", "Heave", "Roll"][i],
                    names[case.forced.index()],
                    i + 2,
                    j
                );
                let series = results
                    .iter()
                    .map(|(f, pts)| {
                        let ok: Vec<&Point> = pts.iter().filter(|p| p.status == "ok").collect();
                        let x = ok.iter().map(|p| p.nt as f64).collect();
                        let y = ok
                            .iter()
                            .map(|p| if get == 0 { p.a[i] } else { p.b[i] })
                            .collect();
                        (f.name().to_string(), x, y)
                    })
                    .collect();
                data.push((title, format!("{kind}'{}{}", i + 2, j), series));
            }
        }
        let nt_min = results
            .iter()
            .flat_map(|(_, p)| p.iter().map(|p| p.nt as f64))
            .fold(f64::INFINITY, f64::min);
        let range_x = [nt_min, nt_min];
        let range_y = [-0.01, 0.01];
        for (_, _, series) in data.iter_mut() {
            let small = series
                .iter()
                .all(|(_, _, y)| y.iter().all(|v| v.abs() < 0.002));
            if small {
                series.push((
                    "(axis +-0.01)".to_string(),
                    range_x.to_vec(),
                    range_y.to_vec(),
                ));
            }
        }
        let panels: Vec<Panel> = data
            .iter()
            .map(|(title, yl, series)| Panel {
                title,
                y_label: yl,
                x_label: "NT (dt = T/NT)",
                series: series
                    .iter()
                    .map(|(l, x, y)| Series { label: l, x, y })
                    .collect(),
            })
            .collect();
        let png = out.join(format!("{}.png", case.name));
        if let Err(e) = draw(&png, size.0, size.1, 3, &panels) {
            eprintln!("{e}");
        }
    }
}

/// Issue 6, point 3: the wall time backward differencing needs to reach the accuracy bandyk
/// reaches at NT = 20, semicircle in heave; the error is the larger relative error of a'33 and
/// b'33 against bandyk at NT = 300. Backward differencing is run at NT = 300, 600, 1200; when
/// none of them reaches the target, the NT it needs is extrapolated from its measured
/// first-order convergence and the wall time from its measured cost per step.
fn equal_accuracy_cost(mesh: Mesh) {
    let case = CASES.iter().find(|c| c.figure == 7).expect("fig. 7");
    let reference = run_point(case, Formulation::Bandyk, mesh, 300);
    let err = |p: &Point| {
        let ea = (p.a[1] / reference.a[1] - 1.0).abs();
        let eb = (p.b[1] / reference.b[1] - 1.0).abs();
        ea.max(eb)
    };
    let b20 = run_point(case, Formulation::Bandyk, mesh, 20);
    let target = err(&b20);
    outln!(
        "\nEqual-accuracy cost, semicircle heave: bandyk NT = 20 has error {:.3e} (the larger of a'33, b'33 against bandyk NT = 300) in {:.2} s",
        target,
        b20.seconds
    );
    let mut last: Option<(usize, f64)> = None;
    for nt in [20, 300, 600, 1200] {
        let p = run_point(case, Formulation::BackwardDifference, mesh, nt);
        let e = err(&p);
        outln!(
            "  backward_difference NT = {nt}: error {e:.3e} in {:.2} s",
            p.seconds
        );
        if e <= target {
            outln!(
                "  backward differencing reaches it at NT = {nt} in {:.2} s: {:.1} times the wall time of bandyk at NT = 20",
                p.seconds,
                p.seconds / b20.seconds
            );
            return;
        }
        if let Some((n0, e0)) = last {
            outln!(
                "    observed order between NT = {n0} and {nt}: {:.2}",
                (e0 / e).ln() / (nt as f64 / n0 as f64).ln()
            );
        }
        last = Some((nt, e));
        if nt == 1200 {
            let needed = nt as f64 * e / target;
            let seconds = p.seconds * needed / nt as f64;
            outln!(
                "  backward differencing would need NT = {needed:.0} (first order from NT = 1200) and about {seconds:.0} s: {:.0} times the wall time of bandyk at NT = 20 (extrapolated)",
                seconds / b20.seconds
            );
        }
    }
}
