//! Run the Rust library directly and print the outputs as CSV, the reference the FMU tests
//! compare against (same configuration, same communication grid).
//!
//! `cargo run --release --example reference_csv -- STOP STEP [name=value ...] [--input FILE]`
//!
//! Parameters use the FMU names (`motion.heave.mode=input`, `section.radius=5`). With
//! `--input FILE` (CSV: `time,<input names...>`), before the step from t_{k-1} to t_k the inputs
//! of the latest row not after t_{k-1} are set (and at t = 0 before the first output row).

#[macro_use]
#[path = "support/out.rs"]
mod out;

use accpot::fmi::variables::{Binding, Kind, Table, Value};
use accpot::{Config, Inputs, Simulation};

fn fail(m: &str) -> ! {
    eprintln!("reference_csv: {m}");
    std::process::exit(1)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        fail("usage: reference_csv STOP STEP [name=value ...] [--input FILE]");
    }
    let stop: f64 = args[0]
        .parse()
        .unwrap_or_else(|_| fail("STOP must be a number"));
    let step: f64 = args[1]
        .parse()
        .unwrap_or_else(|_| fail("STEP must be a number"));
    let table = Table::get();
    let mut config = Config::default();
    let mut input_rows: Vec<(f64, Vec<(usize, f64)>)> = Vec::new();
    let mut it = args[2..].iter();
    while let Some(a) = it.next() {
        if a == "--input" {
            let file = it.next().unwrap_or_else(|| fail("--input needs a file"));
            let text =
                std::fs::read_to_string(file).unwrap_or_else(|e| fail(&format!("{file}: {e}")));
            let mut lines = text.lines();
            let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
            let vars: Vec<usize> = header[1..]
                .iter()
                .map(|n| {
                    table
                        .variables
                        .iter()
                        .position(|v| v.name == *n && matches!(v.binding, Binding::Input(_)))
                        .unwrap_or_else(|| fail(&format!("{n} is not an input")))
                })
                .collect();
            for l in lines.filter(|l| !l.trim().is_empty()) {
                let x: Vec<f64> = l
                    .split(',')
                    .map(|s| s.trim().parse().unwrap_or_else(|_| fail(l)))
                    .collect();
                input_rows.push((
                    x[0],
                    vars.iter().copied().zip(x[1..].iter().copied()).collect(),
                ));
            }
            continue;
        }
        let (name, value) = a
            .split_once('=')
            .unwrap_or_else(|| fail(&format!("{a}: expected name=value")));
        let v = table
            .by_name(name)
            .unwrap_or_else(|| fail(&format!("unknown variable {name}")));
        let (Binding::Param(p) | Binding::ItemNumber(p)) = v.binding else {
            fail(&format!("{name} is not a parameter"))
        };
        let val = match v.kind {
            Kind::Real => Value::Real(value.parse().unwrap_or_else(|_| fail(value))),
            Kind::Integer => Value::Integer(value.parse().unwrap_or_else(|_| fail(value))),
            Kind::Boolean => Value::Boolean(value == "true" || value == "1"),
            Kind::String => Value::String(value.to_string()),
            Kind::Enumeration(e) => Value::Integer(
                e.value_of(value)
                    .or_else(|| value.parse().ok())
                    .unwrap_or_else(|| fail(value)),
            ),
        };
        p.set(&mut config, name, val)
            .unwrap_or_else(|e| fail(&e.to_string()));
    }
    let mut sim = Simulation::new(config).unwrap_or_else(|e| fail(&e.to_string()));
    let outputs: Vec<_> = table
        .variables
        .iter()
        .filter(|v| matches!(v.binding, Binding::Output(_)))
        .collect();
    let names: Vec<&str> = outputs.iter().map(|v| v.name.as_str()).collect();
    outln!("time,{}", names.join(","));
    let n = (stop / step).round() as usize;
    let mut inputs = Inputs::default();
    let apply = |t: f64, inputs: &mut Inputs, sim: &mut Simulation| {
        if let Some((_, row)) = input_rows.iter().rev().find(|(rt, _)| *rt <= t + 1e-12) {
            for &(k, x) in row {
                if let Binding::Input(f) = table.variables[k].binding {
                    f.set(inputs, x);
                }
            }
            sim.set_inputs(*inputs)
                .unwrap_or_else(|e| fail(&e.to_string()));
        }
    };
    // As a master does: inputs of t_{k-1} are set, then the step to t_k, then the outputs.
    for k in 0..=n {
        let t = k as f64 * step;
        if !input_rows.is_empty() {
            let t_set = if k == 0 { 0.0 } else { (k - 1) as f64 * step };
            apply(t_set, &mut inputs, &mut sim);
        }
        if k > 0 {
            sim.step_to(t).unwrap_or_else(|e| fail(&e.to_string()));
        }
        let o = sim.outputs();
        let row: Vec<String> = outputs
            .iter()
            .map(|v| match v.binding {
                Binding::Output(f) => format!("{:?}", f.get(o)),
                _ => unreachable!(),
            })
            .collect();
        outln!("{:?},{}", t, row.join(","));
    }
}
