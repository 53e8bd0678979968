//! The documentation that ships (`docs/`) against the FMUs it documents, and its links:
//!
//! * every parameter table of `docs/plant.md`, `docs/controller.md` and `docs/stewart.md`
//!   against the parameters each FMU declares, read from the model descriptions that `build.rs`
//!   generates from the variable declarations (the very files the archives carry): the same
//!   names (no parameter missing, none extra), the same unit and display unit, and a default
//!   that is the declared start value rounded to the digits the page shows;
//! * every interface table (inputs, outputs, calculated parameters, locals) against the same
//!   declarations: names, causality, unit and display unit;
//! * every relative link of `README.md` and `docs/*.md` leads to a file or folder of the
//!   repository, and an `#anchor` into a Markdown page to one of its headings.
//!
//! Table format (docs/README.md of the pages): a parameter table's header starts with
//! `parameter` and has the columns `unit`, `default (SI)` and `display unit`; an interface
//! table's starts with `variable` and has `causality`, `unit` and `display unit`. A name cell
//! may list several names (`` `x_0`, `y_0` ``); `name[k]` stands for elements 1…6 and
//! `name[a..b]` for elements a…b. `—` is "none" (no unit, no display unit).
//!
//! Needs no FMU binary: `cargo test --test docs`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use model_description::{Causality, ModelDescription, SimpleTypeKind, VariableKind};

/// The generated model descriptions, by model identifier.
const DESCRIPTIONS: [(&str, &str); 4] = [
    (
        "HydraulicServo",
        include_str!(concat!(
            env!("OUT_DIR"),
            "/HydraulicServo/modelDescription.xml"
        )),
    ),
    (
        "JointSpaceController",
        include_str!(concat!(
            env!("OUT_DIR"),
            "/JointSpaceController/modelDescription.xml"
        )),
    ),
    (
        "StewartPlatform",
        include_str!(concat!(
            env!("OUT_DIR"),
            "/StewartPlatform/modelDescription.xml"
        )),
    ),
    (
        "StewartController",
        include_str!(concat!(
            env!("OUT_DIR"),
            "/StewartController/modelDescription.xml"
        )),
    ),
];

/// The groups of plant.md's parameters that make up the hydraulic actuator (the 1-dof
/// cylinder and each Stewart leg).
const ACTUATOR: [&str; 5] = [
    "Supply and cylinder",
    "Oil and chambers",
    "Hoses",
    "Servovalve",
    "Friction and end stops",
];
/// plant.md's group of the 1-dof beam mechanism.
const BEAM: &str = "Beam mechanism";
/// plant.md's group of the plant FMU's own settings (no counterpart in the controller).
const PLANT_ONLY: &str = "Initial state and integrator";

/// Which parameter tables document which FMU: (page, heading of the table; `None` = every
/// parameter table of the page).
fn parameter_sources(fmu: &str) -> Vec<(&'static str, Option<&'static str>)> {
    let actuator = ACTUATOR.iter().map(|h| ("plant.md", Some(*h)));
    match fmu {
        "HydraulicServo" => vec![("plant.md", None)],
        "JointSpaceController" => actuator
            .chain([("plant.md", Some(BEAM)), ("controller.md", None)])
            .collect(),
        "StewartPlatform" => actuator
            .chain([
                ("stewart.md", Some("Platform geometry and inertia")),
                ("stewart.md", Some("Initial pose and integrator")),
            ])
            .collect(),
        "StewartController" => actuator
            .chain([
                ("stewart.md", Some("Platform geometry and inertia")),
                ("stewart.md", Some("Controller law")),
                ("stewart.md", Some("Controller reference")),
            ])
            .collect(),
        _ => panic!("unknown FMU {fmu}"),
    }
}

/// Which interface tables document which FMU.
fn interface_sources(fmu: &str) -> Vec<(&'static str, Option<&'static str>)> {
    match fmu {
        "HydraulicServo" => vec![("plant.md", None)],
        "JointSpaceController" => vec![("controller.md", None)],
        "StewartPlatform" => vec![
            ("stewart.md", Some("Interface of StewartPlatform.fmu")),
            ("stewart.md", Some("Model Exchange of StewartPlatform.fmu")),
        ],
        "StewartController" => vec![("stewart.md", Some("Interface of StewartController.fmu"))],
        _ => panic!("unknown FMU {fmu}"),
    }
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

// ---- Markdown ---------------------------------------------------------------------------

/// One Markdown table: where it is, the heading above it, its header and rows (cells trimmed,
/// backticks removed).
#[derive(Debug)]
struct Table {
    page: String,
    heading: String,
    header: Vec<String>,
    rows: Vec<(usize, Vec<String>)>,
}

impl Table {
    fn column(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| {
                panic!(
                    "{} ({}): the table has no column {name:?}: {:?}",
                    self.page, self.heading, self.header
                )
            })
    }
}

/// The cells of a table line `| a | b |`; `\|` is a literal bar.
fn cells(line: &str) -> Vec<String> {
    let inner = line.trim().trim_start_matches('|');
    let inner = inner.strip_suffix('|').unwrap_or(inner);
    let mut out = vec![String::new()];
    let mut chars = inner.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                out.last_mut().unwrap().push('|');
                chars.next();
            }
            '|' => out.push(String::new()),
            _ => out.last_mut().unwrap().push(c),
        }
    }
    out.iter()
        .map(|c| c.replace('`', "").trim().to_owned())
        .collect()
}

/// Lines outside fenced code blocks, with their 1-based numbers.
fn prose_lines(text: &str) -> Vec<(usize, &str)> {
    let mut fenced = false;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if !fenced {
            out.push((i + 1, line));
        }
    }
    out
}

/// The text of a heading line (`## Foo` → `Foo`), if it is one.
fn heading(line: &str) -> Option<&str> {
    let t = line.trim_start();
    if line.len() - t.len() > 3 {
        return None; // an indented code block
    }
    let hashes = t.chars().take_while(|&c| c == '#').count();
    (hashes > 0 && hashes <= 6 && t[hashes..].starts_with(' ')).then(|| t[hashes..].trim())
}

fn tables(page: &str) -> Vec<Table> {
    let text = read(&repo().join("docs").join(page));
    let lines = prose_lines(&text);
    let mut out: Vec<Table> = Vec::new();
    let mut current = String::new();
    let mut i = 0;
    while i < lines.len() {
        let (_, line) = lines[i];
        if let Some(h) = heading(line) {
            current = h.replace('`', "");
        }
        let is_separator =
            |l: &str| l.trim().starts_with('|') && l.chars().all(|c| "|-: ".contains(c));
        if line.trim().starts_with('|') && i + 1 < lines.len() && is_separator(lines[i + 1].1) {
            let mut table = Table {
                page: page.to_owned(),
                heading: current.clone(),
                header: cells(line),
                rows: Vec::new(),
            };
            i += 2;
            while i < lines.len() && lines[i].1.trim().starts_with('|') {
                table.rows.push((lines[i].0, cells(lines[i].1)));
                i += 1;
            }
            out.push(table);
            continue;
        }
        i += 1;
    }
    out
}

/// The names a name cell stands for: a comma-separated list; `a[k]` is `a[1]` … `a[6]`,
/// `a[2..4]` is `a[2]`, `a[3]`, `a[4]`, and `der(a[k])` is `der(a[1])` … `der(a[6])`.
fn expand(cell: &str) -> Vec<String> {
    let mut out = Vec::new();
    for name in cell.split(',').map(str::trim).filter(|n| !n.is_empty()) {
        if let Some(inner) = name.strip_prefix("der(").and_then(|n| n.strip_suffix(')')) {
            out.extend(expand(inner).into_iter().map(|n| format!("der({n})")));
            continue;
        }
        let Some((base, index)) = name.strip_suffix(']').and_then(|n| n.split_once('[')) else {
            out.push(name.to_owned());
            continue;
        };
        let (lo, hi) = match index {
            "k" => (1, 6),
            _ => match index.split_once("..") {
                Some((a, b)) => (a.parse().unwrap(), b.parse().unwrap()),
                None => {
                    let k: u32 = index
                        .parse()
                        .unwrap_or_else(|_| panic!("bad index in {name:?}"));
                    (k, k)
                }
            },
        };
        out.extend((lo..=hi).map(|k| format!("{base}[{k}]")));
    }
    out
}

fn none_if_dash(cell: &str) -> Option<String> {
    match cell {
        "" | "—" | "-" => None,
        s => Some(s.to_owned()),
    }
}

/// One documented variable: its row's cells by column, and where the row is.
#[derive(Debug)]
struct DocRow {
    at: String,
    unit: Option<String>,
    display: Option<String>,
    /// Parameter tables: the default cell. Interface tables: the causality.
    value: String,
}

/// Every row of the tables of `sources` whose header starts with `first`, by variable name,
/// with `value_column` as the value. Fails on a name documented twice.
fn documented(
    sources: &[(&str, Option<&str>)],
    first: &str,
    value_column: &str,
) -> BTreeMap<String, DocRow> {
    let mut out: BTreeMap<String, DocRow> = BTreeMap::new();
    for (page, wanted) in sources {
        let found: Vec<Table> = tables(page)
            .into_iter()
            .filter(|t| t.header.first().map(String::as_str) == Some(first))
            .collect();
        let selected: Vec<&Table> = found
            .iter()
            .filter(|t| wanted.is_none_or(|h| t.heading == h))
            .collect();
        assert!(
            !selected.is_empty(),
            "docs/{page}: no {first} table under the heading {wanted:?}"
        );
        for t in selected {
            let (unit, display, value) = (
                t.column("unit"),
                t.column("display unit"),
                t.column(value_column),
            );
            for (line, row) in &t.rows {
                assert_eq!(
                    row.len(),
                    t.header.len(),
                    "docs/{page}:{line}: {} cells, the header has {}",
                    row.len(),
                    t.header.len()
                );
                for name in expand(&row[0]) {
                    let doc = DocRow {
                        at: format!("docs/{page}:{line} ({})", t.heading),
                        unit: none_if_dash(&row[unit]),
                        display: none_if_dash(&row[display]),
                        value: row[value].clone(),
                    };
                    if let Some(before) = out.insert(name.clone(), doc) {
                        panic!(
                            "{name} is documented twice for one FMU: {} and docs/{page}:{line}",
                            before.at
                        );
                    }
                }
            }
        }
    }
    out
}

// ---- the declarations -------------------------------------------------------------------

fn description(fmu: &str) -> ModelDescription {
    let xml = DESCRIPTIONS.iter().find(|(id, _)| *id == fmu).unwrap().1;
    model_description::read::from_xml(xml).unwrap_or_else(|e| panic!("{fmu}: {e:?}"))
}

/// A variable's unit and display unit (its own, or its declared type's).
fn units(md: &ModelDescription, kind: &VariableKind) -> (Option<String>, Option<String>) {
    let VariableKind::Real {
        declared_type,
        attributes,
        ..
    } = kind
    else {
        return (None, None);
    };
    let of_type = declared_type
        .as_deref()
        .and_then(|t| md.simple_type(t))
        .and_then(|t| match &t.kind {
            SimpleTypeKind::Real(a) => Some(a.clone()),
            _ => None,
        });
    let unit = attributes
        .unit
        .clone()
        .or_else(|| of_type.as_ref().and_then(|a| a.unit.clone()));
    let display = attributes
        .display_unit
        .clone()
        .or_else(|| of_type.as_ref().and_then(|a| a.display_unit.clone()));
    (unit, display)
}

/// A Real default as the page writes it: the declared value rounded to as many significant
/// digits as the page shows (`6.3333e-4` for 6.333333…e-4; `0` only for exactly 0).
fn real_default_matches(shown: &str, declared: f64) -> bool {
    let Ok(value) = shown.parse::<f64>() else {
        return false;
    };
    let mantissa = shown
        .trim_start_matches(['-', '+'])
        .split(['e', 'E'])
        .next()
        .unwrap_or("");
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    let significant = digits.trim_start_matches('0').len();
    if significant == 0 {
        return value == 0.0 && declared == 0.0;
    }
    let rounded: f64 = format!("{:.*e}", significant - 1, declared)
        .parse()
        .unwrap();
    rounded == value
}

/// The declared default in the page's words: a number for a Real, `true`/`false`, or the
/// enumeration item's name. Checks `shown` against it; `Err` says what was declared.
fn check_default(md: &ModelDescription, kind: &VariableKind, shown: &str) -> Result<(), String> {
    let token = shown.split_whitespace().next().unwrap_or("");
    match kind {
        VariableKind::Real { start: Some(s), .. } => {
            if real_default_matches(token, *s) {
                Ok(())
            } else {
                Err(format!("declared {s:e}"))
            }
        }
        VariableKind::Boolean { start: Some(b), .. } => (token == b.to_string())
            .then_some(())
            .ok_or(format!("declared {b}")),
        VariableKind::Integer { start: Some(i), .. } => (token == i.to_string())
            .then_some(())
            .ok_or(format!("declared {i}")),
        VariableKind::Enumeration {
            declared_type,
            start: Some(i),
            ..
        } => {
            let item = md.simple_type(declared_type).and_then(|t| match &t.kind {
                SimpleTypeKind::Enumeration { items, .. } => items
                    .iter()
                    .find(|it| it.value == *i)
                    .map(|it| it.name.clone()),
                _ => None,
            });
            let item = item.ok_or(format!("{declared_type} has no item {i}"))?;
            (token == item)
                .then_some(())
                .ok_or(format!("declared {item} ({i})"))
        }
        other => Err(format!("no start value declared ({other:?})")),
    }
}

// ---- the tests --------------------------------------------------------------------------

#[test]
fn the_parameter_tables_are_the_fmus_parameters() {
    let mut problems = Vec::new();
    for (fmu, _) in DESCRIPTIONS {
        let md = description(fmu);
        let doc = documented(&parameter_sources(fmu), "parameter", "default (SI)");
        let params: Vec<_> = md
            .model_variables
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
            .collect();
        assert!(
            params.len() > 10,
            "{fmu}: only {} parameters read",
            params.len()
        );
        for v in &params {
            let Some(row) = doc.get(&v.name) else {
                problems.push(format!(
                    "{fmu}: parameter {} is in no table of {:?}",
                    v.name,
                    parameter_sources(fmu)
                ));
                continue;
            };
            let (unit, display) = units(&md, &v.kind);
            if row.unit != unit {
                problems.push(format!(
                    "{}: {} has unit {:?}, {fmu} declares {unit:?}",
                    row.at, v.name, row.unit
                ));
            }
            if row.display != display {
                problems.push(format!(
                    "{}: {} has display unit {:?}, {fmu} declares {display:?}",
                    row.at, v.name, row.display
                ));
            }
            if let Err(declared) = check_default(&md, &v.kind, &row.value) {
                problems.push(format!(
                    "{}: {} has default {:?}, {fmu} {declared}",
                    row.at, v.name, row.value
                ));
            }
        }
        let declared: BTreeSet<&str> = params.iter().map(|v| v.name.as_str()).collect();
        for (name, row) in &doc {
            if !declared.contains(name.as_str()) {
                problems.push(format!("{}: {name} is not a parameter of {fmu}", row.at));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "the parameter tables disagree with the FMUs:\n  {}",
        problems.join("\n  ")
    );
}

#[test]
fn every_parameter_table_documents_some_fmu() {
    // A table no FMU's selection covers would go unchecked.
    for page in ["plant.md", "controller.md", "stewart.md"] {
        for t in tables(page)
            .iter()
            .filter(|t| t.header.first().map(String::as_str) == Some("parameter"))
        {
            let used = DESCRIPTIONS.iter().any(|(fmu, _)| {
                parameter_sources(fmu)
                    .iter()
                    .any(|(p, h)| *p == page && h.is_none_or(|h| h == t.heading))
            });
            assert!(
                used,
                "docs/{page}: the parameter table under {:?} is checked against no FMU",
                t.heading
            );
        }
    }
    // The plant's own settings are the only plant.md group the controller lacks.
    let groups: BTreeSet<String> = tables("plant.md")
        .into_iter()
        .filter(|t| t.header.first().map(String::as_str) == Some("parameter"))
        .map(|t| t.heading)
        .collect();
    let expected: BTreeSet<String> = ACTUATOR
        .iter()
        .chain([&BEAM, &PLANT_ONLY])
        .map(|s| s.to_string())
        .collect();
    assert_eq!(
        groups, expected,
        "docs/plant.md's parameter groups changed: update tests/docs.rs"
    );
}

#[test]
fn the_interface_tables_are_the_fmus_interfaces() {
    let mut problems = Vec::new();
    for (fmu, _) in DESCRIPTIONS {
        let md = description(fmu);
        let doc = documented(&interface_sources(fmu), "variable", "causality");
        let vars: Vec<_> = md
            .model_variables
            .iter()
            .filter(|v| v.causality != Causality::Parameter)
            .collect();
        for v in &vars {
            let Some(row) = doc.get(&v.name) else {
                problems.push(format!(
                    "{fmu}: {} {} is in no interface table",
                    v.causality.xml_name(),
                    v.name
                ));
                continue;
            };
            if row.value != v.causality.xml_name() {
                problems.push(format!(
                    "{}: {} is {:?}, {fmu} declares {}",
                    row.at,
                    v.name,
                    row.value,
                    v.causality.xml_name()
                ));
            }
            let (unit, display) = units(&md, &v.kind);
            if row.unit != unit {
                problems.push(format!(
                    "{}: {} has unit {:?}, {fmu} declares {unit:?}",
                    row.at, v.name, row.unit
                ));
            }
            if row.display != display {
                problems.push(format!(
                    "{}: {} has display unit {:?}, {fmu} declares {display:?}",
                    row.at, v.name, row.display
                ));
            }
        }
        let declared: BTreeSet<&str> = vars.iter().map(|v| v.name.as_str()).collect();
        for (name, row) in &doc {
            if !declared.contains(name.as_str()) {
                problems.push(format!(
                    "{}: {name} is not a variable of {fmu} (or is a parameter)",
                    row.at
                ));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "the interface tables disagree with the FMUs:\n  {}",
        problems.join("\n  ")
    );
}

#[test]
fn the_table_checks_can_fail() {
    // The rounding rule: the declared value rounded to the digits shown.
    assert!(real_default_matches("6.3333e-4", 38.0 / 60_000.0));
    assert!(real_default_matches("6.33e-4", 38.0 / 60_000.0));
    assert!(!real_default_matches("6.3334e-4", 38.0 / 60_000.0));
    assert!(!real_default_matches("6.4e-4", 38.0 / 60_000.0));
    assert!(real_default_matches("110e5", 11e6));
    assert!(real_default_matches("0.20944", 12f64.to_radians()));
    assert!(real_default_matches("0.2094", 12f64.to_radians()));
    assert!(!real_default_matches("0.2095", 12f64.to_radians()));
    assert!(real_default_matches("0", 0.0));
    assert!(!real_default_matches("0", 1e-300));
    assert!(!real_default_matches("quintic", 4.0));
    assert_eq!(expand("x_p[k]").len(), 6);
    assert_eq!(expand("der(z[k])")[5], "der(z[6])");
    assert_eq!(
        expand("pose_ref[4..6]"),
        ["pose_ref[4]", "pose_ref[5]", "pose_ref[6]"]
    );
    assert_eq!(expand("x_0, y_0"), ["x_0", "y_0"]);
    assert_eq!(cells("| `a` | b \\| c |"), ["a", "b | c"]);
}

// ---- links ------------------------------------------------------------------------------

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces as hyphens.
fn slug(heading: &str) -> String {
    heading
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a Markdown file's headings (repeated headings get `-1`, `-2`, …).
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut out = BTreeSet::new();
    for (_, line) in prose_lines(text) {
        if let Some(h) = heading(line) {
            let s = slug(h);
            let n = seen.entry(s.clone()).or_insert(0);
            out.insert(if *n == 0 {
                s.clone()
            } else {
                format!("{s}-{n}")
            });
            *n += 1;
        }
    }
    out
}

/// The targets of the inline links `[text](target)` of a Markdown text, outside code.
fn link_targets(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in prose_lines(text) {
        if line.starts_with("    ") || line.starts_with('\t') {
            continue; // an indented code block
        }
        // Drop inline code spans.
        let prose: String = line.split('`').step_by(2).collect::<Vec<_>>().join(" ");
        let mut rest = prose.as_str();
        while let Some(at) = rest.find("](") {
            let after = &rest[at + 2..];
            let Some(end) = after.find(')') else { break };
            let target = after[..end]
                .split_whitespace()
                .next()
                .unwrap_or("")
                .trim_matches(['<', '>']);
            out.push((n, target.to_owned()));
            rest = &after[end..];
        }
    }
    out
}

fn markdown_files() -> Vec<PathBuf> {
    let mut files = vec![repo().join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(repo().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

/// The problems of the relative links of `file`: a missing file, a path out of `root` (the
/// repository), an anchor that names no heading.
fn link_problems(file: &Path, root: &Path) -> Vec<String> {
    let root = root.canonicalize().unwrap();
    let text = read(file);
    let mut problems = Vec::new();
    let shown = file
        .strip_prefix(repo())
        .unwrap_or(file)
        .display()
        .to_string();
    for (line, target) in link_targets(&text) {
        if target.is_empty() || target.contains("://") || target.starts_with("mailto:") {
            continue;
        }
        let (path, anchor) = match target.split_once('#') {
            Some((p, a)) => (p, Some(a)),
            None => (target.as_str(), None),
        };
        let resolved = if path.is_empty() {
            file.to_path_buf()
        } else {
            file.parent().unwrap().join(path)
        };
        let Ok(real) = resolved.canonicalize() else {
            problems.push(format!("{shown}:{line}: {target} leads to no file"));
            continue;
        };
        if !real.starts_with(&root) {
            problems.push(format!(
                "{shown}:{line}: {target} leads out of the repository"
            ));
            continue;
        }
        if let Some(anchor) = anchor {
            if real.extension().is_some_and(|e| e == "md")
                && !anchors(&read(&real)).contains(anchor)
            {
                problems.push(format!(
                    "{shown}:{line}: {target}: no heading with the anchor #{anchor}"
                ));
            }
        }
    }
    problems
}

#[test]
fn every_relative_link_leads_to_a_file_of_the_repository() {
    let files = markdown_files();
    assert!(
        files.len() >= 8,
        "README.md and docs/*.md: found only {files:?}"
    );
    let mut problems = Vec::new();
    let mut links = 0;
    for file in &files {
        links += link_targets(&read(file)).len();
        problems.extend(link_problems(file, &repo()));
    }
    assert!(
        links > 20,
        "only {links} links found: is the link reader broken?"
    );
    assert!(
        problems.is_empty(),
        "broken links:\n  {}",
        problems.join("\n  ")
    );
}

#[test]
fn the_link_check_can_fail() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("docs-link-test");
    std::fs::create_dir_all(&dir).unwrap();
    let page = dir.join("page.md");
    std::fs::write(
        &page,
        "# Title\n\n## A `code` heading: yes\n\n[ok](page.md) [ok](#a-code-heading-yes) [bad](missing.md)\n\
         [bad](#nowhere) [out](../../../../../../../../../../etc/passwd) `[code](skipped.md)` [web](https://example.org)\n\
         ```\n[fenced](skipped.md)\n```\n",
    )
    .unwrap();
    let problems = link_problems(&page, &dir);
    assert_eq!(problems.len(), 3, "{problems:#?}");
    assert!(
        problems[0].contains("missing.md")
            && problems[1].contains("#nowhere")
            && problems[2].contains("passwd"),
        "{problems:#?}"
    );
}
