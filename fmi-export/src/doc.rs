//! `documentation/index.html` of an FMU: what the model is, the equations it implements
//! and every variable with its unit, display unit, start value and description, in the FMI
//! version of the archive it ships in ([`index_html`], [`index_html3`]: the FMI 3.0 page lists
//! the arrays with their sizes and FMI 3.0's value references).

use model_description as md;
use model_description::fmi3 as md3;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn real_text(x: f64) -> String {
    md::write::format_real(x)
}

/// The page for `d`, with `equations` (an HTML fragment written by the model's crate).
pub fn index_html(d: &md::ModelDescription, equations: &str) -> String {
    let mut rows = String::new();
    for v in &d.model_variables {
        let (ty, unit, display, start) = match &v.kind {
            md::VariableKind::Real {
                attributes, start, ..
            } => (
                "Real",
                attributes.unit.clone().unwrap_or_default(),
                attributes.display_unit.clone().unwrap_or_default(),
                start.map(real_text).unwrap_or_default(),
            ),
            md::VariableKind::Integer { start, .. } => (
                "Integer",
                String::new(),
                String::new(),
                start.map(|s| s.to_string()).unwrap_or_default(),
            ),
            md::VariableKind::Boolean { start, .. } => (
                "Boolean",
                String::new(),
                String::new(),
                start.map(|s| s.to_string()).unwrap_or_default(),
            ),
            md::VariableKind::String { start, .. } => (
                "String",
                String::new(),
                String::new(),
                start.clone().unwrap_or_default(),
            ),
            md::VariableKind::Enumeration {
                declared_type,
                start,
                ..
            } => {
                let item = d
                    .type_definitions
                    .iter()
                    .find(|t| &t.name == declared_type)
                    .and_then(|t| match &t.kind {
                        md::SimpleTypeKind::Enumeration { items, .. } => items
                            .iter()
                            .find(|i| Some(i.value) == *start)
                            .map(|i| i.name.clone()),
                        _ => None,
                    });
                (
                    "Enumeration",
                    declared_type.clone(),
                    String::new(),
                    item.unwrap_or_default(),
                )
            }
        };
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(&v.name),
            v.value_reference,
            md::Causality::xml_name(v.causality),
            md::Variability::xml_name(v.variability),
            ty,
            escape(&unit),
            escape(&display),
            escape(&start),
        ));
        description_row(&mut rows, v.description.as_ref(), 8);
    }
    let interfaces = interfaces(d.model_exchange.is_some(), d.co_simulation.is_some());
    let cs = d.co_simulation.as_ref();
    let facts = format!(
        "FMI 2.0, {interfaces}, model identifier <code>{}</code>, GUID <code>{}</code>, version {}.",
        escape(cs.map(|c| c.model_identifier.as_str()).unwrap_or("")),
        escape(&d.guid),
        escape(d.version.as_deref().unwrap_or("")),
    );
    let header = "<th>name</th><th>vr</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>display unit</th><th>start</th>";
    page(
        &d.model_name,
        d.description.as_deref(),
        &facts,
        equations,
        header,
        &rows,
        &d.unit_definitions,
    )
}

fn interfaces(model_exchange: bool, co_simulation: bool) -> &'static str {
    match (model_exchange, co_simulation) {
        (true, true) => "Model Exchange and Co-Simulation",
        (true, false) => "Model Exchange",
        _ => "Co-Simulation",
    }
}

/// A description row under a variable's row.
fn description_row(rows: &mut String, description: Option<&String>, columns: usize) {
    if let Some(desc) = description {
        rows.pop();
        rows.push_str(&format!(
            "<tr class=\"desc\"><td></td><td colspan=\"{}\">{}</td></tr>\n",
            columns - 1,
            escape(desc)
        ));
    }
}

/// The page around the variable rows.
fn page(
    model_name: &str,
    description: Option<&str>,
    facts: &str,
    equations: &str,
    header: &str,
    rows: &str,
    unit_definitions: &[md::Unit],
) -> String {
    let mut units = String::new();
    for u in unit_definitions {
        let displays: Vec<String> = u
            .display_units
            .iter()
            .map(|du| format!("{} (× {})", escape(&du.name), real_text(du.factor)))
            .collect();
        units.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td></tr>\n",
            escape(&u.name),
            displays.join(", ")
        ));
    }
    let name = escape(model_name);
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\"><title>{name}</title>\n\
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.4}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 6px;text-align:left}}tr.desc td{{border-top:none;color:#555;font-size:90%}}pre{{background:#f6f6f6;padding:.5em}}</style></head>\n<body>\n\
<h1>{name}</h1>\n<p>{}</p>\n<p>{facts}</p>\n\
<h2>Equations</h2>\n{equations}\n<h2>Variables</h2>\n<table>\n<tr>{header}</tr>\n{rows}</table>\n\
<h2>Units</h2>\n<table>\n<tr><th>unit</th><th>display units (display = factor × value)</th></tr>\n{units}</table>\n</body>\n</html>\n",
        escape(description.unwrap_or("")),
    )
}

/// A start list for the page: every element, or `n × value` when they agree.
fn start_list<T: PartialEq>(values: &[T], text: impl Fn(&T) -> String) -> String {
    match values {
        [] => String::new(),
        [one] => text(one),
        [first, rest @ ..] if rest.iter().all(|v| v == first) => {
            format!("{} × {}", values.len(), text(first))
        }
        _ => values.iter().map(text).collect::<Vec<_>>().join(" "),
    }
}

/// The FMI 3.0 page for `d`.
pub fn index_html3(d: &md3::ModelDescription, equations: &str) -> String {
    let mut rows = String::new();
    for v in &d.model_variables {
        let (unit, display, start) = match &v.kind {
            md3::VariableKind::Float64 {
                attributes, start, ..
            } => (
                attributes.unit.clone().unwrap_or_default(),
                attributes.display_unit.clone().unwrap_or_default(),
                start_list(start, |x| real_text(*x)),
            ),
            md3::VariableKind::Int32 { start, .. } => (
                String::new(),
                String::new(),
                start_list(start, i32::to_string),
            ),
            md3::VariableKind::Boolean { start } => (
                String::new(),
                String::new(),
                start_list(start, bool::to_string),
            ),
            md3::VariableKind::String { start } => (
                String::new(),
                String::new(),
                start_list(start, String::clone),
            ),
            md3::VariableKind::Enumeration {
                declared_type,
                start,
            } => {
                let items = d.type_definitions.iter().find(|t| &t.name == declared_type);
                let name = |x: &i64| {
                    items
                        .and_then(|t| t.items.iter().find(|i| i64::from(i.value) == *x))
                        .map_or_else(|| x.to_string(), |i| i.name.clone())
                };
                (
                    declared_type.clone(),
                    String::new(),
                    start_list(start, name),
                )
            }
            _ => (String::new(), String::new(), String::new()),
        };
        let size = if v.dimensions.is_empty() {
            String::new()
        } else {
            v.dimensions
                .iter()
                .map(u64::to_string)
                .collect::<Vec<_>>()
                .join(" × ")
        };
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(&v.name),
            v.value_reference,
            v.causality.xml_name(),
            v.variability.xml_name(),
            v.kind.type_name(),
            size,
            escape(&unit),
            escape(&display),
            escape(&start),
        ));
        description_row(&mut rows, v.description.as_ref(), 9);
    }
    let interfaces = interfaces(d.model_exchange.is_some(), d.co_simulation.is_some());
    let id = d
        .co_simulation
        .as_ref()
        .map(|c| c.model_identifier.as_str())
        .unwrap_or("");
    let facts = format!(
        "FMI 3.0, {interfaces}, model identifier <code>{}</code>, instantiation token <code>{}</code>, version {}. An array is read and written whole by its value reference (its size in the table).",
        escape(id),
        escape(&d.instantiation_token),
        escape(d.version.as_deref().unwrap_or("")),
    );
    let header = "<th>name</th><th>vr</th><th>causality</th><th>variability</th><th>type</th><th>size</th><th>unit</th><th>display unit</th><th>start</th>";
    page(
        &d.model_name,
        d.description.as_deref(),
        &facts,
        equations,
        header,
        &rows,
        &d.unit_definitions,
    )
}
