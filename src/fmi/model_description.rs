//! `modelDescription.xml` for FMI 2.0 and FMI 3.0, generated from the variable table.
//!
//! FMI 2 `ModelStructure` refers to variables by 1-based index into `ModelVariables` (which has
//! no `time`); FMI 3 by value reference, with `time` as the one independent variable and units
//! carried by `TypeDefinitions/Float64Type` through `declaredType`.

use super::variables::{Binding, Causality, EnumType, Kind, Table, UNITS, Value, Variable};
use crate::config::Config;
use std::fmt::Write;

/// The model identifier: the shared object is `binaries/<platform>/accpot.so`.
pub const MODEL_IDENTIFIER: &str = "accpot";

/// The log categories the FMU uses.
pub const LOG_CATEGORIES: [(&str, &str); 3] = [
    (
        "logEvents",
        "Lifecycle: instantiation, initialization, termination, state handling",
    ),
    ("logStatusWarning", "Warnings"),
    ("logStatusError", "Errors (always reported)"),
];

/// Which FMI version to describe.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 2.0.
    Fmi2,
    /// FMI 3.0.
    Fmi3,
}

/// Escape text for an XML attribute value.
fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            c => o.push(c),
        }
    }
    o
}

fn num(x: f64) -> String {
    format!("{x:?}")
}

fn value_text(v: &Value) -> String {
    match v {
        Value::Real(x) => num(*x),
        Value::Integer(i) => i.to_string(),
        Value::Boolean(b) => b.to_string(),
        Value::String(s) => esc(s),
    }
}

fn range_attrs(v: &Variable) -> String {
    let mut s = String::new();
    let int = matches!(v.kind, Kind::Integer);
    for (name, x) in [("min", v.min), ("max", v.max)] {
        if let Some(x) = x {
            if int {
                let _ = write!(s, " {name}=\"{}\"", x as i64);
            } else {
                let _ = write!(s, " {name}=\"{}\"", num(x));
            }
        }
    }
    s
}

fn header(version: FmiVersion, token: &str) -> String {
    let (ver, tok) = match version {
        FmiVersion::Fmi2 => ("2.0", "guid"),
        FmiVersion::Fmi3 => ("3.0", "instantiationToken"),
    };
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"{ver}\" \
         modelName=\"accpot\" {tok}=\"{token}\" description=\"2D body-exact potential-flow \
         hydrodynamics of a body section (acceleration potential)\" version=\"{v}\" \
         generationTool=\"accpot {v}\">\n",
        v = env!("CARGO_PKG_VERSION")
    )
}

fn unit_definitions() -> String {
    let mut s = String::from("  <UnitDefinitions>\n");
    for u in UNITS {
        let mut base = String::new();
        for (n, e) in [("kg", u.kg), ("m", u.m), ("s", u.s), ("rad", u.rad)] {
            if e != 0 {
                let _ = write!(base, " {n}=\"{e}\"");
            }
        }
        let _ = writeln!(
            s,
            "    <Unit name=\"{}\"><BaseUnit{base}/></Unit>",
            esc(u.name)
        );
    }
    s.push_str("  </UnitDefinitions>\n");
    s
}

fn log_categories() -> String {
    let mut s = String::from("  <LogCategories>\n");
    for (n, d) in LOG_CATEGORIES {
        let _ = writeln!(s, "    <Category name=\"{n}\" description=\"{}\"/>", esc(d));
    }
    s.push_str("  </LogCategories>\n");
    s
}

fn default_experiment() -> String {
    format!(
        "  <DefaultExperiment startTime=\"0.0\" stopTime=\"10.0\" stepSize=\"{}\"/>\n",
        num(Config::default().solver.step)
    )
}

/// The dependency list of an output: the value references of the inputs it depends on.
fn dependencies(t: &Table, v: &Variable) -> Vec<u32> {
    match v.binding {
        Binding::Output(o) => {
            let mut d: Vec<u32> = o
                .direct_dependencies()
                .into_iter()
                .map(|f| t.input(f).vr)
                .collect();
            d.sort_unstable();
            d
        }
        _ => Vec::new(),
    }
}

/// The model description of the given version.
pub fn model_description(version: FmiVersion) -> String {
    match version {
        FmiVersion::Fmi2 => fmi2(),
        FmiVersion::Fmi3 => fmi3(),
    }
}

fn fmi2() -> String {
    let t = Table::get();
    let vars: Vec<&Variable> = t
        .variables
        .iter()
        .filter(|v| v.causality != Causality::Independent)
        .collect();
    let mut s = header(FmiVersion::Fmi2, &t.token());
    let _ = writeln!(
        s,
        "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" needsExecutionTool=\"false\" \
         canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" \
         maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" \
         canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" \
         canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" \
         providesDirectionalDerivative=\"true\"/>"
    );
    s.push_str(&unit_definitions());
    s.push_str("  <TypeDefinitions>\n");
    for e in EnumType::ALL {
        let _ = writeln!(
            s,
            "    <SimpleType name=\"{}\">\n      <Enumeration>",
            e.type_name()
        );
        for (k, item) in e.items().iter().enumerate() {
            let _ = writeln!(s, "        <Item name=\"{item}\" value=\"{}\"/>", k + 1);
        }
        s.push_str("      </Enumeration>\n    </SimpleType>\n");
    }
    s.push_str("  </TypeDefinitions>\n");
    s.push_str(&log_categories());
    s.push_str(&default_experiment());
    s.push_str("  <ModelVariables>\n");
    for (i, v) in vars.iter().enumerate() {
        let initial = match v.causality {
            Causality::Parameter => " initial=\"exact\"",
            Causality::Output => " initial=\"calculated\"",
            _ => "",
        };
        let _ = writeln!(
            s,
            "    <!-- index {} -->\n    <ScalarVariable name=\"{}\" valueReference=\"{}\" \
             description=\"{}\" causality=\"{}\" variability=\"{}\"{initial}>",
            i + 1,
            esc(&v.name),
            v.vr,
            esc(&v.description),
            v.causality.name(),
            v.variability()
        );
        let start = v
            .start()
            .map(|x| format!(" start=\"{}\"", value_text(&x)))
            .unwrap_or_default();
        let elem = match v.kind {
            Kind::Real => {
                let unit = v
                    .unit
                    .map(|u| format!(" unit=\"{}\"", esc(u.name)))
                    .unwrap_or_default();
                format!("<Real{unit}{start}{}/>", range_attrs(v))
            }
            Kind::Integer => format!("<Integer{start}{}/>", range_attrs(v)),
            Kind::Boolean => format!("<Boolean{start}/>"),
            Kind::String => format!("<String{start}/>"),
            Kind::Enumeration(e) => {
                format!("<Enumeration declaredType=\"{}\"{start}/>", e.type_name())
            }
        };
        let _ = writeln!(s, "      {elem}\n    </ScalarVariable>");
    }
    s.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    let index_of = |vr: u32| vars.iter().position(|v| v.vr == vr).unwrap() + 1;
    let mut outputs = Vec::new();
    for (i, v) in vars.iter().enumerate() {
        if v.causality == Causality::Output {
            let deps: Vec<String> = dependencies(t, v)
                .into_iter()
                .map(|vr| index_of(vr).to_string())
                .collect();
            let kinds = vec!["dependent"; deps.len()].join(" ");
            let _ = writeln!(
                s,
                "      <Unknown index=\"{}\" dependencies=\"{}\" dependenciesKind=\"{kinds}\"/>",
                i + 1,
                deps.join(" ")
            );
            outputs.push(i + 1);
        }
    }
    s.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for i in outputs {
        let _ = writeln!(s, "      <Unknown index=\"{i}\"/>");
    }
    s.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    s
}

fn fmi3() -> String {
    let t = Table::get();
    let mut s = header(FmiVersion::Fmi3, &t.token());
    let _ = writeln!(
        s,
        "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" needsExecutionTool=\"false\" \
         canBeInstantiatedOnlyOncePerProcess=\"false\" canGetAndSetFMUState=\"true\" \
         canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"true\" \
         providesAdjointDerivatives=\"false\" providesPerElementDependencies=\"false\" \
         maxOutputDerivativeOrder=\"0\" providesIntermediateUpdate=\"false\" \
         mightReturnEarlyFromDoStep=\"false\" canReturnEarlyAfterIntermediateUpdate=\"false\" \
         hasEventMode=\"false\" providesEvaluateDiscreteStates=\"false\" \
         canHandleVariableCommunicationStepSize=\"true\"/>"
    );
    s.push_str(&unit_definitions());
    s.push_str("  <TypeDefinitions>\n");
    for u in UNITS {
        let _ = writeln!(
            s,
            "    <Float64Type name=\"{}\" quantity=\"{}\" unit=\"{}\"/>",
            u.type_name,
            u.type_name,
            esc(u.name)
        );
    }
    for e in EnumType::ALL {
        let _ = writeln!(s, "    <EnumerationType name=\"{}\">", e.type_name());
        for (k, item) in e.items().iter().enumerate() {
            let _ = writeln!(s, "      <Item name=\"{item}\" value=\"{}\"/>", k + 1);
        }
        s.push_str("    </EnumerationType>\n");
    }
    s.push_str("  </TypeDefinitions>\n");
    s.push_str(&log_categories());
    s.push_str(&default_experiment());
    s.push_str("  <ModelVariables>\n");
    for v in &t.variables {
        let declared = match (v.kind, v.unit) {
            (Kind::Enumeration(e), _) => format!(" declaredType=\"{}\"", e.type_name()),
            (Kind::Real, Some(u)) => format!(" declaredType=\"{}\"", u.type_name),
            _ => String::new(),
        };
        let initial = match v.causality {
            Causality::Parameter => " initial=\"exact\"",
            Causality::Output => " initial=\"calculated\"",
            _ => "",
        };
        let common = format!(
            "name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"{initial}{declared}",
            esc(&v.name),
            v.vr,
            esc(&v.description),
            v.causality.name(),
            v.variability()
        );
        let start = v.start();
        let start_attr = match &start {
            Some(x) if v.kind != Kind::String => format!(" start=\"{}\"", value_text(x)),
            _ => String::new(),
        };
        let line = match v.kind {
            Kind::Real => format!("<Float64 {common}{start_attr}{}/>", range_attrs(v)),
            Kind::Integer => format!("<Int32 {common}{start_attr}{}/>", range_attrs(v)),
            Kind::Boolean => format!("<Boolean {common}{start_attr}/>"),
            Kind::Enumeration(_) => format!("<Enumeration {common}{start_attr}/>"),
            Kind::String => format!(
                "<String {common}><Start value=\"{}\"/></String>",
                start.map(|x| value_text(&x)).unwrap_or_default()
            ),
        };
        let _ = writeln!(s, "    {line}");
    }
    s.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let outputs: Vec<&Variable> = t
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect();
    for v in &outputs {
        let deps: Vec<String> = dependencies(t, v)
            .into_iter()
            .map(|vr| vr.to_string())
            .collect();
        let kinds = vec!["dependent"; deps.len()].join(" ");
        let _ = writeln!(
            s,
            "    <Output valueReference=\"{}\" dependencies=\"{}\" dependenciesKind=\"{kinds}\"/>",
            v.vr,
            deps.join(" ")
        );
    }
    for v in &outputs {
        let _ = writeln!(s, "    <InitialUnknown valueReference=\"{}\"/>", v.vr);
    }
    s.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_descriptions_carry_the_token_and_every_variable() {
        let t = Table::get();
        for v in [FmiVersion::Fmi2, FmiVersion::Fmi3] {
            let xml = model_description(v);
            assert!(xml.contains(&t.token()));
            for var in &t.variables {
                if var.causality == Causality::Independent && v == FmiVersion::Fmi2 {
                    assert!(!xml.contains("name=\"time\""));
                    continue;
                }
                assert!(
                    xml.contains(&format!("name=\"{}\"", var.name)),
                    "{}",
                    var.name
                );
            }
        }
    }

    #[test]
    fn fmi2_structure_uses_indices_and_fmi3_value_references() {
        let x2 = model_description(FmiVersion::Fmi2);
        let x3 = model_description(FmiVersion::Fmi3);
        assert!(x2.contains("<Unknown index=\""));
        assert!(!x2.contains("<Output "));
        assert!(x3.contains("<Output valueReference=\""));
        assert!(x3.contains("causality=\"independent\""));
    }
}
