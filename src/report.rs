//! Text output: time series as CSV (columns named like the FMU's outputs) and small JSON
//! writers for the command line.

use crate::config::{Dof, PROBES};
use crate::sim::Outputs;
use std::fmt::Write;

/// CSV column names, in order.
pub fn csv_columns() -> Vec<String> {
    let mut c = vec!["time".to_string()];
    for d in Dof::ALL {
        for q in ["position", "velocity", "acceleration"] {
            c.push(format!("body.{}.{q}", d.name()));
        }
    }
    for d in Dof::ALL {
        for q in [
            "total",
            "phi_t",
            "velocity_squared",
            "hydrostatic",
            "memory",
        ] {
            c.push(format!("force.{}.{q}", d.name()));
        }
    }
    for i in Dof::ALL {
        for j in Dof::ALL {
            c.push(format!("impulsive_added_mass.{}_{}", i.name(), j.name()));
        }
    }
    for k in 1..=PROBES {
        c.push(format!("wave.{k}.elevation"));
    }
    c
}

/// The values of one row, in the order of [`csv_columns`].
pub fn csv_values(o: &Outputs) -> Vec<f64> {
    let mut v = vec![o.time];
    for i in 0..3 {
        v.extend([o.position[i], o.velocity[i], o.acceleration[i]]);
    }
    for i in 0..3 {
        v.extend([
            o.force_total[i],
            o.force_phi_t[i],
            o.force_velocity_squared[i],
            o.force_hydrostatic[i],
            o.force_memory[i],
        ]);
    }
    for row in &o.impulsive_added_mass {
        v.extend(row);
    }
    v.extend(o.probe_elevation);
    v
}

/// One CSV line of values, printed with full round-trip precision.
pub fn csv_line(values: &[f64]) -> String {
    let vals: Vec<String> = values.iter().map(|v| format!("{v:e}")).collect();
    vals.join(",") + "\n"
}

/// A whole time series as CSV text (values printed with full round-trip precision).
pub fn csv(series: &[Outputs]) -> String {
    let mut s = csv_columns().join(",");
    s.push('\n');
    for o in series {
        s.push_str(&csv_line(&csv_values(o)));
    }
    s
}

/// A JSON number (finite values only; others become `null`).
pub fn json_number(v: f64) -> String {
    if v.is_finite() {
        format!("{v:e}")
    } else {
        "null".into()
    }
}

/// A JSON array of numbers.
pub fn json_array(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| json_number(*x)).collect();
    format!("[{}]", items.join(", "))
}

/// A JSON string with the necessary escapes.
pub fn json_string(s: &str) -> String {
    let mut o = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            '\n' => o.push_str("\\n"),
            c if (c as u32) < 0x20 => {
                let _ = write!(o, "\\u{:04x}", c as u32);
            }
            c => o.push(c),
        }
    }
    o.push('"');
    o
}
