//! `documentation/index.html` of an FMU: what the model is, the equations it implements
//! and every variable with its unit, display unit, start value and description.

use model_description as md;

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
        if let Some(desc) = &v.description {
            rows.pop();
            rows.push_str(&format!(
                "<tr class=\"desc\"><td></td><td colspan=\"7\">{}</td></tr>\n",
                escape(desc)
            ));
        }
    }
    let mut units = String::new();
    for u in &d.unit_definitions {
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
    let cs = d.co_simulation.as_ref();
    let name = escape(&d.model_name);
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\"><title>{name}</title>\n\
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.4}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 6px;text-align:left}}tr.desc td{{border-top:none;color:#555;font-size:90%}}pre{{background:#f6f6f6;padding:.5em}}</style></head>\n<body>\n\
<h1>{name}</h1>\n<p>{}</p>\n<p>FMI 2.0 co-simulation, model identifier <code>{}</code>, GUID <code>{}</code>, version {}.</p>\n\
<h2>Equations</h2>\n{equations}\n<h2>Variables</h2>\n<table>\n<tr><th>name</th><th>vr</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>display unit</th><th>start</th></tr>\n{rows}</table>\n\
<h2>Units</h2>\n<table>\n<tr><th>unit</th><th>display units (display = factor × value)</th></tr>\n{units}</table>\n</body>\n</html>\n",
        escape(d.description.as_deref().unwrap_or("")),
        escape(cs.map(|c| c.model_identifier.as_str()).unwrap_or("")),
        escape(&d.guid),
        escape(d.version.as_deref().unwrap_or("")),
    )
}
