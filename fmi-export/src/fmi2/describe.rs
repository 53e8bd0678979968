//! The model description of an FMU, generated from its [`ModelInfo`]: variables, the units
//! they use, the enumeration types, ModelStructure and the GUID (a hash of all of it).

use crate::bytes::fnv1a64;
use crate::decl::{Kind, ModelInfo, Variable};
use crate::logger::CATEGORIES;
use crate::units;
use model_description as md;
use model_description::{Causality, Initial};

/// The full model description, GUID included.
pub fn model_description(info: &ModelInfo) -> Result<md::ModelDescription, String> {
    let mut d = interface(info)?;
    d.guid = guid_of(&d);
    Ok(d)
}

/// The GUID of `info`'s interface: it changes whenever anything in the description does.
pub fn guid(info: &ModelInfo) -> Result<String, String> {
    interface(info).map(|d| guid_of(&d))
}

fn guid_of(d: &md::ModelDescription) -> String {
    let mut d = d.clone();
    d.guid.clear();
    d.generation_date_and_time = None;
    token_of(&d)
}

/// A GUID-formatted hash of a description's every field (FMI 2.0's GUID, FMI 3.0's
/// instantiation token): it changes whenever anything in the description does.
pub fn token_of(d: &impl std::fmt::Debug) -> String {
    let text = format!("{d:?}");
    let a = fnv1a64(text.as_bytes(), 0);
    let b = fnv1a64(text.as_bytes(), 0x9e37_79b9_7f4a_7c15);
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

/// Everything but the GUID.
fn interface(info: &ModelInfo) -> Result<md::ModelDescription, String> {
    let variables = info
        .variables
        .iter()
        .enumerate()
        .map(|(vr, v)| scalar_variable(vr as u32, v, info.variables))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(md::ModelDescription {
        fmi_version: "2.0".into(),
        model_name: info.model_name.into(),
        guid: String::new(),
        description: Some(info.description.into()),
        author: Some("servo-fmus contributors".into()),
        version: Some(info.version.into()),
        license: Some("MIT OR Apache-2.0".into()),
        generation_tool: Some(format!("servo-fmus {}", env!("CARGO_PKG_VERSION"))),
        variable_naming_convention: Some(
            if info.structured_names {
                "structured"
            } else {
                "flat"
            }
            .into(),
        ),
        number_of_event_indicators: Some(info.event_indicators as u32),
        model_exchange: info.model_exchange.then(|| md::ModelExchange {
            model_identifier: info.model_identifier.into(),
            completed_integrator_step_not_needed: true,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: info.directional_derivatives,
            ..Default::default()
        }),
        co_simulation: Some(md::CoSimulation {
            model_identifier: info.model_identifier.into(),
            can_handle_variable_communication_step_size: true,
            can_interpolate_inputs: info.can_interpolate_inputs,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: info.directional_derivatives,
            max_output_derivative_order: u32::from(
                info.directional_derivatives && info.output_derivatives,
            ),
            ..Default::default()
        }),
        unit_definitions: unit_definitions(info.variables)?,
        type_definitions: type_definitions(info),
        log_categories: CATEGORIES
            .iter()
            .chain(info.log_categories)
            .map(|(n, d)| md::LogCategory {
                name: (*n).into(),
                description: Some((*d).into()),
            })
            .collect(),
        default_experiment: Some(md::DefaultExperiment {
            start_time: Some(info.default_experiment.start_time),
            stop_time: Some(info.default_experiment.stop_time),
            tolerance: info.default_experiment.tolerance,
            step_size: Some(info.default_experiment.step_size),
        }),
        model_variables: variables,
        model_structure: model_structure(info.variables)?,
        ..Default::default()
    })
}

fn opt(s: &'static str) -> Option<String> {
    (!s.is_empty()).then(|| s.to_owned())
}

fn scalar_variable(
    vr: u32,
    v: &Variable,
    variables: &[Variable],
) -> Result<md::ScalarVariable, String> {
    let derivative = match v.derivative_of {
        Some(state) => Some(
            variables
                .iter()
                .position(|s| s.name == state)
                .map(|i| i as u32 + 1)
                .ok_or_else(|| {
                    format!("{} is the derivative of unknown variable {state}", v.name)
                })?,
        ),
        None => None,
    };
    let kind = match v.kind {
        Kind::Real {
            start,
            unit,
            display_unit,
            min,
            max,
            nominal,
        } => md::VariableKind::Real {
            declared_type: None,
            attributes: md::RealAttributes {
                unit: unit.map(Into::into),
                display_unit: display_unit.map(Into::into),
                min,
                max,
                nominal,
                ..Default::default()
            },
            start,
            derivative,
            reinit: false,
        },
        Kind::Integer { start, min, max } => md::VariableKind::Integer {
            declared_type: None,
            min,
            max,
            start,
        },
        Kind::Boolean { start } => md::VariableKind::Boolean {
            declared_type: None,
            start,
        },
        Kind::String { start } => md::VariableKind::String {
            declared_type: None,
            start: start.map(Into::into),
        },
        Kind::Enumeration {
            declared_type,
            start,
        } => md::VariableKind::Enumeration {
            declared_type: declared_type.into(),
            min: None,
            max: None,
            start,
        },
    };
    Ok(md::ScalarVariable {
        name: v.name.into(),
        value_reference: vr,
        description: opt(v.description),
        causality: v.causality,
        variability: v.variability,
        initial: v.initial,
        can_handle_multiple_set_per_time_instant: None,
        kind,
    })
}

/// The units (with their display units) that the variables use, in catalogue order.
fn unit_definitions(variables: &[Variable]) -> Result<Vec<md::Unit>, String> {
    let mut used: Vec<&'static str> = Vec::new();
    for v in variables {
        if let Kind::Real {
            unit: Some(unit),
            display_unit,
            ..
        } = v.kind
        {
            let decl = units::find(unit)
                .ok_or_else(|| format!("{}: unit {unit} is not in the catalogue", v.name))?;
            if let Some(du) = display_unit {
                if !decl.display.iter().any(|d| d.0 == du) {
                    return Err(format!(
                        "{}: display unit {du} is not a display unit of {unit}",
                        v.name
                    ));
                }
            }
            if !used.contains(&unit) {
                used.push(unit);
            }
        }
    }
    Ok(units::UNITS
        .iter()
        .filter(|u| used.contains(&u.name))
        .map(|u| md::Unit {
            name: u.name.into(),
            base_unit: u.exponents.map(|e| md::BaseUnit {
                kg: e[0],
                m: e[1],
                s: e[2],
                a: e[3],
                k: e[4],
                mol: e[5],
                cd: e[6],
                rad: e[7],
                factor: 1.0,
                offset: 0.0,
            }),
            display_units: u
                .display
                .iter()
                .map(|(name, factor, offset)| md::DisplayUnit {
                    name: (*name).into(),
                    factor: *factor,
                    offset: *offset,
                })
                .collect(),
        })
        .collect())
}

fn type_definitions(info: &ModelInfo) -> Vec<md::SimpleType> {
    info.enumerations
        .iter()
        .map(|e| md::SimpleType {
            name: e.name.into(),
            description: opt(e.description),
            kind: md::SimpleTypeKind::Enumeration {
                quantity: None,
                items: e
                    .items
                    .iter()
                    .enumerate()
                    .map(|(i, (name, d))| md::EnumerationItem {
                        name: (*name).into(),
                        value: i as i32 + 1,
                        description: opt(d),
                    })
                    .collect(),
            },
        })
        .collect()
}

/// Outputs and state derivatives with their direct dependencies; InitialUnknowns: outputs,
/// continuous states, state derivatives and calculated parameters whose initial is approx or
/// calculated (FMI 2.0 §2.2.8).
///
/// An output's or derivative's declared dependencies (`depends_on`) are its Knowns in
/// continuous-time and event mode: inputs and, for Model Exchange, continuous states (a
/// co-simulation importer reads the inputs among them). At initialisation the Knowns are the
/// inputs and the parameters (initial exact): an initial unknown with declared dependencies
/// depends on exactly its declared inputs and the parameters; a calculated parameter on the
/// parameters alone. So an importer sees no algebraic loop through an input that
/// initialisation does not read. Without a declaration the dependencies stay unlisted (on
/// every Known).
fn model_structure(variables: &[Variable]) -> Result<md::ModelStructure, String> {
    let index_of = |name: &str| {
        variables
            .iter()
            .position(|v| v.name == name)
            .map(|i| i as u32 + 1)
    };
    let knowns_of = |v: &Variable| -> Result<Option<Vec<u32>>, String> {
        v.depends_on
            .map(|names| {
                let mut d = names
                    .iter()
                    .map(|n| {
                        index_of(n)
                            .ok_or_else(|| format!("{}: depends on unknown variable {n}", v.name))
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                d.sort_unstable();
                d.dedup();
                Ok(d)
            })
            .transpose()
    };
    let is_input = |index: &u32| variables[*index as usize - 1].causality == Causality::Input;
    let parameters: Vec<u32> = variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Parameter)
        .map(|(i, _)| i as u32 + 1)
        .collect();
    let dependent =
        |d: &Vec<u32>| (!d.is_empty()).then(|| vec![md::DependencyKind::Dependent; d.len()]);
    let unknown = |index: u32, dependencies: Option<Vec<u32>>| md::Unknown {
        index,
        dependencies_kind: dependencies.as_ref().and_then(dependent),
        dependencies,
    };
    let mut outputs = Vec::new();
    let mut derivatives = Vec::new();
    let mut initial_unknowns = Vec::new();
    for (i, v) in variables.iter().enumerate() {
        let index = i as u32 + 1;
        let knowns = knowns_of(v)?;
        let derivative = v.derivative_of.is_some();
        if v.causality == Causality::Output {
            outputs.push(unknown(index, knowns.clone()));
        }
        if derivative {
            derivatives.push(unknown(index, knowns.clone()));
        }
        let calculated = matches!(v.initial, Some(Initial::Approx | Initial::Calculated));
        let state = variables.iter().any(|d| d.derivative_of == Some(v.name));
        let at_init = if v.causality == Causality::Output || derivative {
            knowns.map(|d| {
                let mut d: Vec<u32> = d.into_iter().filter(is_input).collect();
                d.extend(&parameters);
                d.sort_unstable();
                d
            })
        } else if v.causality == Causality::CalculatedParameter || state {
            // A calculated parameter, or a continuous state that is not an output: computed
            // at initialisation from the parameters.
            Some(parameters.clone())
        } else {
            continue;
        };
        if calculated {
            initial_unknowns.push(unknown(index, at_init));
        }
    }
    Ok(md::ModelStructure {
        outputs,
        derivatives,
        initial_unknowns,
    })
}
