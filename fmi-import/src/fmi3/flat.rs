//! An FMI 3.0 description as FMI 2.0 sees it: one scalar variable per element (`x[1]` … of
//! an array `x`, row-major `x[i,j]` for matrices), numbered by position (the value
//! reference of the flattened variable is its index), with the ModelStructure over elements.

use model_description as md;
use model_description::fmi3 as md3;

/// How the bridge reads and writes one flattened variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Access {
    Float64,
    Float32,
    Int32,
    /// Int8 … UInt64 but Int32, through `i128`.
    Integer(md3::IntType),
    /// An Enumeration (fmi3GetInt64).
    Enumeration,
    Boolean,
    String,
    /// A Binary variable, seen as a String of hexadecimal digits ([`BINARY_TYPE`]).
    Binary,
}

/// The declared type of the String variables that stand for FMI 3.0 Binary variables in the
/// flattened view: their values are the bytes in hexadecimal (two lowercase digits each), and
/// the flattened description defines the type (a `<String>` SimpleType) so that FMI 2.0's rules
/// hold.
pub const BINARY_TYPE: &str = "fmi3Binary";

/// Whether a variable of a (flattened) description stands for an FMI 3.0 Binary variable.
pub fn is_binary(kind: &md::VariableKind) -> bool {
    matches!(kind, md::VariableKind::String { declared_type: Some(t), .. } if t == BINARY_TYPE)
}

/// Two lowercase hexadecimal digits per byte.
pub(crate) fn to_hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The bytes of hexadecimal text (digits of either case, an even number of them).
pub fn from_hex(text: &str) -> Option<Vec<u8>> {
    let text = text.as_bytes();
    if !text.len().is_multiple_of(2) || !text.iter().all(u8::is_ascii_hexdigit) {
        return None;
    }
    text.chunks(2)
        .map(|pair| {
            let digits = std::str::from_utf8(pair).ok()?;
            u8::from_str_radix(digits, 16).ok()
        })
        .collect()
}

/// One element of an FMI 3.0 variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Element {
    pub(crate) vr3: u32,
    pub(crate) index: usize,
    pub(crate) size: usize,
    pub(crate) access: Access,
    /// Index of the variable's first element in the flattened list.
    pub(crate) first: usize,
}

/// The flattened view of an FMI 3.0 description.
#[derive(Debug)]
pub(crate) struct Flat {
    pub(crate) description: md::ModelDescription,
    pub(crate) elements: Vec<Element>,
    /// Variables left out (Clock), by name.
    pub(crate) omitted: Vec<String>,
    /// The elements' start values of every Float64 array (for partial sets).
    pub(crate) starts: std::collections::HashMap<u32, Vec<f64>>,
}

fn access(kind: &md3::VariableKind) -> Option<Access> {
    Some(match kind {
        md3::VariableKind::Float64 { .. } => Access::Float64,
        md3::VariableKind::Float32 { .. } => Access::Float32,
        md3::VariableKind::Int32 { .. } => Access::Int32,
        md3::VariableKind::Integer { ty, .. } => Access::Integer(*ty),
        md3::VariableKind::Enumeration { .. } => Access::Enumeration,
        md3::VariableKind::Boolean { .. } => Access::Boolean,
        md3::VariableKind::String { .. } => Access::String,
        md3::VariableKind::Binary { .. } => Access::Binary,
        md3::VariableKind::Clock => return None,
    })
}

/// `name[i]` or `name[i,j,…]` for element `k` (row-major) of `dims`.
fn element_name(name: &str, dims: &[u64], k: usize) -> String {
    let mut rest = k as u64;
    let mut idx = vec![0u64; dims.len()];
    for (d, n) in dims.iter().enumerate().rev() {
        idx[d] = rest % n + 1;
        rest /= n;
    }
    let list: Vec<String> = idx.iter().map(u64::to_string).collect();
    // FMI 2.0's structured names put the index of a derivative inside: der(x[2]).
    match name.strip_prefix("der(").and_then(|n| n.strip_suffix(')')) {
        Some(state) => format!("der({state}[{}])", list.join(",")),
        None => format!("{name}[{}]", list.join(",")),
    }
}

/// The FMI 2.0 type element of element `k`.
fn kind2(v: &md3::Variable, k: usize, derivative: Option<u32>) -> md::VariableKind {
    match &v.kind {
        md3::VariableKind::Float64 {
            attributes, start, ..
        } => md::VariableKind::Real {
            declared_type: None,
            attributes: attributes.clone(),
            start: start.get(k).copied(),
            derivative,
            reinit: false,
        },
        md3::VariableKind::Float32 { start, .. } => md::VariableKind::Real {
            declared_type: None,
            attributes: md::RealAttributes::default(),
            start: start.get(k).copied(),
            derivative,
            reinit: false,
        },
        md3::VariableKind::Int32 { min, max, start } => md::VariableKind::Integer {
            declared_type: None,
            min: *min,
            max: *max,
            start: start.get(k).copied(),
        },
        md3::VariableKind::Integer { start, .. } => md::VariableKind::Integer {
            declared_type: None,
            min: None,
            max: None,
            start: start.get(k).and_then(|s| i32::try_from(*s).ok()),
        },
        md3::VariableKind::Enumeration {
            declared_type,
            start,
        } => md::VariableKind::Enumeration {
            declared_type: declared_type.clone(),
            min: None,
            max: None,
            start: start.get(k).and_then(|s| i32::try_from(*s).ok()),
        },
        md3::VariableKind::Boolean { start } => md::VariableKind::Boolean {
            declared_type: None,
            start: start.get(k).copied(),
        },
        md3::VariableKind::String { start } => md::VariableKind::String {
            declared_type: None,
            start: start.get(k).cloned(),
        },
        md3::VariableKind::Binary { start } => md::VariableKind::String {
            declared_type: Some(BINARY_TYPE.into()),
            start: start.get(k).map(|bytes| to_hex(bytes)),
        },
        md3::VariableKind::Clock => md::VariableKind::String {
            declared_type: None,
            start: None,
        },
    }
}

/// Flattens `d3`.
pub(crate) fn flatten(d3: &md3::ModelDescription) -> Result<Flat, String> {
    let mut elements = Vec::new();
    let mut omitted = Vec::new();
    let mut first_of = std::collections::HashMap::new();
    for v in &d3.model_variables {
        match access(&v.kind) {
            Some(a) => {
                let size = v.size() as usize;
                first_of.insert(v.value_reference, (elements.len(), size));
                for index in 0..size {
                    elements.push(Element {
                        vr3: v.value_reference,
                        index,
                        size,
                        access: a,
                        first: elements.len() - index,
                    });
                }
            }
            None => omitted.push(v.name.clone()),
        }
    }
    let range = |vr3: u32| -> Result<std::ops::Range<usize>, String> {
        let (first, size) = first_of.get(&vr3).ok_or_else(|| {
            format!("value reference {vr3} is not a variable of a supported type")
        })?;
        Ok(*first..*first + *size)
    };
    let mut variables = Vec::with_capacity(elements.len());
    let mut starts = std::collections::HashMap::new();
    for v in d3
        .model_variables
        .iter()
        .filter(|v| access(&v.kind).is_some())
    {
        let size = v.size() as usize;
        if let md3::VariableKind::Float64 { start, .. } = &v.kind {
            if !v.dimensions.is_empty() {
                let mut s = start.clone();
                s.resize(size, 0.0);
                starts.insert(v.value_reference, s);
            }
        }
        let state = match v.kind.derivative() {
            Some(vr) => Some(range(vr)?),
            None => None,
        };
        for k in 0..size {
            let name = if v.dimensions.is_empty() {
                v.name.clone()
            } else {
                element_name(&v.name, &v.dimensions, k)
            };
            let derivative = state.as_ref().map(|r| (r.start + k) as u32 + 1);
            variables.push(md::ScalarVariable {
                name,
                value_reference: variables.len() as u32,
                description: v.description.clone(),
                causality: v.causality,
                variability: v.variability,
                initial: v.initial,
                can_handle_multiple_set_per_time_instant: None,
                kind: kind2(v, k, derivative),
            });
        }
    }
    let unknowns = |list: &[md3::Unknown], sort: bool| -> Result<Vec<md::Unknown>, String> {
        let mut out = Vec::new();
        for u in list {
            let deps = match &u.dependencies {
                Some(d) => {
                    let mut all = Vec::new();
                    for vr in d {
                        // A dependency on a variable left out (or on time) is not listed.
                        if let Ok(r) = range(*vr) {
                            all.extend(r.map(|i| i as u32 + 1));
                        }
                    }
                    all.sort_unstable();
                    all.dedup();
                    Some(all)
                }
                None => None,
            };
            // An unknown of a type left out (Clock) is not listed.
            let Ok(r) = range(u.value_reference) else {
                continue;
            };
            for i in r {
                out.push(md::Unknown {
                    index: i as u32 + 1,
                    dependencies: deps.clone(),
                    dependencies_kind: None,
                });
            }
        }
        if sort {
            out.sort_by_key(|u| u.index);
        }
        Ok(out)
    };
    let has_binary = elements.iter().any(|e| e.access == Access::Binary);
    let s3 = &d3.model_structure;
    let event_indicators: usize = s3
        .event_indicators
        .iter()
        .map(|u| range(u.value_reference).map(|r| r.len()))
        .sum::<Result<usize, String>>()?;
    // Aliases (FMI 3.0 §2.4.7.1) of scalars: further names of the same value reference.
    let mut aliases = Vec::new();
    for v in d3
        .model_variables
        .iter()
        .filter(|v| v.dimensions.is_empty())
    {
        if let Some(base) = first_of
            .get(&v.value_reference)
            .and_then(|(i, _)| variables.get(*i))
        {
            for a in &v.aliases {
                aliases.push(md::ScalarVariable {
                    name: a.clone(),
                    ..md::ScalarVariable::clone(base)
                });
            }
        }
    }
    variables.extend(aliases);
    let description = md::ModelDescription {
        // The flattened view is an FMI 2.0 description (checked by the FMI 2.0 rules);
        // `Fmu::fmi_version` tells the archive's version.
        fmi_version: "2.0".into(),
        model_name: d3.model_name.clone(),
        guid: d3.instantiation_token.clone(),
        description: d3.description.clone(),
        author: d3.author.clone(),
        version: d3.version.clone(),
        copyright: d3.copyright.clone(),
        license: d3.license.clone(),
        generation_tool: d3.generation_tool.clone(),
        generation_date_and_time: d3.generation_date_and_time.clone(),
        variable_naming_convention: Some("structured".into()),
        number_of_event_indicators: Some(event_indicators as u32),
        model_exchange: d3.model_exchange.as_ref().map(|me| md::ModelExchange {
            model_identifier: me.model_identifier.clone(),
            completed_integrator_step_not_needed: !me.needs_completed_integrator_step,
            can_get_and_set_fmu_state: me.can_get_and_set_fmu_state,
            can_serialize_fmu_state: me.can_serialize_fmu_state,
            provides_directional_derivative: me.provides_directional_derivatives,
            ..Default::default()
        }),
        co_simulation: d3.co_simulation.as_ref().map(|cs| md::CoSimulation {
            model_identifier: cs.model_identifier.clone(),
            can_handle_variable_communication_step_size: cs
                .can_handle_variable_communication_step_size,
            max_output_derivative_order: cs.max_output_derivative_order,
            can_get_and_set_fmu_state: cs.can_get_and_set_fmu_state,
            can_serialize_fmu_state: cs.can_serialize_fmu_state,
            provides_directional_derivative: cs.provides_directional_derivatives,
            ..Default::default()
        }),
        unit_definitions: d3.unit_definitions.clone(),
        type_definitions: d3
            .type_definitions
            .iter()
            .map(|t| md::SimpleType {
                name: t.name.clone(),
                description: t.description.clone(),
                kind: md::SimpleTypeKind::Enumeration {
                    quantity: None,
                    items: t.items.clone(),
                },
            })
            .chain(has_binary.then(|| md::SimpleType {
                name: BINARY_TYPE.into(),
                description: Some("FMI 3.0 Binary: the bytes in hexadecimal".into()),
                kind: md::SimpleTypeKind::String,
            }))
            .collect(),
        log_categories: d3.log_categories.clone(),
        default_experiment: d3.default_experiment.clone(),
        model_variables: variables,
        model_structure: md::ModelStructure {
            outputs: unknowns(&s3.outputs, false)?,
            derivatives: unknowns(&s3.continuous_state_derivatives, false)?,
            initial_unknowns: unknowns(&s3.initial_unknowns, true)?,
        },
    };
    Ok(Flat {
        description,
        elements,
        omitted,
        starts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrices_are_named_row_major() {
        assert_eq!(element_name("A", &[2, 3], 0), "A[1,1]");
        assert_eq!(element_name("A", &[2, 3], 4), "A[2,2]");
        assert_eq!(element_name("x", &[3], 2), "x[3]");
        assert_eq!(element_name("der(x)", &[3], 1), "der(x[2])");
    }

    #[test]
    fn binary_values_are_hexadecimal_text_both_ways() {
        assert_eq!(to_hex(&[0xff, 0x00, 0xa5]), "ff00a5");
        assert_eq!(to_hex(&[]), "");
        assert_eq!(from_hex("FF00a5"), Some(vec![0xff, 0x00, 0xa5]));
        assert_eq!(from_hex(""), Some(vec![]));
        assert_eq!(from_hex("abc"), None, "an odd number of digits");
        assert_eq!(from_hex("0g"), None, "not a hexadecimal digit");
        assert_eq!(from_hex("+1"), None, "a sign is not a digit");
        assert_eq!(from_hex("é0"), None, "not ASCII");
    }
}
