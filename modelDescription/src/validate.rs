//! The FMI 2.0 standard's consistency rules for a model description, each a small public
//! function returning the [`Problem`]s it finds; [`validate`] runs them all.
//!
//! Sections refer to FMI 2.0.x: §2.2.1 (root attributes), §2.2.2 (UnitDefinitions),
//! §2.2.3 (TypeDefinitions), §2.2.4 (LogCategories), §2.2.5 (DefaultExperiment),
//! §2.2.7 (ModelVariables), §2.2.8 (ModelStructure), §4.3.1 (CoSimulation).
//! Variable indices in messages are the 1-based ModelVariables indices.
//!
//! # Severity: a strict checker, a liberal importer
//!
//! [`validate`] reports every breach; the exporters (this project's `build.rs` and its
//! whole-FMU tests) require it to report none, and `cosim validate` prints them all. Each
//! [`Problem`] also carries the [`Severity`] an importer should give it, set where the rule
//! function finds the breach (the `refuse(…)` calls below; everything else is `warn(…)`):
//!
//! [`Severity::Refuse`] is kept for breaches that make a lookup an importer or master performs
//! ambiguous or out of range, so that running the FMU would be unsafe or meaningless:
//! - fmiVersion of another major version than 2 (§2.2.1);
//! - no `<CoSimulation>` element, or a `modelIdentifier` that is not a plain file name
//!   (§4.3.1: it names the shared library);
//! - two variables with the same name (§2.2.7: lookup by name);
//! - two variables of one base type with the same value reference that can both be set
//!   (causality parameter or input): setting one would silently overwrite the other, and the
//!   standard does not allow such aliases (§2.2.7). Other shared value references are
//!   legal aliases (at most one settable variable in the set): no problem at all;
//! - two type definitions with the same name (§2.2.3: lookup of a declared type, e.g. the
//!   items of an Enumeration by name);
//! - a ModelStructure index, a `dependencies` entry or a `derivative` attribute that is not
//!   a variable index (§2.2.7, §2.2.8), and `dependenciesKind` of another length than its
//!   `dependencies` (the two lists cannot be paired).
//!
//! Everything else is [`Severity::Warn`]: the FMU loads and runs, the problem is kept with
//! the FMU. These are the breaches the ecosystem's importers tolerate: dependency lists that
//! name parameters (the Reference FMU BouncingBall's `g`), InitialUnknowns or Outputs that
//! are not the required set or order, a missing `start` (on an input the FMU's own default
//! applies), a structured-name breach, undeclared units, bounds, illegal
//! causality/variability/initial combinations, an empty GUID (the FMU itself checks the GUID
//! it is instantiated with), log categories and the default experiment.

use std::collections::{BTreeSet, HashMap, HashSet};
use std::fmt;

use crate::model::*;

/// What an importer does with a [`Problem`]: refuse the FMU, or load it and warn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Severity {
    /// Running the FMU would be unsafe or meaningless: the importer refuses it.
    Refuse,
    /// A breach of the standard the ecosystem tolerates: the FMU loads, with a warning.
    Warn,
}

impl fmt::Display for Severity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Severity::Refuse => "error",
            Severity::Warn => "warning",
        })
    }
}

/// One violated rule: `message` names the offending variable/element, `section` the
/// standard's section the rule comes from, `severity` what an importer does about it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// The standard cited: "FMI 2.0" or "FMI 3.0".
    pub standard: &'static str,
    pub section: &'static str,
    pub severity: Severity,
    pub message: String,
}

impl Problem {
    /// Whether an importer must refuse the FMU ([`Severity::Refuse`]).
    pub fn is_refusal(&self) -> bool {
        self.severity == Severity::Refuse
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} ({} §{})", self.message, self.standard, self.section)
    }
}

/// A breach the importer tolerates (the FMU loads; the problem is kept as a warning).
fn warn(section: &'static str, message: String) -> Problem {
    Problem {
        standard: "FMI 2.0",
        section,
        severity: Severity::Warn,
        message,
    }
}

/// A breach that makes loading the FMU unsafe or meaningless (the importer refuses it).
fn refuse(section: &'static str, message: String) -> Problem {
    Problem {
        standard: "FMI 2.0",
        section,
        severity: Severity::Refuse,
        message,
    }
}

fn label(index: usize, v: &ScalarVariable) -> String {
    format!("variable \"{}\" (index {})", v.name, index + 1)
}

/// Iterates `(0-based position, variable)`.
fn variables(md: &ModelDescription) -> impl Iterator<Item = (usize, &ScalarVariable)> {
    md.model_variables.iter().enumerate()
}

/// Runs every rule of this module and returns all problems found, of either [`Severity`]
/// (empty: valid).
pub fn validate(md: &ModelDescription) -> Vec<Problem> {
    let checks: [fn(&ModelDescription) -> Vec<Problem>; 22] = [
        check_fmi_version,
        check_guid,
        check_naming_convention,
        check_structured_names,
        check_co_simulation,
        check_model_exchange,
        check_unique_names,
        check_unique_value_references,
        check_causality_variability,
        check_initial,
        check_start_values,
        check_continuous_only_real,
        check_multiple_set_only_inputs,
        check_bounds,
        check_units,
        check_declared_types,
        check_outputs,
        check_derivatives,
        check_initial_unknowns,
        check_dependencies,
        check_log_categories,
        check_default_experiment,
    ];
    checks.iter().flat_map(|check| check(md)).collect()
}

// ---------------------------------------------------------------------------------------------
// Root element and CoSimulation
// ---------------------------------------------------------------------------------------------

/// §2.2.1: `fmiVersion` is "2.0". Another 2.x spelling is a warning, another major version
/// a refusal.
pub fn check_fmi_version(md: &ModelDescription) -> Vec<Problem> {
    let message = format!("fmiVersion is \"{}\", must be \"2.0\"", md.fmi_version);
    if md.fmi_version == "2.0" {
        Vec::new()
    } else if md.fmi_version.split('.').next() == Some("2") {
        vec![warn("2.2.1", message)]
    } else {
        vec![refuse("2.2.1", message)]
    }
}

/// §2.2.1: `guid` is non-empty (it ties the XML file to the binary).
pub fn check_guid(md: &ModelDescription) -> Vec<Problem> {
    if md.guid.trim().is_empty() {
        vec![warn("2.2.1", "guid is empty".to_string())]
    } else {
        Vec::new()
    }
}

/// §2.2.1: `variableNamingConvention`, if present, is "flat" or "structured".
pub fn check_naming_convention(md: &ModelDescription) -> Vec<Problem> {
    match md.variable_naming_convention.as_deref() {
        None | Some("flat") | Some("structured") => Vec::new(),
        Some(other) => vec![warn(
            "2.2.1",
            format!("variableNamingConvention is \"{other}\", must be \"flat\" or \"structured\""),
        )],
    }
}

/// §2.2.9: under `variableNamingConvention="structured"` every name follows the grammar
/// `name = identifier | "der(" identifier ["," unsignedInteger] ")"`, `identifier = B-name
/// ["[" unsignedInteger {"," unsignedInteger} "]"] ["." identifier]`, with B-name a letter or
/// `_` followed by letters, digits and `_`, or a quoted name `'…'` (array indices start at 1).
pub fn check_structured_names(md: &ModelDescription) -> Vec<Problem> {
    if md.variable_naming_convention.as_deref() != Some("structured") {
        return Vec::new();
    }
    variables(md)
        .filter(|(_, v)| !is_structured_name(&v.name))
        .map(|(i, v)| warn("2.2.9", format!("{}: the name is not a structured name (variableNamingConvention=\"structured\")", label(i, v))))
        .collect()
}

/// Whether `s` is a name of the structured naming convention ([`check_structured_names`]).
pub fn is_structured_name(s: &str) -> bool {
    match s.strip_prefix("der(").and_then(|r| r.strip_suffix(')')) {
        Some(inner) => {
            let (id, order) = match inner.rsplit_once(',') {
                Some((id, n)) if !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()) => {
                    (id, Some(n))
                }
                _ => (inner, None),
            };
            order.is_none_or(|n| !n.starts_with('0')) && is_structured_identifier(id)
        }
        None => is_structured_identifier(s),
    }
}

fn is_structured_identifier(s: &str) -> bool {
    let mut rest = s;
    loop {
        // B-name or Q-name.
        let name_len = if let Some(q) = rest.strip_prefix('\'') {
            match q.find('\'') {
                Some(end) if end > 0 => end + 2,
                _ => return false,
            }
        } else {
            let mut chars = rest.char_indices();
            match chars.next() {
                Some((_, c)) if c.is_ascii_alphabetic() || c == '_' => {}
                _ => return false,
            }
            chars
                .find(|(_, c)| !(c.is_ascii_alphanumeric() || *c == '_'))
                .map_or(rest.len(), |(i, _)| i)
        };
        rest = &rest[name_len..];
        if let Some(r) = rest.strip_prefix('[') {
            let Some(end) = r.find(']') else { return false };
            let indices_ok = r[..end].split(',').all(|n| {
                !n.is_empty() && !n.starts_with('0') && n.bytes().all(|b| b.is_ascii_digit())
            });
            if !indices_ok {
                return false;
            }
            rest = &r[end + 1..];
        }
        match rest.strip_prefix('.') {
            Some(r) => rest = r,
            None => return rest.is_empty(),
        }
    }
}

/// Whether `s` is a C identifier (`[A-Za-z_][A-Za-z0-9_]*`), as `modelIdentifier` must be
/// (§4.3.1: it prefixes the C function names and names the shared library).
pub fn is_c_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Whether `s` can name the shared library `binaries/<platform>/<s>.<ext>`: non-empty, no
/// path separator or NUL, not `.` or `..` (anything else would load a file outside the
/// FMU's binaries folder).
pub fn is_plain_file_name(s: &str) -> bool {
    !s.is_empty() && !s.contains(['/', '\\', '\0']) && s != "." && s != ".."
}

/// §4.3.1: a `<CoSimulation>` element is present and its `modelIdentifier` is a C identifier.
/// A missing element, or an identifier that is not a plain file name, is a refusal.
pub fn check_co_simulation(md: &ModelDescription) -> Vec<Problem> {
    match &md.co_simulation {
        None => vec![refuse(
            "4.3.1",
            "the <CoSimulation> element is missing".to_string(),
        )],
        Some(cs) if !is_c_identifier(&cs.model_identifier) => {
            let message = format!(
                "CoSimulation modelIdentifier \"{}\" is not a valid C identifier",
                cs.model_identifier
            );
            if is_plain_file_name(&cs.model_identifier) {
                vec![warn("4.3.1", message)]
            } else {
                vec![refuse("4.3.1", format!("{message} nor a plain file name"))]
            }
        }
        Some(_) => Vec::new(),
    }
}

/// §3.3.1, §2.2.8, §3.1 for an FMU with `<ModelExchange>`: its modelIdentifier is a C
/// identifier (as co-simulation's), every variable that is a state derivative (a
/// `derivative` attribute) is listed in `<Derivatives>` (an importer integrates the states
/// of that list and no others), and each state is a continuous Real.
pub fn check_model_exchange(md: &ModelDescription) -> Vec<Problem> {
    let Some(me) = &md.model_exchange else {
        return Vec::new();
    };
    let mut problems = Vec::new();
    if !is_c_identifier(&me.model_identifier) {
        let message = format!(
            "ModelExchange modelIdentifier \"{}\" is not a valid C identifier",
            me.model_identifier
        );
        problems.push(if is_plain_file_name(&me.model_identifier) {
            warn("3.3.1", message)
        } else {
            refuse("3.3.1", format!("{message} nor a plain file name"))
        });
    }
    let listed: HashSet<u32> = md
        .model_structure
        .derivatives
        .iter()
        .map(|u| u.index)
        .collect();
    for (i, v) in variables(md) {
        let VariableKind::Real {
            derivative: Some(state),
            ..
        } = &v.kind
        else {
            continue;
        };
        if !listed.contains(&index_of(i)) {
            problems.push(refuse(
                "2.2.8",
                format!(
                    "{} is a state derivative (derivative = {state}) that ModelStructure/Derivatives \
                     does not list: a Model Exchange importer would not integrate its state",
                    label(i, v)
                ),
            ));
        }
        if let Some(s) = md.variable_by_index(*state) {
            if s.variability != Variability::Continuous {
                problems.push(refuse(
                    "3.1",
                    format!(
                        "\"{}\", the state of {}, has variability {:?}: a continuous-time state \
                         is continuous",
                        s.name,
                        label(i, v),
                        s.variability
                    ),
                ));
            }
        }
    }
    problems
}

// ---------------------------------------------------------------------------------------------
// ModelVariables (§2.2.7)
// ---------------------------------------------------------------------------------------------

/// §2.2.7: variable names are non-empty and unique (a repeated name is a refusal).
pub fn check_unique_names(md: &ModelDescription) -> Vec<Problem> {
    let mut seen: HashMap<&str, usize> = HashMap::new();
    let mut problems = Vec::new();
    for (i, v) in variables(md) {
        if v.name.is_empty() {
            problems.push(warn(
                "2.2.7",
                format!("variable at index {} has an empty name", i + 1),
            ));
        } else if let Some(first) = seen.insert(&v.name, i) {
            problems.push(refuse(
                "2.2.7",
                format!(
                    "variable name \"{}\" is used at index {} and index {}",
                    v.name,
                    first + 1,
                    i + 1
                ),
            ));
        }
    }
    problems
}

/// The value-reference space of a variable (§2.2.7: value references are unique per base
/// type; Enumerations are accessed with fmi2Get/SetInteger and share the Integer space).
pub fn value_reference_space(kind: &VariableKind) -> &'static str {
    match kind {
        VariableKind::Real { .. } => "Real",
        VariableKind::Integer { .. } | VariableKind::Enumeration { .. } => "Integer/Enumeration",
        VariableKind::Boolean { .. } => "Boolean",
        VariableKind::String { .. } => "String",
    }
}

/// Whether the importer sets the variable with fmi2Set… (causality parameter or input).
fn is_settable(v: &ScalarVariable) -> bool {
    matches!(v.causality, Causality::Parameter | Causality::Input)
}

/// §2.2.7: no two variables of the same base type share a value reference. The standard
/// allows this for aliases (variables with identical values), but not for two variables the
/// importer can both set: such a pair is a refusal; any other repeat is a legal alias and
/// no problem (this project's exporters give every variable its own value reference).
pub fn check_unique_value_references(md: &ModelDescription) -> Vec<Problem> {
    let mut sets: HashMap<(&str, u32), Vec<usize>> = HashMap::new();
    let mut problems = Vec::new();
    for (i, v) in variables(md) {
        let space = value_reference_space(&v.kind);
        let set = sets.entry((space, v.value_reference)).or_default();
        let settable_alias = set
            .iter()
            .copied()
            .find(|&j| is_settable(&md.model_variables[j]));
        match (set.first().copied(), settable_alias) {
            (None, _) => {}
            (Some(_), Some(j)) if is_settable(v) => problems.push(refuse(
                "2.2.7",
                format!(
                    "{} has value reference {} ({space}), already used by {}: both are {}, \
                     so setting one would overwrite the other (settable variables cannot be aliases)",
                    label(i, v),
                    v.value_reference,
                    label(j, &md.model_variables[j]),
                    if v.causality == md.model_variables[j].causality {
                        format!("causality=\"{}\"", v.causality.xml_name())
                    } else {
                        "set by the importer (parameter or input)".to_string()
                    },
                ),
            )),
            // A legal alias (FMI 2.0 §2.2.7: at most one settable variable of a set sharing a
            // value reference): not a breach, so not a problem.
            (Some(_), _) => {}
        }
        set.push(i);
    }
    problems
}

/// §2.2.7 table of causality × variability: the legal combinations are
/// constant: output, local; fixed/tunable: parameter, calculatedParameter, local;
/// discrete: input, output, local; continuous: input, output, local, independent.
pub fn is_legal_combination(causality: Causality, variability: Variability) -> bool {
    use Causality as C;
    use Variability as V;
    match variability {
        V::Constant => matches!(causality, C::Output | C::Local),
        V::Fixed | V::Tunable => {
            matches!(causality, C::Parameter | C::CalculatedParameter | C::Local)
        }
        V::Discrete => matches!(causality, C::Input | C::Output | C::Local),
        V::Continuous => matches!(causality, C::Input | C::Output | C::Local | C::Independent),
    }
}

/// §2.2.7: every variable has a legal causality/variability combination.
pub fn check_causality_variability(md: &ModelDescription) -> Vec<Problem> {
    variables(md)
        .filter(|(_, v)| !is_legal_combination(v.causality, v.variability))
        .map(|(i, v)| {
            warn(
                "2.2.7",
                format!(
                    "{}: causality=\"{}\" with variability=\"{}\" is not allowed",
                    label(i, v),
                    v.causality.xml_name(),
                    v.variability.xml_name()
                ),
            )
        })
        .collect()
}

/// §2.2.7 table of `initial`: the values allowed for a (legal) causality/variability
/// combination. Empty: `initial` must not be given (inputs, the independent variable, and
/// illegal combinations).
/// - A (constant output/local; fixed/tunable parameter): exact
/// - B (fixed/tunable calculatedParameter or local): approx, calculated
/// - C (discrete/continuous output or local): exact, approx, calculated
/// - D, E (input, independent): none
pub fn allowed_initials(causality: Causality, variability: Variability) -> &'static [Initial] {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    if !is_legal_combination(causality, variability) {
        return &[];
    }
    match (causality, variability) {
        (C::Output | C::Local, V::Constant) | (C::Parameter, _) => &[I::Exact],
        (C::CalculatedParameter, _) | (C::Local, V::Fixed | V::Tunable) => {
            &[I::Approx, I::Calculated]
        }
        (C::Output | C::Local, _) => &[I::Exact, I::Approx, I::Calculated],
        (C::Input | C::Independent, _) => &[],
    }
}

/// §2.2.7: the `initial` implied when the attribute is absent: exact for case A, calculated
/// for B and C, none for inputs and the independent variable.
pub fn default_initial(causality: Causality, variability: Variability) -> Option<Initial> {
    match allowed_initials(causality, variability) {
        [] => None,
        [only] => Some(*only),
        _ => Some(Initial::Calculated),
    }
}

/// The `initial` that applies to `v`: the attribute, or else the default of §2.2.7.
pub fn effective_initial(v: &ScalarVariable) -> Option<Initial> {
    v.initial
        .or_else(|| default_initial(v.causality, v.variability))
}

/// §2.2.7: an explicit `initial` is one the table allows for the combination (inputs and
/// the independent variable must not have one). Illegal combinations are reported by
/// [`check_causality_variability`] only.
pub fn check_initial(md: &ModelDescription) -> Vec<Problem> {
    let mut problems = Vec::new();
    for (i, v) in variables(md) {
        let Some(initial) = v.initial else { continue };
        if !is_legal_combination(v.causality, v.variability) {
            continue;
        }
        let allowed = allowed_initials(v.causality, v.variability);
        if !allowed.contains(&initial) {
            let names: Vec<&str> = allowed.iter().map(|a| a.xml_name()).collect();
            let expected = if names.is_empty() {
                "no initial attribute".to_string()
            } else {
                format!("initial = {}", names.join(" or "))
            };
            problems.push(warn(
                "2.2.7",
                format!(
                    "{}: initial=\"{}\" is not allowed for causality=\"{}\", variability=\"{}\" (allowed: {expected})",
                    label(i, v),
                    initial.xml_name(),
                    v.causality.xml_name(),
                    v.variability.xml_name()
                ),
            ));
        }
    }
    problems
}

/// §2.2.7 (`start`): a start value is required if initial is exact or approx or the causality
/// is input, and not allowed if initial is calculated or the causality is independent
/// (using the default `initial` when the attribute is absent).
pub fn check_start_values(md: &ModelDescription) -> Vec<Problem> {
    let mut problems = Vec::new();
    for (i, v) in variables(md) {
        let initial = effective_initial(v);
        let has_start = v.kind.has_start();
        let required = matches!(initial, Some(Initial::Exact | Initial::Approx))
            || v.causality == Causality::Input;
        let forbidden =
            initial == Some(Initial::Calculated) || v.causality == Causality::Independent;
        let why = match (initial, v.causality) {
            (_, Causality::Input) => "causality=\"input\"".to_string(),
            (_, Causality::Independent) => "causality=\"independent\"".to_string(),
            (Some(init), _) => format!("initial=\"{}\"", init.xml_name()),
            (None, _) => String::new(),
        };
        if required && !has_start {
            problems.push(warn(
                "2.2.7",
                format!("{} has {why} but no start value", label(i, v)),
            ));
        } else if forbidden && has_start {
            problems.push(warn(
                "2.2.7",
                format!("{} has {why} and must not have a start value", label(i, v)),
            ));
        }
    }
    problems
}

/// §2.2.7: only Real variables may have variability continuous.
pub fn check_continuous_only_real(md: &ModelDescription) -> Vec<Problem> {
    variables(md)
        .filter(|(_, v)| {
            v.variability == Variability::Continuous && !matches!(v.kind, VariableKind::Real { .. })
        })
        .map(|(i, v)| {
            warn(
                "2.2.7",
                format!(
                    "{} is of type {} and cannot be continuous (only Real can)",
                    label(i, v),
                    v.kind.type_name()
                ),
            )
        })
        .collect()
}

/// §2.2.7: `canHandleMultipleSetPerTimeInstant` is only for inputs.
pub fn check_multiple_set_only_inputs(md: &ModelDescription) -> Vec<Problem> {
    variables(md)
        .filter(|(_, v)| {
            v.can_handle_multiple_set_per_time_instant.is_some() && v.causality != Causality::Input
        })
        .map(|(i, v)| {
            warn(
                "2.2.7",
                format!(
                    "{} sets canHandleMultipleSetPerTimeInstant but is not an input",
                    label(i, v)
                ),
            )
        })
        .collect()
}

fn bounds_problems<T: PartialOrd + fmt::Display + Copy>(
    what: &str,
    min: Option<T>,
    max: Option<T>,
    start: Option<T>,
) -> Vec<Problem> {
    let mut problems = Vec::new();
    if let (Some(lo), Some(hi)) = (min, max) {
        if lo > hi {
            problems.push(warn(
                "2.2.7",
                format!("{what}: min = {lo} is greater than max = {hi}"),
            ));
        }
    }
    if let Some(s) = start {
        if let Some(lo) = min.filter(|lo| s < *lo) {
            problems.push(warn(
                "2.2.7",
                format!("{what}: start = {s} is below min = {lo}"),
            ));
        }
        if let Some(hi) = max.filter(|hi| s > *hi) {
            problems.push(warn(
                "2.2.7",
                format!("{what}: start = {s} is above max = {hi}"),
            ));
        }
    }
    problems
}

/// §2.2.3, §2.2.7: min ≤ max and min ≤ start ≤ max, for type definitions and variables; a
/// variable's bounds default to those of its declared type.
pub fn check_bounds(md: &ModelDescription) -> Vec<Problem> {
    let mut problems = Vec::new();
    for t in &md.type_definitions {
        let what = format!("type \"{}\"", t.name);
        match &t.kind {
            SimpleTypeKind::Real(r) => problems.extend(bounds_problems(&what, r.min, r.max, None)),
            SimpleTypeKind::Integer { min, max, .. } => {
                problems.extend(bounds_problems(&what, *min, *max, None))
            }
            _ => {}
        }
    }
    for (i, v) in variables(md) {
        let declared = v
            .kind
            .declared_type()
            .and_then(|n| md.simple_type(n))
            .map(|t| &t.kind);
        let what = label(i, v);
        match &v.kind {
            VariableKind::Real {
                attributes, start, ..
            } => {
                let ty = match declared {
                    Some(SimpleTypeKind::Real(r)) => Some(r),
                    _ => None,
                };
                let min = attributes.min.or(ty.and_then(|r| r.min));
                let max = attributes.max.or(ty.and_then(|r| r.max));
                problems.extend(bounds_problems(&what, min, max, *start));
            }
            VariableKind::Integer {
                min, max, start, ..
            } => {
                let (tmin, tmax) = match declared {
                    Some(SimpleTypeKind::Integer { min, max, .. }) => (*min, *max),
                    _ => (None, None),
                };
                problems.extend(bounds_problems(&what, min.or(tmin), max.or(tmax), *start));
            }
            VariableKind::Enumeration {
                min, max, start, ..
            } => {
                problems.extend(bounds_problems(&what, *min, *max, *start));
            }
            VariableKind::Boolean { .. } | VariableKind::String { .. } => {}
        }
    }
    problems
}

fn unit_problems(
    md: &ModelDescription,
    what: &str,
    unit: Option<&str>,
    display_unit: Option<&str>,
) -> Vec<Problem> {
    let mut problems = Vec::new();
    let defined = unit.and_then(|u| md.unit(u));
    if let (Some(u), None) = (unit, defined) {
        problems.push(warn(
            "2.2.2",
            format!("{what}: unit \"{u}\" is not defined in UnitDefinitions"),
        ));
    }
    match (display_unit, unit, defined) {
        (Some(d), None, _) => problems.push(warn(
            "2.2.2",
            format!("{what}: displayUnit \"{d}\" is given without a unit"),
        )),
        (Some(d), Some(u), Some(def)) if !def.display_units.iter().any(|du| du.name == d) => {
            problems.push(warn(
                "2.2.2",
                format!("{what}: displayUnit \"{d}\" is not a DisplayUnit of unit \"{u}\""),
            ))
        }
        _ => {}
    }
    problems
}

/// §2.2.2: unit names are unique, display-unit names unique within their unit; every `unit`
/// used by a Real variable or type definition is defined, and every `displayUnit` is one of
/// that unit's DisplayUnits. A variable's unit/displayUnit default to its declared type's.
pub fn check_units(md: &ModelDescription) -> Vec<Problem> {
    let mut problems = Vec::new();
    let mut names = HashSet::new();
    for u in &md.unit_definitions {
        if !names.insert(u.name.as_str()) {
            problems.push(warn(
                "2.2.2",
                format!("unit \"{}\" is defined more than once", u.name),
            ));
        }
        let mut display = HashSet::new();
        for d in &u.display_units {
            if !display.insert(d.name.as_str()) {
                problems.push(warn(
                    "2.2.2",
                    format!(
                        "unit \"{}\" defines DisplayUnit \"{}\" more than once",
                        u.name, d.name
                    ),
                ));
            }
        }
    }
    for t in &md.type_definitions {
        if let SimpleTypeKind::Real(r) = &t.kind {
            let what = format!("type \"{}\"", t.name);
            problems.extend(unit_problems(
                md,
                &what,
                r.unit.as_deref(),
                r.display_unit.as_deref(),
            ));
        }
    }
    for (i, v) in variables(md) {
        if let VariableKind::Real {
            declared_type,
            attributes,
            ..
        } = &v.kind
        {
            let ty = match declared_type
                .as_deref()
                .and_then(|n| md.simple_type(n))
                .map(|t| &t.kind)
            {
                Some(SimpleTypeKind::Real(r)) => Some(r),
                _ => None,
            };
            let unit = attributes
                .unit
                .as_deref()
                .or(ty.and_then(|r| r.unit.as_deref()));
            let display = attributes
                .display_unit
                .as_deref()
                .or(ty.and_then(|r| r.display_unit.as_deref()));
            // Problems of an inherited unit are reported once, at the type.
            let own_unit = attributes.unit.is_some() || attributes.display_unit.is_some();
            if own_unit {
                problems.extend(unit_problems(md, &label(i, v), unit, display));
            }
        }
    }
    problems
}

/// §2.2.3: type names are unique and differ from all variable names; an Enumeration type has
/// items with unique values; every `declaredType` names an existing type of the same kind; an
/// Enumeration variable's start value is one of its type's item values.
pub fn check_declared_types(md: &ModelDescription) -> Vec<Problem> {
    let mut problems = Vec::new();
    let mut names = HashSet::new();
    let variable_names: HashSet<&str> =
        md.model_variables.iter().map(|v| v.name.as_str()).collect();
    for t in &md.type_definitions {
        if !names.insert(t.name.as_str()) {
            problems.push(refuse(
                "2.2.3",
                format!("type \"{}\" is defined more than once", t.name),
            ));
        }
        if variable_names.contains(t.name.as_str()) {
            problems.push(warn(
                "2.2.3",
                format!("type \"{}\" has the same name as a variable", t.name),
            ));
        }
        if let SimpleTypeKind::Enumeration { items, .. } = &t.kind {
            if items.is_empty() {
                problems.push(warn(
                    "2.2.3",
                    format!("enumeration type \"{}\" has no items", t.name),
                ));
            }
            let mut values = HashSet::new();
            for item in items {
                if !values.insert(item.value) {
                    problems.push(warn(
                        "2.2.3",
                        format!(
                            "enumeration type \"{}\": item value {} is used more than once",
                            t.name, item.value
                        ),
                    ));
                }
            }
        }
    }
    for (i, v) in variables(md) {
        let Some(name) = v.kind.declared_type() else {
            continue;
        };
        let Some(t) = md.simple_type(name) else {
            problems.push(warn(
                "2.2.3",
                format!(
                    "{}: declaredType \"{name}\" is not defined in TypeDefinitions",
                    label(i, v)
                ),
            ));
            continue;
        };
        if t.kind.type_name() != v.kind.type_name() {
            problems.push(warn(
                "2.2.3",
                format!(
                    "{} is {} but its declaredType \"{name}\" is {}",
                    label(i, v),
                    v.kind.type_name(),
                    t.kind.type_name()
                ),
            ));
            continue;
        }
        if let (
            VariableKind::Enumeration { start: Some(s), .. },
            SimpleTypeKind::Enumeration { items, .. },
        ) = (&v.kind, &t.kind)
        {
            if !items.iter().any(|item| item.value == *s) {
                problems.push(warn(
                    "2.2.3",
                    format!(
                        "{}: start = {s} is not an item value of enumeration \"{name}\"",
                        label(i, v)
                    ),
                ));
            }
        }
    }
    problems
}

// ---------------------------------------------------------------------------------------------
// ModelStructure (§2.2.8)
// ---------------------------------------------------------------------------------------------

fn in_range(md: &ModelDescription, index: u32) -> bool {
    md.variable_by_index(index).is_some()
}

/// Problems common to all three lists: index in range, no repeats, ascending order (if
/// `sorted`). Returns the in-range indices in list order.
fn list_problems(
    md: &ModelDescription,
    list: &str,
    unknowns: &[Unknown],
    sorted: bool,
    problems: &mut Vec<Problem>,
) -> Vec<u32> {
    let n = md.model_variables.len();
    let mut seen = HashSet::new();
    let mut valid = Vec::new();
    for u in unknowns {
        if !in_range(md, u.index) {
            problems.push(refuse(
                "2.2.8",
                format!(
                    "ModelStructure/{list}: index {} is out of range 1..={n}",
                    u.index
                ),
            ));
            continue;
        }
        if !seen.insert(u.index) {
            problems.push(warn(
                "2.2.8",
                format!("ModelStructure/{list}: index {} is listed twice", u.index),
            ));
            continue;
        }
        valid.push(u.index);
    }
    if sorted && valid.windows(2).any(|w| w[0] > w[1]) {
        problems.push(warn(
            "2.2.8",
            format!("ModelStructure/{list}: entries are not ordered by index"),
        ));
    }
    valid
}

fn name_of(md: &ModelDescription, index: u32) -> String {
    match md.variable_by_index(index) {
        Some(v) => format!("variable \"{}\" (index {index})", v.name),
        None => format!("index {index}"),
    }
}

/// Compares the listed indices with the expected set, reporting missing and extra entries.
fn set_problems(
    md: &ModelDescription,
    list: &str,
    listed: &[u32],
    expected: &BTreeSet<u32>,
    why: &str,
) -> Vec<Problem> {
    let listed_set: BTreeSet<u32> = listed.iter().copied().collect();
    let mut problems = Vec::new();
    for missing in expected.difference(&listed_set) {
        problems.push(warn(
            "2.2.8",
            format!(
                "ModelStructure/{list} lacks {} ({why})",
                name_of(md, *missing)
            ),
        ));
    }
    for extra in listed_set.difference(expected) {
        problems.push(warn(
            "2.2.8",
            format!(
                "ModelStructure/{list} lists {}, which does not belong there ({why})",
                name_of(md, *extra)
            ),
        ));
    }
    problems
}

/// §2.2.8: `<Outputs>` lists exactly the variables with causality output, ordered by index.
pub fn check_outputs(md: &ModelDescription) -> Vec<Problem> {
    let mut problems = Vec::new();
    let listed = list_problems(
        md,
        "Outputs",
        &md.model_structure.outputs,
        true,
        &mut problems,
    );
    let expected: BTreeSet<u32> = variables(md)
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| index_of(i))
        .collect();
    problems.extend(set_problems(
        md,
        "Outputs",
        &listed,
        &expected,
        "it must hold exactly the causality=\"output\" variables",
    ));
    problems
}

/// 1-based index of a 0-based position (ModelVariables has far fewer than 2³² entries).
fn index_of(position: usize) -> u32 {
    u32::try_from(position + 1).unwrap_or(u32::MAX)
}

/// §2.2.7 (`derivative`), §2.2.8: every `derivative` attribute refers to an existing Real
/// variable; `<Derivatives>` entries are distinct and refer to Real variables that have a
/// `derivative` attribute.
pub fn check_derivatives(md: &ModelDescription) -> Vec<Problem> {
    let mut problems = Vec::new();
    for (i, v) in variables(md) {
        if let VariableKind::Real {
            derivative: Some(d),
            ..
        } = &v.kind
        {
            match md.variable_by_index(*d) {
                None => problems.push(refuse(
                    "2.2.7",
                    format!(
                        "{}: derivative = {d} does not refer to a variable",
                        label(i, v)
                    ),
                )),
                Some(state) if !matches!(state.kind, VariableKind::Real { .. }) => {
                    problems.push(warn(
                        "2.2.7",
                        format!(
                            "{}: derivative = {d} refers to \"{}\", which is not Real",
                            label(i, v),
                            state.name
                        ),
                    ))
                }
                Some(_) => {}
            }
        }
    }
    let listed = list_problems(
        md,
        "Derivatives",
        &md.model_structure.derivatives,
        false,
        &mut problems,
    );
    for index in listed {
        if let Some(v) = md.variable_by_index(index) {
            if !matches!(
                v.kind,
                VariableKind::Real {
                    derivative: Some(_),
                    ..
                }
            ) {
                problems.push(warn(
                    "2.2.8",
                    format!(
                        "ModelStructure/Derivatives lists {}, which is not a Real variable with a derivative attribute",
                        name_of(md, index)
                    ),
                ));
            }
        }
    }
    problems
}

/// Indices of the state derivatives listed in `<Derivatives>` and the states they refer to.
fn derivatives_and_states(md: &ModelDescription) -> Vec<(u32, u32)> {
    md.model_structure
        .derivatives
        .iter()
        .filter_map(|u| match md.variable_by_index(u.index).map(|v| &v.kind) {
            Some(VariableKind::Real {
                derivative: Some(s),
                ..
            }) if in_range(md, *s) => Some((u.index, *s)),
            _ => None,
        })
        .collect()
}

/// The indices `<InitialUnknowns>` must hold (§2.2.8): outputs with initial approx or
/// calculated, calculated parameters, and the states and state derivatives of
/// `<Derivatives>` with initial approx or calculated.
pub fn expected_initial_unknowns(md: &ModelDescription) -> BTreeSet<u32> {
    let not_exact = |v: &ScalarVariable| {
        matches!(
            effective_initial(v),
            Some(Initial::Approx | Initial::Calculated)
        )
    };
    let mut expected: BTreeSet<u32> = variables(md)
        .filter(|(_, v)| {
            (v.causality == Causality::Output && not_exact(v))
                || v.causality == Causality::CalculatedParameter
        })
        .map(|(i, _)| index_of(i))
        .collect();
    for (der, state) in derivatives_and_states(md) {
        for index in [der, state] {
            if md.variable_by_index(index).is_some_and(not_exact) {
                expected.insert(index);
            }
        }
    }
    expected
}

/// §2.2.8: `<InitialUnknowns>` lists exactly [`expected_initial_unknowns`], ordered by index.
pub fn check_initial_unknowns(md: &ModelDescription) -> Vec<Problem> {
    let mut problems = Vec::new();
    let listed = list_problems(
        md,
        "InitialUnknowns",
        &md.model_structure.initial_unknowns,
        true,
        &mut problems,
    );
    problems.extend(set_problems(
        md,
        "InitialUnknowns",
        &listed,
        &expected_initial_unknowns(md),
        "it must hold the outputs with initial approx/calculated, the calculated parameters and \
         the states/derivatives with initial approx/calculated",
    ));
    problems
}

/// Whether the variable at a 1-based index is a Known of a ModelStructure list.
type KnownTest<'a> = dyn Fn(u32, &ScalarVariable) -> bool + 'a;

/// §2.2.8: the `dependencies` of every Unknown are ascending, distinct, existing indices of
/// Knowns: for `<Outputs>`/`<Derivatives>` inputs, continuous-time states (variables named by
/// a `derivative` attribute) and the independent variable; for `<InitialUnknowns>` inputs,
/// variables with initial exact and the independent variable. `dependenciesKind` requires
/// `dependencies` of the same length; kinds other than "dependent" are only for Real unknowns
/// and Knowns, and `<InitialUnknowns>` allows only "dependent" and "constant".
pub fn check_dependencies(md: &ModelDescription) -> Vec<Problem> {
    let states: HashSet<u32> = variables(md)
        .filter_map(|(_, v)| match v.kind {
            VariableKind::Real { derivative, .. } => derivative,
            _ => None,
        })
        .collect();
    let step_known = |index: u32, v: &ScalarVariable| {
        matches!(v.causality, Causality::Input | Causality::Independent) || states.contains(&index)
    };
    let init_known = |_: u32, v: &ScalarVariable| {
        matches!(v.causality, Causality::Input | Causality::Independent)
            || effective_initial(v) == Some(Initial::Exact)
    };
    let ms = &md.model_structure;
    let mut problems = Vec::new();
    let lists: [(&str, &[Unknown], &KnownTest, &str); 3] = [
        (
            "Outputs",
            &ms.outputs,
            &step_known,
            "an input, a continuous-time state or the independent variable",
        ),
        (
            "Derivatives",
            &ms.derivatives,
            &step_known,
            "an input, a continuous-time state or the independent variable",
        ),
        (
            "InitialUnknowns",
            &ms.initial_unknowns,
            &init_known,
            "an input, a variable with initial=\"exact\" or the independent variable",
        ),
    ];
    for (list, unknowns, is_known, known_desc) in lists {
        for u in unknowns {
            let who = format!("ModelStructure/{list}: Unknown {}", name_of(md, u.index));
            let unknown_is_real = matches!(
                md.variable_by_index(u.index).map(|v| &v.kind),
                Some(VariableKind::Real { .. })
            );
            let deps = u.dependencies.as_deref().unwrap_or(&[]);
            match (&u.dependencies, &u.dependencies_kind) {
                (None, Some(_)) => problems.push(warn(
                    "2.2.8",
                    format!("{who} has dependenciesKind without dependencies"),
                )),
                (Some(d), Some(k)) if d.len() != k.len() => problems.push(refuse(
                    "2.2.8",
                    format!(
                        "{who} has {} dependencies but {} dependenciesKind entries",
                        d.len(),
                        k.len()
                    ),
                )),
                _ => {}
            }
            if deps.windows(2).any(|w| w[0] >= w[1]) {
                problems.push(warn(
                    "2.2.8",
                    format!("{who}: dependencies are not strictly ascending"),
                ));
            }
            for (k, &dep) in deps.iter().enumerate() {
                let Some(v) = md.variable_by_index(dep) else {
                    problems.push(refuse(
                        "2.2.8",
                        format!("{who}: dependency {dep} is not a variable index"),
                    ));
                    continue;
                };
                if !is_known(dep, v) {
                    problems.push(warn(
                        "2.2.8",
                        format!(
                            "{who}: dependency {} is not a Known ({known_desc})",
                            name_of(md, dep)
                        ),
                    ));
                }
                let kind = u
                    .dependencies_kind
                    .as_ref()
                    .and_then(|kinds| kinds.get(k))
                    .copied();
                if let Some(kind) = kind.filter(|k| *k != DependencyKind::Dependent) {
                    if list == "InitialUnknowns" && kind != DependencyKind::Constant {
                        problems.push(warn(
                            "2.2.8",
                            format!(
                                "{who}: dependenciesKind \"{}\" for {} is not allowed in InitialUnknowns (only dependent or constant)",
                                kind.xml_name(),
                                name_of(md, dep)
                            ),
                        ));
                    }
                    if !unknown_is_real || !matches!(v.kind, VariableKind::Real { .. }) {
                        problems.push(warn(
                            "2.2.8",
                            format!(
                                "{who}: dependenciesKind \"{}\" for {} requires Real variables",
                                kind.xml_name(),
                                name_of(md, dep)
                            ),
                        ));
                    }
                }
            }
        }
    }
    problems
}

// ---------------------------------------------------------------------------------------------
// LogCategories, DefaultExperiment
// ---------------------------------------------------------------------------------------------

/// §2.2.4: log category names are unique.
pub fn check_log_categories(md: &ModelDescription) -> Vec<Problem> {
    let mut seen = HashSet::new();
    md.log_categories
        .iter()
        .filter(|c| !seen.insert(c.name.as_str()))
        .map(|c| {
            warn(
                "2.2.4",
                format!("log category \"{}\" is defined more than once", c.name),
            )
        })
        .collect()
}

/// §2.2.5: startTime < stopTime (when both are given); stepSize and tolerance are positive.
pub fn check_default_experiment(md: &ModelDescription) -> Vec<Problem> {
    let Some(de) = &md.default_experiment else {
        return Vec::new();
    };
    let mut problems = Vec::new();
    if let (Some(start), Some(stop)) = (de.start_time, de.stop_time) {
        if start.partial_cmp(&stop) != Some(std::cmp::Ordering::Less) {
            problems.push(warn(
                "2.2.5",
                format!(
                    "DefaultExperiment: startTime = {start} is not less than stopTime = {stop}"
                ),
            ));
        }
    }
    for (name, value) in [("stepSize", de.step_size), ("tolerance", de.tolerance)] {
        if let Some(x) = value.filter(|x| x.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater))
        {
            problems.push(warn(
                "2.2.5",
                format!("DefaultExperiment: {name} = {x} is not positive"),
            ));
        }
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combination_table_has_the_standards_fifteen_legal_cells() {
        let legal: Vec<(Causality, Variability)> = Causality::ALL
            .into_iter()
            .flat_map(|c| Variability::ALL.into_iter().map(move |v| (c, v)))
            .filter(|(c, v)| is_legal_combination(*c, *v))
            .collect();
        assert_eq!(legal.len(), 15);
        assert!(!is_legal_combination(
            Causality::Parameter,
            Variability::Continuous
        ));
        assert!(!is_legal_combination(
            Causality::Input,
            Variability::Constant
        ));
        assert!(!is_legal_combination(Causality::Input, Variability::Fixed));
        assert!(!is_legal_combination(
            Causality::Output,
            Variability::Tunable
        ));
        assert!(!is_legal_combination(
            Causality::Independent,
            Variability::Discrete
        ));
        assert!(is_legal_combination(
            Causality::Local,
            Variability::Constant
        ));
        assert!(is_legal_combination(
            Causality::Independent,
            Variability::Continuous
        ));
    }

    #[test]
    fn initial_table() {
        use Causality as C;
        use Initial as I;
        use Variability as V;
        assert_eq!(allowed_initials(C::Parameter, V::Fixed), &[I::Exact]);
        assert_eq!(allowed_initials(C::Output, V::Constant), &[I::Exact]);
        assert_eq!(
            allowed_initials(C::CalculatedParameter, V::Tunable),
            &[I::Approx, I::Calculated]
        );
        assert_eq!(
            allowed_initials(C::Local, V::Fixed),
            &[I::Approx, I::Calculated]
        );
        assert_eq!(
            allowed_initials(C::Output, V::Continuous),
            &[I::Exact, I::Approx, I::Calculated]
        );
        assert!(allowed_initials(C::Input, V::Continuous).is_empty());
        assert!(allowed_initials(C::Independent, V::Continuous).is_empty());
        assert!(allowed_initials(C::Parameter, V::Continuous).is_empty());
        assert_eq!(default_initial(C::Parameter, V::Tunable), Some(I::Exact));
        assert_eq!(default_initial(C::Local, V::Constant), Some(I::Exact));
        assert_eq!(
            default_initial(C::CalculatedParameter, V::Fixed),
            Some(I::Calculated)
        );
        assert_eq!(default_initial(C::Output, V::Discrete), Some(I::Calculated));
        assert_eq!(default_initial(C::Input, V::Discrete), None);
    }

    #[test]
    fn c_identifiers() {
        assert!(is_c_identifier("HydraulicServo"));
        assert!(is_c_identifier("_a1_B"));
        assert!(!is_c_identifier(""));
        assert!(!is_c_identifier("1abc"));
        assert!(!is_c_identifier("a-b"));
        assert!(!is_c_identifier("a.b"));
        assert!(!is_c_identifier("ä"));
    }
}
