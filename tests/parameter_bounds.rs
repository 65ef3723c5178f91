//! The parameter space, driven from the variable table: every parameter at its bounds, just
//! outside them, and at zero, -1, NaN, +-infinity and absurdly large values, set through the FMU's
//! instance layer (the code behind both FMI versions) on a small configuration.
//!
//! Each value must give either
//! - a refusal by the setter (non-finite, wrong item) naming the parameter, or
//! - an error at the end of initialization naming the parameter and, for a value outside the
//!   declared `min`/`max`, its valid range, or naming the parameter it conflicts with, or
//! - a run of a few steps with finite outputs, or a numerical error saying what happened.
//!
//! A value outside the declared range must never initialize. Also covered: a circle above the
//! water, a self-intersecting offsets contour, and the ranges written in the model description
//! and in `docs/fmu.md`.

use accpot::ErrorKind;
use accpot::fmi::instance::{Access, Instance};
use accpot::fmi::variables::{Causality, Kind, Table, Value, Variable};
use std::path::PathBuf;

/// The small configuration of the other FMU tests (16 panels, a short free surface).
fn tiny() -> Vec<(&'static str, Value)> {
    vec![
        ("mesh.body_panels", Value::Integer(16)),
        ("mesh.fs_nodes_per_wavelength", Value::Real(8.0)),
        ("mesh.fs_wavelengths", Value::Real(0.5)),
        ("mesh.beach_wavelengths", Value::Real(0.5)),
        ("mesh.fs_refinement", Value::Real(1.0)),
        ("probe.1.y", Value::Real(12.0)),
        ("probe.2.y", Value::Real(15.0)),
        ("probe.3.y", Value::Real(20.0)),
        ("probe.4.y", Value::Real(25.0)),
    ]
}

fn access(k: Kind) -> Access {
    match k {
        Kind::Real => Access::Real,
        Kind::Integer | Kind::Enumeration(_) => Access::Fmi2Integer,
        Kind::Boolean => Access::Boolean,
        Kind::String => Access::String,
    }
}

fn instance() -> Instance {
    let resources = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fmu/resources");
    let mut i = Instance::new(
        "bounds",
        &Table::get().token(),
        Some(resources),
        Box::new(|_, _, _| {}),
        false,
    )
    .unwrap();
    i.setup_experiment(0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    for (n, v) in tiny() {
        set(&mut i, n, v).unwrap();
    }
    i
}

fn set(i: &mut Instance, name: &str, v: Value) -> accpot::Result<()> {
    let var = Table::get().by_name(name).unwrap();
    i.set(&[var.vr], vec![v], access(var.kind))
}

/// What became of one value.
#[derive(Debug)]
enum Outcome {
    Refused(String),
    InitError(ErrorKind, String),
    Ran,
    RunError(String),
}

const STEPS: usize = 3;

/// Set `extra` (in order) on the tiny configuration, initialize, and run a few steps.
fn try_values(extra: &[(&str, Value)]) -> Outcome {
    let mut i = instance();
    for (n, v) in extra {
        if let Err(e) = set(&mut i, n, v.clone()) {
            return Outcome::Refused(e.message().to_string());
        }
    }
    if let Err(e) = i.exit_initialization_mode() {
        return Outcome::InitError(e.kind(), e.message().to_string());
    }
    let outputs: Vec<u32> = Table::get()
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.vr)
        .collect();
    let h = 0.05;
    for k in 0..STEPS {
        if let Err(e) = i.do_step(k as f64 * h, h) {
            assert_eq!(e.kind(), ErrorKind::Numerical, "{extra:?}: {e}");
            return Outcome::RunError(e.message().to_string());
        }
        let values = i.get(&outputs, Access::Real).unwrap();
        for (v, x) in outputs.iter().zip(values) {
            let Value::Real(x) = x else { unreachable!() };
            assert!(
                x.is_finite(),
                "{extra:?}: output {v} = {x} after a successful step"
            );
        }
    }
    Outcome::Ran
}

/// The parameters whose names appear in `m`.
fn named_parameters(m: &str) -> Vec<&'static str> {
    Table::get()
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Parameter && m.contains(v.name.as_str()))
        .map(|v| v.name.as_str())
        .collect()
}

/// Shape-dependent parameters are tested on the shape that uses them.
fn context(v: &Variable) -> Vec<(&'static str, Value)> {
    match v.name.as_str() {
        "section.beam" | "section.draft" => vec![("section.shape", Value::Integer(2))],
        _ => Vec::new(),
    }
}

/// A number as `Config::validate` writes a bound.
fn fmt(x: f64) -> String {
    format!("{x}")
}

/// A number for the test's own messages.
fn short(x: f64) -> String {
    if x.abs() > 1e6 {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Whether `Config::validate` refuses a parameter at its declared bound `x` (an open bound,
/// such as a radius that must be above 0), in the context the parameter is checked in.
fn bound_is_open(v: &Variable, x: f64) -> bool {
    use accpot::Config;
    use accpot::fmi::variables::Binding;
    let Binding::Param(p) = v.binding else {
        return false;
    };
    let mut c = Config::default();
    if matches!(v.name.as_str(), "section.beam" | "section.draft") {
        c.section.shape = accpot::SectionShape::Box;
    }
    let value = match v.kind {
        Kind::Integer => Value::Integer(x as i64),
        _ => Value::Real(x),
    };
    p.set(&mut c, &v.name, value).unwrap();
    c.validate().is_err()
}

/// The test values of a real parameter: bounds, just outside, and the usual suspects.
fn real_values(v: &Variable) -> Vec<(f64, bool)> {
    // (value, outside the valid range)
    let mut xs = Vec::new();
    let open_min = v.min.is_some_and(|m| bound_is_open(v, m));
    let outside = |x: f64| {
        !x.is_finite()
            || v.min.is_some_and(|m| x < m || (x == m && open_min))
            || v.max.is_some_and(|m| x > m)
    };
    for b in [v.min, v.max].into_iter().flatten() {
        xs.push(b);
    }
    if let Some(m) = v.min {
        xs.push(m - (1e-6 * m.abs()).max(1e-3));
    }
    if let Some(m) = v.max {
        xs.push(m + (1e-6 * m.abs()).max(1e-3));
    }
    for x in [
        0.0,
        -1.0,
        1e300,
        -1e300,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ] {
        xs.push(x);
    }
    xs.into_iter().map(|x| (x, outside(x))).collect()
}

#[derive(Default)]
struct Tally {
    failures: Vec<String>,
    values: usize,
    refused: usize,
    init_errors: usize,
    ran: usize,
    run_errors: usize,
}

fn judge(t: &mut Tally, name: &str, shown: &str, outside: bool, range: &[String], o: &Outcome) {
    t.values += 1;
    let show = std::env::var_os("ACCPOT_SHOW").is_some();
    let failure = match o {
        Outcome::Refused(m) => {
            t.refused += 1;
            (!m.contains(name))
                .then(|| format!("{name} = {shown}: the refusal does not name it: {m}"))
        }
        Outcome::InitError(kind, m) => {
            t.init_errors += 1;
            if show {
                println!("  {name} = {shown}: {m}");
            }
            if outside {
                (!(m.contains(name) && range.iter().any(|b| m.contains(b.as_str())))).then(|| {
                    format!(
                        "{name} = {shown} (outside {range:?}): the error must name the parameter and its range: {m}"
                    )
                })
            } else if named_parameters(m).is_empty() {
                Some(format!(
                    "{name} = {shown}: the initialization error names no parameter: {m}"
                ))
            } else {
                (!matches!(
                    kind,
                    ErrorKind::InvalidParameter | ErrorKind::Numerical | ErrorKind::Offsets
                ))
                .then(|| format!("{name} = {shown}: {kind:?}: {m}"))
            }
        }
        Outcome::Ran => {
            t.ran += 1;
            outside
                .then(|| format!("{name} = {shown} is outside {range:?} but initialized and ran"))
        }
        Outcome::RunError(m) => {
            t.run_errors += 1;
            if show {
                println!("  {name} = {shown}: run: {m}");
            }
            outside.then(|| format!("{name} = {shown} is outside {range:?} but initialized"))
        }
    };
    t.failures.extend(failure);
}

/// The declared bounds as `Config::validate` writes them; an error for a value outside the
/// declared range must quote one of them.
fn bounds(v: &Variable) -> Vec<String> {
    [v.min, v.max].into_iter().flatten().map(fmt).collect()
}

#[test]
fn every_real_parameter_at_and_beyond_its_bounds() {
    let mut t = Tally::default();
    let mut params = 0;
    for v in &Table::get().variables {
        if v.causality != Causality::Parameter || v.kind != Kind::Real {
            continue;
        }
        params += 1;
        let range = bounds(v);
        for (x, outside) in real_values(v) {
            let mut values = context(v);
            values.push((v.name.as_str(), Value::Real(x)));
            let o = try_values(&values);
            judge(&mut t, &v.name, &short(x), outside, &range, &o);
        }
    }
    println!(
        "real parameters: {params}, values tried: {}, refused by the setter: {}, initialization errors: {}, runs: {}, numerical errors in the run: {}",
        t.values, t.refused, t.init_errors, t.ran, t.run_errors
    );
    assert!(params >= 40, "{params}");
    assert!(t.failures.is_empty(), "{:#?}", t.failures);
}

/// The integer-like test values of a parameter: its items or bounds, just outside, and
/// absurdly large counts.
fn integer_values(v: &Variable) -> Vec<(i64, bool)> {
    let (lo, hi) = match v.kind {
        Kind::Enumeration(e) => (1, e.items().len() as i64),
        _ => (v.min.unwrap() as i64, v.max.unwrap() as i64),
    };
    let mut xs: Vec<i64> = match v.kind {
        Kind::Enumeration(_) => (lo..=hi).collect(),
        _ => vec![lo, hi],
    };
    xs.extend([lo - 1, hi + 1, 0, -1, i32::MAX as i64, i64::MAX, i64::MIN]);
    xs.sort_unstable();
    xs.dedup();
    xs.into_iter().map(|x| (x, x < lo || x > hi)).collect()
}

#[test]
fn every_integer_and_enumeration_parameter_at_and_beyond_its_bounds() {
    let mut t = Tally::default();
    let mut params = 0;
    for v in &Table::get().variables {
        if v.causality != Causality::Parameter
            || !matches!(v.kind, Kind::Integer | Kind::Enumeration(_))
        {
            continue;
        }
        params += 1;
        let range = match v.kind {
            Kind::Enumeration(e) => vec![format!("1..={}", e.items().len())],
            _ => bounds(v),
        };
        for (x, outside) in integer_values(v) {
            let o = try_values(&[(v.name.as_str(), Value::Integer(x))]);
            judge(&mut t, &v.name, &x.to_string(), outside, &range, &o);
        }
    }
    println!(
        "integer and enumeration parameters: {params}, values tried: {}, refused by the setter: {}, initialization errors: {}, runs: {}, numerical errors in the run: {}",
        t.values, t.refused, t.init_errors, t.ran, t.run_errors
    );
    assert!(params >= 6, "{params}");
    assert!(t.failures.is_empty(), "{:#?}", t.failures);
}

fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let p = dir.join(format!("{}-{name}", std::process::id()));
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn boolean_and_string_parameters_and_offsets_files() {
    let mut t = Tally::default();
    for b in [true, false] {
        let o = try_values(&[("fluid.free_surface", Value::Boolean(b))]);
        judge(&mut t, "fluid.free_surface", &b.to_string(), false, &[], &o);
    }
    // A contour that crosses itself (a figure of eight), one that is open, and a good one.
    let crossing = temp_file("eight.txt", "-10 10\n10 -10\n10 4\n-10 -10\n-10 10\n");
    let open = temp_file("open.txt", "-10 10\n-10 -10\n10 -10\n10 10\n");
    let offsets = |file: &str| {
        try_values(&[
            ("section.shape", Value::Integer(3)),
            ("section.offsets_file", Value::String(file.into())),
        ])
    };
    for (file, expect_ok, what) in [
        ("box.txt", true, ""),
        ("hull.txt", true, ""),
        ("", false, "section.offsets_file"),
        ("missing.txt", false, "missing.txt"),
        (crossing.to_str().unwrap(), false, "intersects itself"),
        (open.to_str().unwrap(), false, "open"),
    ] {
        let o = offsets(file);
        match (&o, expect_ok) {
            (Outcome::Ran, true) => t.ran += 1,
            (Outcome::InitError(kind, m), false) => {
                t.init_errors += 1;
                assert!(
                    m.contains(what) && m.contains("section.offsets_file"),
                    "{file}: {kind:?}: {m}"
                );
            }
            _ => panic!("offsets file {file:?}: {o:?}"),
        }
        t.values += 1;
    }
    // With another shape the file is not read.
    let o = try_values(&[(
        "section.offsets_file",
        Value::String(crossing.to_str().unwrap().into()),
    )]);
    assert!(matches!(o, Outcome::Ran), "{o:?}");
    println!(
        "boolean, string and offsets cases: {}, initialization errors: {}, runs: {}",
        t.values + 1,
        t.init_errors,
        t.ran + 1
    );
    assert!(t.failures.is_empty(), "{:#?}", t.failures);
}

#[test]
fn a_circle_above_the_water_is_refused_at_initialization() {
    // Centre 15 m above calm water: the parameter and its range.
    let o = try_values(&[("section.submergence", Value::Real(-15.0))]);
    let Outcome::InitError(_, m) = o else {
        panic!("{o:?}")
    };
    assert!(
        m.contains("section.submergence") && m.contains("[0, 10000]"),
        "{m}"
    );
    // Lifted out of the water by its initial heave position: what happened and what sets it.
    let o = try_values(&[("motion.heave.initial_position", Value::Real(15.0))]);
    let Outcome::InitError(kind, m) = o else {
        panic!("{o:?}")
    };
    assert_eq!(kind, ErrorKind::Numerical);
    assert!(
        m.contains("out of the water") && m.contains("motion.heave.initial_position = 15"),
        "{m}"
    );
}

/// Every parameter `Config::validate` bounds declares the bound: a parameter declared
/// unbounded accepts any finite value in validation (its limits, such as a probe on the grid,
/// are checked against the built simulation and named there).
#[test]
fn undeclared_bounds_do_not_exist() {
    use accpot::Config;
    use accpot::fmi::variables::Binding;
    for v in &Table::get().variables {
        let Binding::Param(p) = v.binding else {
            continue;
        };
        if v.kind != Kind::Real {
            continue;
        }
        for (bound, x) in [(v.min, -1e300), (v.max, 1e300)] {
            if bound.is_some() {
                continue;
            }
            let mut c = Config::default();
            p.set(&mut c, &v.name, Value::Real(x)).unwrap();
            assert!(
                c.validate().is_ok(),
                "{} = {x:e} is refused by Config::validate but has no declared bound",
                v.name
            );
        }
    }
}

/// The model descriptions of both versions carry exactly the table's min/max.
#[test]
fn model_descriptions_declare_the_ranges() {
    use accpot::fmi::model_description::{FmiVersion, model_description};
    for version in [FmiVersion::Fmi2, FmiVersion::Fmi3] {
        let xml = model_description(version);
        let mut checked = 0;
        for v in &Table::get().variables {
            if v.causality != Causality::Parameter {
                continue;
            }
            let at = xml
                .find(&format!("name=\"{}\"", v.name))
                .unwrap_or_else(|| panic!("{version:?}: {}", v.name));
            let element = &xml[at..at + xml[at..].find('>').unwrap()];
            let element = if version == FmiVersion::Fmi2 {
                // FMI 2: the range is on the type element after the ScalarVariable.
                let end = at + xml[at..].find("</ScalarVariable>").unwrap();
                &xml[at..end]
            } else {
                element
            };
            for (attr, bound) in [("min", v.min), ("max", v.max)] {
                let has = element.contains(&format!(" {attr}=\""));
                assert_eq!(
                    has,
                    bound.is_some(),
                    "{version:?} {}: {attr} in {element}",
                    v.name
                );
                if let Some(b) = bound {
                    let text = if v.kind == Kind::Integer {
                        format!(" {attr}=\"{}\"", b as i64)
                    } else {
                        format!(" {attr}=\"{b:?}\"")
                    };
                    assert!(
                        element.contains(&text),
                        "{version:?} {}: {text} in {element}",
                        v.name
                    );
                }
                checked += usize::from(bound.is_some());
            }
        }
        assert!(checked > 50, "{checked}");
    }
}

/// The parameter table of `docs/fmu.md`, generated from the variable table.
fn documented_table() -> String {
    let mut s = String::from(
        "| parameter | type | unit | min | max | default | meaning |\n|---|---|---|---|---|---|---|\n",
    );
    for v in &Table::get().variables {
        if v.causality != Causality::Parameter {
            continue;
        }
        let ty = match v.kind {
            Kind::Real => "Real".to_string(),
            Kind::Integer => "Integer".to_string(),
            Kind::Boolean => "Boolean".to_string(),
            Kind::String => "String".to_string(),
            Kind::Enumeration(e) => e.type_name().to_string(),
        };
        let b = |x: Option<f64>| match x {
            Some(x) if bound_is_open(v, x) => format!("> {x}"),
            Some(x) => format!("{x}"),
            None => "-".into(),
        };
        let start = match v.start().unwrap() {
            Value::Real(x) => format!("{x}"),
            Value::Integer(i) => match v.kind {
                Kind::Enumeration(e) => e.items()[i as usize - 1].to_string(),
                _ => i.to_string(),
            },
            Value::Boolean(x) => x.to_string(),
            Value::String(x) if x.is_empty() => "(none)".into(),
            Value::String(x) => x,
        };
        s.push_str(&format!(
            "| `{}` | {ty} | {} | {} | {} | {start} | {} |\n",
            v.name,
            v.unit.map(|u| u.name).unwrap_or(""),
            b(v.min),
            b(v.max),
            v.description.replace('|', "\\|")
        ));
    }
    s
}

/// The input and output table of `docs/fmu.md`, generated from the variable table.
fn documented_inputs_and_outputs() -> String {
    let mut s = String::from("| variable | causality | unit | meaning |\n|---|---|---|---|\n");
    for v in &Table::get().variables {
        if !matches!(v.causality, Causality::Input | Causality::Output) {
            continue;
        }
        s.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            v.name,
            v.causality.name(),
            v.unit.map(|u| u.name).unwrap_or(""),
            v.description.replace('|', "\\|")
        ));
    }
    s
}

/// The text between `<!-- what: begin -->` and `<!-- what: end -->` in docs/fmu.md is `want`
/// (with `ACCPOT_WRITE_DOCS` set, it is rewritten to it).
fn check_generated_docs(what: &str, want: &str) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("docs/fmu.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let begin = format!("<!-- {what}: begin -->\n");
    let end = format!("<!-- {what}: end -->");
    let (a, b) = match (text.find(&begin), text.find(&end)) {
        (Some(a), Some(b)) => (a + begin.len(), b),
        _ => panic!("docs/fmu.md has no {what} table between {begin:?} and {end:?}"),
    };
    if text[a..b] != *want {
        if std::env::var_os("ACCPOT_WRITE_DOCS").is_some() {
            std::fs::write(&path, format!("{}{want}{}", &text[..a], &text[b..])).unwrap();
        } else {
            panic!(
                "the {what} table in docs/fmu.md is stale; rerun with ACCPOT_WRITE_DOCS=1 to rewrite it:\n{want}"
            );
        }
    }
}

#[test]
fn docs_list_every_parameter_range() {
    check_generated_docs("parameters", &documented_table());
}

#[test]
fn docs_list_every_input_and_output() {
    check_generated_docs("inputs and outputs", &documented_inputs_and_outputs());
}

#[test]
fn a_clearance_below_a_tenth_of_the_near_spacing_is_refused() {
    // The near spacing of the default grid is 0.096 m: 1e-4 m is inside the declared range of
    // mesh.fs_clearance but too close to the waterline for the grid.
    let mut c = accpot::Config::default();
    c.mesh.fs_clearance = 1e-4;
    let e = accpot::Simulation::new(c.clone()).expect_err("refused");
    assert_eq!(e.kind(), ErrorKind::InvalidParameter);
    let m = e.to_string();
    assert!(
        m.contains("mesh.fs_clearance") && m.contains("a tenth"),
        "{m}"
    );
    c.mesh.fs_clearance = 0.02;
    accpot::Simulation::new(c).expect("a fifth of the near spacing is accepted");
}
