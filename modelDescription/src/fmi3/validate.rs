//! The FMI 3.0 standard's consistency rules for a model description, each citing its section
//! of FMI 3.0.2 ([`Problem::standard`] "FMI 3.0"). As for FMI 2.0 ([`crate::validate`]), a
//! breach that makes running the FMU unsafe or meaningless is a [`Severity::Refuse`] (two
//! variables of one name or one value reference, a model identifier that is not a file name,
//! a dependency or structure entry that names no variable); the others are warnings.

use std::collections::{HashMap, HashSet};

use super::*;
use crate::validate::{
    allowed_initials, is_legal_combination, is_plain_file_name, Problem, Severity,
};

fn problem(severity: Severity, section: &'static str, message: String) -> Problem {
    Problem {
        standard: "FMI 3.0",
        section,
        severity,
        message,
    }
}

fn warn(section: &'static str, message: String) -> Problem {
    problem(Severity::Warn, section, message)
}

fn refuse(section: &'static str, message: String) -> Problem {
    problem(Severity::Refuse, section, message)
}

fn label(v: &Variable) -> String {
    format!(
        "variable \"{}\" (valueReference {})",
        v.name, v.value_reference
    )
}

/// Runs every rule and returns all problems found.
pub fn validate(md: &ModelDescription) -> Vec<Problem> {
    let mut out = Vec::new();
    out.extend(check_header(md));
    out.extend(check_names_and_references(md));
    out.extend(
        md.model_variables
            .iter()
            .flat_map(|v| check_variable(md, v)),
    );
    out.extend(check_independent(md));
    out.extend(check_model_structure(md));
    out
}

/// §2.4.1, §3.4, §4.4: a token, interfaces with identifiers that are file names.
pub fn check_header(md: &ModelDescription) -> Vec<Problem> {
    let mut out = Vec::new();
    if md.instantiation_token.trim().is_empty() {
        out.push(warn("2.4.1", "instantiationToken is empty".into()));
    }
    let ids = [
        md.model_exchange
            .as_ref()
            .map(|m| ("ModelExchange", &m.model_identifier)),
        md.co_simulation
            .as_ref()
            .map(|c| ("CoSimulation", &c.model_identifier)),
    ];
    for (element, id) in ids.into_iter().flatten() {
        if !is_plain_file_name(id) {
            out.push(refuse(
                "2.4.2",
                format!("<{element}> modelIdentifier \"{id}\" is not a plain file name"),
            ));
        }
    }
    if md.model_exchange.is_none() && md.co_simulation.is_none() && !md.scheduled_execution {
        out.push(warn(
            "2.4.2",
            "no interface is declared (ModelExchange, CoSimulation or ScheduledExecution)".into(),
        ));
    }
    out
}

/// §2.4.7: names and value references are unique (FMI 3.0 has no aliases by shared value
/// reference: an alias is an `<Alias>` element).
pub fn check_names_and_references(md: &ModelDescription) -> Vec<Problem> {
    let mut out = Vec::new();
    let mut names = HashSet::new();
    let mut vrs = HashMap::new();
    for v in &md.model_variables {
        for name in std::iter::once(&v.name).chain(&v.aliases) {
            if name.is_empty() || !names.insert(name.as_str()) {
                out.push(refuse(
                    "2.4.7",
                    format!("{}: the name \"{name}\" is empty or not unique", label(v)),
                ));
            }
        }
        if let Some(other) = vrs.insert(v.value_reference, &v.name) {
            out.push(refuse(
                "2.4.7",
                format!("{} shares its value reference with \"{other}\"", label(v)),
            ));
        }
    }
    out
}

fn is_float(kind: &VariableKind) -> bool {
    matches!(
        kind,
        VariableKind::Float64 { .. } | VariableKind::Float32 { .. }
    )
}

fn start_count(kind: &VariableKind) -> usize {
    match kind {
        VariableKind::Float64 { start, .. } | VariableKind::Float32 { start, .. } => start.len(),
        VariableKind::Int32 { start, .. } => start.len(),
        VariableKind::Integer { start, .. } => start.len(),
        VariableKind::Boolean { start } => start.len(),
        VariableKind::String { start } => start.len(),
        VariableKind::Binary { start } => start.len(),
        VariableKind::Enumeration { start, .. } => start.len(),
        VariableKind::Clock => 0,
    }
}

/// §2.4.7.4 (causality, variability, initial, start), §2.4.7.5 (dimensions), §2.4.4
/// (units), §2.4.5 (enumeration types), §2.4.7.4 (`derivative`).
pub fn check_variable(md: &ModelDescription, v: &Variable) -> Vec<Problem> {
    let mut out = Vec::new();
    let who = label(v);
    if !is_legal_combination(v.causality, v.variability) {
        out.push(warn(
            "2.4.7.4",
            format!(
                "{who}: causality {} with variability {} is not a legal combination",
                v.causality.xml_name(),
                v.variability.xml_name()
            ),
        ));
    } else if let Some(i) = v.initial {
        // FMI 3.0 gives inputs initial = exact (FMI 2.0 gives them none).
        let allowed: &[Initial] = if v.causality == Causality::Input {
            &[Initial::Exact]
        } else {
            allowed_initials(v.causality, v.variability)
        };
        if !allowed.contains(&i) {
            out.push(warn(
                "2.4.7.4",
                format!(
                    "{who}: initial {} is not allowed for its causality and variability",
                    i.xml_name()
                ),
            ));
        }
    }
    if v.variability == Variability::Continuous && !is_float(&v.kind) {
        out.push(warn(
            "2.4.7.4",
            format!("{who}: only Float32 and Float64 variables may be continuous"),
        ));
    }
    let size = v.size() as usize;
    if v.dimensions.contains(&0) {
        out.push(warn("2.4.7.5", format!("{who}: a dimension of size 0")));
    }
    let starts = start_count(&v.kind);
    let needs_start = matches!(v.causality, Causality::Input | Causality::Parameter)
        || matches!(v.initial, Some(Initial::Exact | Initial::Approx));
    if needs_start && starts == 0 && v.kind != VariableKind::Clock {
        out.push(warn(
            "2.4.7.4",
            format!(
                "{who}: a start value is required (causality {}, initial exact or approx)",
                v.causality.xml_name()
            ),
        ));
    }
    if starts > 0 && starts != size && starts != 1 {
        out.push(warn(
            "2.4.7.5",
            format!("{who}: {starts} start values for {size} elements"),
        ));
    }
    if let VariableKind::Float64 {
        attributes,
        start,
        derivative,
    } = &v.kind
    {
        if let Some(unit) = &attributes.unit {
            match md.unit_definitions.iter().find(|u| &u.name == unit) {
                None => out.push(warn(
                    "2.4.4",
                    format!("{who}: unit \"{unit}\" is not defined in <UnitDefinitions>"),
                )),
                Some(u) => {
                    if let Some(du) = &attributes.display_unit {
                        if !u.display_units.iter().any(|d| &d.name == du) {
                            out.push(warn("2.4.4", format!("{who}: display unit \"{du}\" is not a display unit of \"{unit}\"")));
                        }
                    }
                }
            }
        }
        if let (Some(lo), Some(hi)) = (attributes.min, attributes.max) {
            if lo > hi {
                out.push(warn("2.4.7.4", format!("{who}: min {lo} > max {hi}")));
            }
        }
        for x in start {
            if attributes.min.is_some_and(|lo| *x < lo) || attributes.max.is_some_and(|hi| *x > hi)
            {
                out.push(warn(
                    "2.4.7.4",
                    format!("{who}: start {x} is outside [min, max]"),
                ));
                break;
            }
        }
        if let Some(state) = derivative {
            match md.variable(*state) {
                Some(s) if is_float(&s.kind) && s.size() == v.size() => {}
                Some(s) => out.push(warn(
                    "2.4.7.4",
                    format!(
                        "{who}: derivative names \"{}\", not a Float variable of the same size",
                        s.name
                    ),
                )),
                None => out.push(refuse(
                    "2.4.7.4",
                    format!("{who}: derivative = {state} is not a value reference of a variable"),
                )),
            }
        }
    }
    if let VariableKind::Enumeration {
        declared_type,
        start,
    } = &v.kind
    {
        match md
            .type_definitions
            .iter()
            .find(|t| &t.name == declared_type)
        {
            None => out.push(warn(
                "2.4.5",
                format!("{who}: declaredType \"{declared_type}\" is not an <EnumerationType>"),
            )),
            Some(t) => {
                for x in start {
                    if !t.items.iter().any(|i| i64::from(i.value) == *x) {
                        out.push(warn(
                            "2.4.5",
                            format!("{who}: start {x} is not an item of {declared_type}"),
                        ));
                    }
                }
            }
        }
    }
    out
}

/// §2.4.7.4: at most one independent variable, a Float without start or initial.
pub fn check_independent(md: &ModelDescription) -> Vec<Problem> {
    let independents: Vec<&Variable> = md
        .model_variables
        .iter()
        .filter(|v| v.causality == Causality::Independent)
        .collect();
    let mut out = Vec::new();
    if independents.len() > 1 {
        out.push(warn(
            "2.4.7.4",
            format!(
                "{} independent variables; at most one is allowed",
                independents.len()
            ),
        ));
    }
    for v in independents {
        if !is_float(&v.kind) || start_count(&v.kind) > 0 || v.initial.is_some() {
            out.push(warn(
                "2.4.7.4",
                format!(
                    "{}: the independent variable is a Float without start and initial",
                    label(v)
                ),
            ));
        }
    }
    out
}

/// A ModelStructure list: its element name, its entries, what is wrong with an entry of
/// another kind, and the kind.
type EntryKind<'a> = (&'a str, &'a Vec<Unknown>, &'a str, fn(&Variable) -> bool);

/// §2.4.8: Output lists exactly the outputs; ContinuousStateDerivative the variables with a
/// `derivative` attribute; EventIndicator Float variables; every value reference and
/// dependency names a variable; `dependenciesKind` as long as `dependencies`.
pub fn check_model_structure(md: &ModelDescription) -> Vec<Problem> {
    let ms = &md.model_structure;
    let mut out = Vec::new();
    let lists: [(&str, &Vec<Unknown>); 4] = [
        ("Output", &ms.outputs),
        (
            "ContinuousStateDerivative",
            &ms.continuous_state_derivatives,
        ),
        ("InitialUnknown", &ms.initial_unknowns),
        ("EventIndicator", &ms.event_indicators),
    ];
    for (element, list) in lists {
        let mut seen = HashSet::new();
        for u in list {
            let at = format!("<{element} valueReference=\"{}\">", u.value_reference);
            if md.variable(u.value_reference).is_none() {
                out.push(refuse("2.4.8", format!("{at} names no variable")));
            }
            if !seen.insert(u.value_reference) {
                out.push(warn("2.4.8", format!("{at} is listed twice")));
            }
            for d in u.dependencies.iter().flatten() {
                if md.variable(*d).is_none() {
                    out.push(refuse(
                        "2.4.8",
                        format!("{at}: dependency {d} names no variable"),
                    ));
                }
            }
            if let (Some(d), Some(k)) = (&u.dependencies, &u.dependencies_kind) {
                if d.len() != k.len() {
                    out.push(warn(
                        "2.4.8",
                        format!(
                            "{at}: {} dependencies but {} dependenciesKind",
                            d.len(),
                            k.len()
                        ),
                    ));
                }
            }
        }
    }
    let listed: HashSet<u32> = ms.outputs.iter().map(|u| u.value_reference).collect();
    for v in md
        .model_variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
    {
        if !listed.contains(&v.value_reference) {
            out.push(warn(
                "2.4.8",
                format!("{}: an output without an <Output> entry", label(v)),
            ));
        }
    }
    // Each list's entries are of the kind it lists.
    let kinds: [EntryKind; 3] = [
        ("Output", &ms.outputs, "is not an output", |v| {
            v.causality == Causality::Output
        }),
        (
            "ContinuousStateDerivative",
            &ms.continuous_state_derivatives,
            "has no derivative attribute",
            |v| v.kind.derivative().is_some(),
        ),
        (
            "EventIndicator",
            &ms.event_indicators,
            "is not a Float variable",
            |v| is_float(&v.kind),
        ),
    ];
    for (element, list, what, is) in kinds {
        for u in list {
            if md.variable(u.value_reference).is_some_and(|v| !is(v)) {
                out.push(warn(
                    "2.4.8",
                    format!(
                        "<{element} valueReference=\"{}\"> {what}",
                        u.value_reference
                    ),
                ));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn float(name: &str, vr: u32, causality: Causality) -> Variable {
        Variable {
            name: name.into(),
            value_reference: vr,
            description: None,
            causality,
            variability: Variability::Continuous,
            initial: None,
            kind: VariableKind::Float64 {
                attributes: RealAttributes::default(),
                start: vec![],
                derivative: None,
            },
            dimensions: vec![],
            aliases: vec![],
        }
    }

    #[test]
    fn each_rule_fires_and_cites_fmi3() {
        let mut md = ModelDescription {
            model_name: "M".into(),
            instantiation_token: "{t}".into(),
            co_simulation: Some(CoSimulation {
                model_identifier: "M".into(),
                ..Default::default()
            }),
            model_variables: vec![
                float("y", 1, Causality::Output),
                float("u", 2, Causality::Input),
            ],
            ..Default::default()
        };
        // The output has no <Output> entry; the input has no start.
        let problems = validate(&md);
        assert_eq!(problems.len(), 2, "{problems:?}");
        assert!(
            problems
                .iter()
                .all(|p| p.to_string().contains("(FMI 3.0 §")),
            "{problems:?}"
        );
        md.model_structure.outputs.push(Unknown {
            value_reference: 1,
            dependencies: Some(vec![9]),
            dependencies_kind: None,
        });
        md.model_variables[1].name = "y".into();
        let problems = validate(&md);
        assert!(
            problems
                .iter()
                .any(|p| p.is_refusal() && p.message.contains("dependency 9")),
            "{problems:?}"
        );
        assert!(
            problems
                .iter()
                .any(|p| p.is_refusal() && p.message.contains("not unique")),
            "{problems:?}"
        );
    }
}
