//! The FMI 3.0 model description of a model, from the same declarations as its FMI 2.0 one
//! ([`crate::describe`]): the FMI 2.0 description is made first and re-expressed over the
//! FMI 3.0 variables of [`Layout`] (arrays, `time`, the event indicators), so the two cannot
//! disagree in a unit, a start value or a dependency.

use super::layout::{Holds, Layout, Variable3};
use crate::decl::ModelInfo;
use model_description as md;
use model_description::fmi3 as md3;
use model_description::{Causality, Initial, Variability};

/// The full FMI 3.0 description, instantiation token included.
pub fn model_description(info: &ModelInfo) -> Result<md3::ModelDescription, String> {
    let mut d = interface(info)?;
    d.instantiation_token = crate::describe::token_of(&d);
    Ok(d)
}

/// The instantiation token of `info`'s FMI 3.0 interface.
pub fn instantiation_token(info: &ModelInfo) -> Result<String, String> {
    interface(info).map(|d| crate::describe::token_of(&d))
}

fn interface(info: &ModelInfo) -> Result<md3::ModelDescription, String> {
    let d2 = crate::describe::model_description(info)?;
    let layout = Layout::of(info)?;
    let variables = layout
        .variables
        .iter()
        .map(|v| variable(info, &layout, &d2, v))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(md3::ModelDescription {
        model_name: d2.model_name,
        instantiation_token: String::new(),
        description: d2.description,
        author: d2.author,
        version: d2.version,
        copyright: d2.copyright,
        license: d2.license,
        generation_tool: d2.generation_tool,
        generation_date_and_time: None,
        variable_naming_convention: d2.variable_naming_convention,
        model_exchange: d2.model_exchange.map(|me| md3::ModelExchange {
            model_identifier: me.model_identifier,
            needs_completed_integrator_step: false,
            can_get_and_set_fmu_state: me.can_get_and_set_fmu_state,
            can_serialize_fmu_state: me.can_serialize_fmu_state,
            provides_directional_derivatives: me.provides_directional_derivative,
            provides_adjoint_derivatives: me.provides_directional_derivative,
        }),
        scheduled_execution: false,
        co_simulation: d2.co_simulation.map(|cs| md3::CoSimulation {
            model_identifier: cs.model_identifier,
            can_get_and_set_fmu_state: cs.can_get_and_set_fmu_state,
            can_serialize_fmu_state: cs.can_serialize_fmu_state,
            provides_directional_derivatives: cs.provides_directional_derivative,
            provides_adjoint_derivatives: cs.provides_directional_derivative,
            can_handle_variable_communication_step_size: cs
                .can_handle_variable_communication_step_size,
            max_output_derivative_order: cs.max_output_derivative_order,
            has_event_mode: false,
        }),
        unit_definitions: d2.unit_definitions,
        type_definitions: d2
            .type_definitions
            .into_iter()
            .filter_map(|t| match t.kind {
                md::SimpleTypeKind::Enumeration { items, .. } => Some(md3::EnumerationType {
                    name: t.name,
                    description: t.description,
                    items,
                }),
                _ => None,
            })
            .collect(),
        log_categories: d2
            .log_categories
            .into_iter()
            .map(|mut c| {
                c.description = c.description.as_deref().map(fmi3_text);
                c
            })
            .collect(),
        default_experiment: d2.default_experiment,
        model_variables: variables,
        model_structure: model_structure(&layout, &d2.model_structure)?,
    })
}

fn variable(
    info: &ModelInfo,
    layout: &Layout,
    d2: &md::ModelDescription,
    v: &Variable3,
) -> Result<md3::Variable, String> {
    let rows: &[u32] = match &v.holds {
        Holds::Table(rows) => rows,
        Holds::Time => {
            return Ok(md3::Variable {
                name: v.name.clone(),
                value_reference: v.value_reference,
                description: Some("Simulation time".into()),
                causality: Causality::Independent,
                variability: Variability::Continuous,
                initial: None,
                kind: md3::VariableKind::Float64 {
                    attributes: md::RealAttributes::default(),
                    start: Vec::new(),
                    derivative: None,
                },
                dimensions: Vec::new(),
                aliases: Vec::new(),
            })
        }
        Holds::EventIndicators => {
            return Ok(md3::Variable {
                name: v.name.clone(),
                value_reference: v.value_reference,
                description: Some(
                    "The model's event indicators: a state event where one changes sign (the model's documentation lists them)"
                        .into(),
                ),
                causality: Causality::Local,
                variability: Variability::Continuous,
                initial: Some(Initial::Calculated),
                kind: md3::VariableKind::Float64 {
                    attributes: md::RealAttributes::default(),
                    start: Vec::new(),
                    derivative: None,
                },
                dimensions: vec![info.event_indicators as u64],
                aliases: Vec::new(),
            })
        }
    };
    let first = &d2.model_variables[rows[0] as usize];
    let scalars: Vec<&md::ScalarVariable> = rows
        .iter()
        .map(|r| &d2.model_variables[*r as usize])
        .collect();
    let kind = match &first.kind {
        md::VariableKind::Real {
            attributes,
            derivative,
            ..
        } => md3::VariableKind::Float64 {
            attributes: attributes.clone(),
            start: starts(&scalars, |k| match k {
                md::VariableKind::Real { start, .. } => *start,
                _ => None,
            }),
            derivative: match derivative {
                Some(index) => {
                    let state = d2
                        .variable_by_index(*index)
                        .ok_or_else(|| format!("{}: derivative of a missing variable", v.name))?;
                    let owner = layout
                        .owner_of(info, &state.name)
                        .ok_or_else(|| format!("{}: its state is not a variable", v.name))?;
                    Some(owner.value_reference)
                }
                None => None,
            },
        },
        md::VariableKind::Integer { min, max, .. } => md3::VariableKind::Int32 {
            min: *min,
            max: *max,
            start: starts(&scalars, |k| match k {
                md::VariableKind::Integer { start, .. } => *start,
                _ => None,
            }),
        },
        md::VariableKind::Boolean { .. } => md3::VariableKind::Boolean {
            start: starts(&scalars, |k| match k {
                md::VariableKind::Boolean { start, .. } => *start,
                _ => None,
            }),
        },
        md::VariableKind::String { .. } => md3::VariableKind::String {
            start: starts(&scalars, |k| match k {
                md::VariableKind::String { start, .. } => start.clone(),
                _ => None,
            }),
        },
        md::VariableKind::Enumeration { declared_type, .. } => md3::VariableKind::Enumeration {
            declared_type: declared_type.clone(),
            start: starts(&scalars, |k| match k {
                md::VariableKind::Enumeration { start, .. } => start.map(i64::from),
                _ => None,
            }),
        },
    };
    Ok(md3::Variable {
        name: v.name.clone(),
        value_reference: v.value_reference,
        description: array_description(&scalars).map(|d| fmi3_text(&d)),
        causality: first.causality,
        variability: first.variability,
        initial: first.initial,
        kind,
        dimensions: v.dimension.map(|n| vec![n as u64]).unwrap_or_default(),
        aliases: Vec::new(),
    })
}

/// The elements' description, or, where they differ (the position's r[1] … r[3]), each one
/// after its index: "[1] …; [2] …".
fn array_description(scalars: &[&md::ScalarVariable]) -> Option<String> {
    let first = scalars.first()?.description.clone();
    if scalars.iter().all(|s| s.description == first) {
        return first;
    }
    let parts: Vec<String> = scalars
        .iter()
        .enumerate()
        .map(|(k, s)| format!("[{}] {}", k + 1, s.description.as_deref().unwrap_or("")))
        .collect();
    Some(parts.join("; "))
}

/// A description naming FMI 2.0's functions, in FMI 3.0's words.
fn fmi3_text(text: &str) -> String {
    text.replace("fmi2SetupExperiment", "fmi3EnterInitializationMode")
        .replace("fmi2", "fmi3")
}

/// Every element's start, or none when an element has none.
fn starts<T>(
    scalars: &[&md::ScalarVariable],
    start: impl Fn(&md::VariableKind) -> Option<T>,
) -> Vec<T> {
    scalars
        .iter()
        .map(|s| start(&s.kind))
        .collect::<Option<Vec<T>>>()
        .unwrap_or_default()
}

/// The FMI 2.0 ModelStructure over FMI 3.0's variables: an array is an unknown when its
/// elements are, depending on the union of its elements' Knowns.
fn model_structure(
    layout: &Layout,
    s2: &md::ModelStructure,
) -> Result<md3::ModelStructure, String> {
    let owner_vr = |index: u32| -> Result<u32, String> {
        let row = index as usize - 1;
        let owner = layout
            .owner
            .get(row)
            .and_then(|i| layout.variables.get(*i))
            .ok_or_else(|| format!("ModelStructure index {index} is not a variable"))?;
        Ok(owner.value_reference)
    };
    let convert = |list: &[md::Unknown]| -> Result<Vec<md3::Unknown>, String> {
        let mut out: Vec<md3::Unknown> = Vec::new();
        for u in list {
            let vr = owner_vr(u.index)?;
            let deps = match &u.dependencies {
                Some(d) => Some(
                    d.iter()
                        .map(|i| owner_vr(*i))
                        .collect::<Result<Vec<_>, _>>()?,
                ),
                None => None,
            };
            match out.iter_mut().find(|o| o.value_reference == vr) {
                Some(o) => match (&mut o.dependencies, deps) {
                    (Some(a), Some(b)) => a.extend(b),
                    (a, _) => *a = None,
                },
                None => out.push(md3::Unknown {
                    value_reference: vr,
                    dependencies: deps,
                    dependencies_kind: None,
                }),
            }
        }
        for o in &mut out {
            if let Some(d) = &mut o.dependencies {
                d.sort_unstable();
                d.dedup();
                o.dependencies_kind =
                    (!d.is_empty()).then(|| vec![md::DependencyKind::Dependent; d.len()]);
            }
        }
        Ok(out)
    };
    let mut derivatives = convert(&s2.derivatives)?;
    // The state vector's order: the derivative variables in description order.
    let order: Vec<u32> = layout.derivatives().map(|v| v.value_reference).collect();
    derivatives.sort_by_key(|u| order.iter().position(|vr| *vr == u.value_reference));
    let event_indicators = layout
        .variables
        .iter()
        .filter(|v| v.holds == Holds::EventIndicators)
        .map(|v| md3::Unknown {
            value_reference: v.value_reference,
            dependencies: None,
            dependencies_kind: None,
        })
        .collect();
    Ok(md3::ModelStructure {
        outputs: convert(&s2.outputs)?,
        continuous_state_derivatives: derivatives,
        initial_unknowns: convert(&s2.initial_unknowns)?,
        event_indicators,
    })
}
