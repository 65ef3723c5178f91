//! The main job on its embedded default: the paper's forced heave of the half-submerged circle
//! (R = 10 m, amplitude 0.1 m, sigma = 1.6 rad/s), compared with the frequency-domain reference,
//! written as CSV, JSON and a PNG plot.

use crate::analysis::forced_coefficients;
use crate::config::{Config, Dof};
use crate::error::{Error, ErrorKind, Result};
use crate::plot::{Panel, Series, draw};
use crate::report::{csv, json_array, json_number};
use std::path::Path;

/// The reference data set (copied from the paper's reference files, see `tests/data/README.md`).
pub const REFERENCE_JSON: &str = include_str!("../tests/data/paper-cases.json");

/// Reference (added mass, damping) per rho of `section` ("semicircle" or "box") for response
/// `i` to motion `j` (0 = sway, 1 = heave, 2 = roll).
pub fn reference(section: &str, i: usize, j: usize) -> Option<(f64, f64)> {
    let v: serde_json::Value = serde_json::from_str(REFERENCE_JSON).ok()?;
    let s = v.get("sections")?.get(section)?;
    let a = s.get("added_mass_over_rho")?.get(i)?.get(j)?.as_f64()?;
    let b = s.get("damping_over_rho")?.get(i)?.get(j)?.as_f64()?;
    Some((a, b))
}

/// Steps per period of the demo run (the solver's default step).
const STEPS_PER_PERIOD: usize = 20;

/// Run the demo and write `demo.csv`, `demo.json` and `demo.png` into `dir`; returns the text
/// report.
pub fn run(dir: &Path) -> Result<String> {
    let io = |e: std::io::Error| {
        Error::new(
            ErrorKind::InvalidInput,
            format!("cannot write to {}: {e}", dir.display()),
        )
    };
    std::fs::create_dir_all(dir).map_err(io)?;
    let config = Config::default();
    let rho = config.fluid.density;
    let t = std::time::Instant::now();
    let c = forced_coefficients(&config, Dof::Heave, 7, STEPS_PER_PERIOD)?;
    let wall = t.elapsed().as_secs_f64();
    let (a_ref, b_ref) = reference("semicircle", 1, 1).expect("reference data present");
    let a = c.added_mass[1] / rho;
    let b = c.damping[1] / rho;
    let simulated = c.series.last().map(|o| o.time).unwrap_or(0.0);
    let mut report = format!(
        "accpot demo: forced heave of the half-submerged circle, R = 10 m, amplitude 0.1 m, sigma = 1.6 rad/s\n\
         {} time steps of T/{STEPS_PER_PERIOD} over 7 periods ({simulated:.2} s simulated) in {wall:.2} s wall time\n\n\
         heave coefficients per unit length (over rho):\n\
         {:<22}{:>12}{:>12}{:>10}\n\
         {:<22}{:>12.4}{:>12.4}{:>9.2}%\n\
         {:<22}{:>12.4}{:>12.4}{:>9.2}%\n\
         non-dimensional: a'33 = {:.5}, b'33 = {:.5}\n",
        c.series.len() - 1,
        "",
        "accpot",
        "reference",
        "error",
        "added mass a33 [m2]",
        a,
        a_ref,
        100.0 * (a / a_ref - 1.0),
        "damping b33 [m2/s]",
        b,
        b_ref,
        100.0 * (b / b_ref - 1.0),
        c.added_mass_nd[1],
        c.damping_nd[1],
    );
    std::fs::write(dir.join("demo.csv"), csv(&c.series)).map_err(io)?;
    let json = format!(
        "{{\"case\": \"semicircle forced heave, R = 10 m, amplitude 0.1 m, sigma = 1.6 rad/s\", \"added_mass\": {}, \"damping\": {}, \"added_mass_nd\": {}, \"damping_nd\": {}, \"reference_added_mass_33\": {}, \"reference_damping_33\": {}, \"wall_time_s\": {}}}\n",
        json_array(&c.added_mass),
        json_array(&c.damping),
        json_array(&c.added_mass_nd),
        json_array(&c.damping_nd),
        json_number(a_ref * rho),
        json_number(b_ref * rho),
        json_number(wall)
    );
    std::fs::write(dir.join("demo.json"), json).map_err(io)?;
    let t: Vec<f64> = c.series.iter().map(|o| o.time).collect();
    let kn = |f: &dyn Fn(&crate::sim::Outputs) -> f64| -> Vec<f64> {
        c.series.iter().map(|o| f(o) / 1e3).collect()
    };
    let x: Vec<f64> = c.series.iter().map(|o| o.position[1]).collect();
    let static_buoyancy = c.series[0].force_hydrostatic[1];
    let f_total = kn(&|o| o.force_total[1] - static_buoyancy);
    let f_phit = kn(&|o| o.force_phi_t[1]);
    let f_v2 = kn(&|o| o.force_velocity_squared[1]);
    let f_hs = kn(&|o| o.force_hydrostatic[1] - static_buoyancy);
    let f_mem = kn(&|o| o.force_memory[1] - static_buoyancy);
    let probe: Vec<f64> = c.series.iter().map(|o| o.probe_elevation[0]).collect();
    let probe2: Vec<f64> = c.series.iter().map(|o| o.probe_elevation[2]).collect();
    let panels = [
        Panel {
            title: "Forced heave motion",
            y_label: "heave [m]",
            x_label: "time [s]",
            series: vec![Series {
                label: "heave position (ramped in)",
                x: &t,
                y: &x,
            }],
        },
        Panel {
            title: "Heave force parts (static buoyancy removed)",
            y_label: "force [kN/m]",
            x_label: "time [s]",
            series: vec![
                Series {
                    label: "total",
                    x: &t,
                    y: &f_total,
                },
                Series {
                    label: "phi_t",
                    x: &t,
                    y: &f_phit,
                },
                Series {
                    label: "hydrostatic",
                    x: &t,
                    y: &f_hs,
                },
                Series {
                    label: "velocity squared",
                    x: &t,
                    y: &f_v2,
                },
            ],
        },
        Panel {
            title: "Memory force F* and total",
            y_label: "force [kN/m]",
            x_label: "time [s]",
            series: vec![
                Series {
                    label: "F* (memory)",
                    x: &t,
                    y: &f_mem,
                },
                Series {
                    label: "total",
                    x: &t,
                    y: &f_total,
                },
            ],
        },
        Panel {
            title: "Radiated waves",
            y_label: "elevation [m]",
            x_label: "time [s]",
            series: vec![
                Series {
                    label: "probe 1 (y = 15 m)",
                    x: &t,
                    y: &probe,
                },
                Series {
                    label: "probe 3 (y = 60 m)",
                    x: &t,
                    y: &probe2,
                },
            ],
        },
    ];
    draw(&dir.join("demo.png"), 1400, 900, 2, &panels)?;
    report += &format!(
        "\nwrote {0}/demo.csv (time series), {0}/demo.json (coefficients), {0}/demo.png (plot)\n",
        dir.display()
    );
    Ok(report)
}
