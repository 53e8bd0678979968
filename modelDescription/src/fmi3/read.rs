//! Reads an FMI 3.0 `modelDescription.xml` into a [`ModelDescription`] (the element tree and
//! error type of the FMI 2.0 reader, [`crate::read`]).
//!
//! Every variable type is read. A `<Dimension valueReference>` is resolved to the `start` of
//! the structural parameter it names (the importer runs FMUs in their default configuration).
//! `structuralParameter` is read as a parameter. Type definitions other than
//! `<EnumerationType>`, terminals, icons and annotations are not held.

use super::*;
use crate::model::Causality;
use crate::read::{
    missing, parse_real, parse_tree, read_default_experiment, read_log_categories,
    read_real_attributes, read_unit, Element, ReadError, ReadErrorKind,
};

/// Parses an FMI 3.0 model description.
pub fn from_xml(xml: &str) -> Result<ModelDescription, ReadError> {
    let root = parse_tree(xml)?;
    if root.name != "fmiModelDescription" {
        return Err(ReadError {
            position: root.pos,
            kind: ReadErrorKind::WrongRoot(root.name),
        });
    }
    let version = root.required("fmiVersion")?;
    if !version.starts_with("3.") {
        return Err(root.invalid("fmiVersion", version, "3.0"));
    }
    let mut md = ModelDescription {
        model_name: root.required("modelName")?.to_string(),
        instantiation_token: root.required("instantiationToken")?.to_string(),
        description: root.string("description"),
        author: root.string("author"),
        version: root.string("version"),
        copyright: root.string("copyright"),
        license: root.string("license"),
        generation_tool: root.string("generationTool"),
        generation_date_and_time: root.string("generationDateAndTime"),
        variable_naming_convention: root.string("variableNamingConvention"),
        ..Default::default()
    };
    if let Some(e) = root.child("ModelExchange") {
        md.model_exchange = Some(ModelExchange {
            model_identifier: e.required("modelIdentifier")?.to_string(),
            needs_completed_integrator_step: e.flag("needsCompletedIntegratorStep")?,
            can_get_and_set_fmu_state: e.flag("canGetAndSetFMUState")?,
            can_serialize_fmu_state: e.flag("canSerializeFMUState")?,
            provides_directional_derivatives: e.flag("providesDirectionalDerivatives")?,
            provides_adjoint_derivatives: e.flag("providesAdjointDerivatives")?,
        });
    }
    if let Some(e) = root.child("CoSimulation") {
        md.co_simulation = Some(CoSimulation {
            model_identifier: e.required("modelIdentifier")?.to_string(),
            can_get_and_set_fmu_state: e.flag("canGetAndSetFMUState")?,
            can_serialize_fmu_state: e.flag("canSerializeFMUState")?,
            provides_directional_derivatives: e.flag("providesDirectionalDerivatives")?,
            provides_adjoint_derivatives: e.flag("providesAdjointDerivatives")?,
            can_handle_variable_communication_step_size: e
                .flag("canHandleVariableCommunicationStepSize")?,
            max_output_derivative_order: e.uint("maxOutputDerivativeOrder")?.unwrap_or(0),
            has_event_mode: e.flag("hasEventMode")?,
        });
    }
    md.scheduled_execution = root.child("ScheduledExecution").is_some();
    if let Some(u) = root.child("UnitDefinitions") {
        md.unit_definitions = u
            .children_named("Unit")
            .map(read_unit)
            .collect::<Result<_, _>>()?;
    }
    if let Some(t) = root.child("TypeDefinitions") {
        for e in t.children_named("EnumerationType") {
            let items = e
                .children_named("Item")
                .map(|i| {
                    Ok(EnumerationItem {
                        name: i.required("name")?.to_string(),
                        value: i.int("value")?.ok_or_else(|| missing(i, "value"))?,
                        description: i.string("description"),
                    })
                })
                .collect::<Result<_, ReadError>>()?;
            md.type_definitions.push(EnumerationType {
                name: e.required("name")?.to_string(),
                description: e.string("description"),
                items,
            });
        }
    }
    md.log_categories = read_log_categories(&root)?;
    md.default_experiment = read_default_experiment(&root)?;
    let mut dimension_refs = Vec::new();
    if let Some(vars) = root.child("ModelVariables") {
        for e in &vars.children {
            let (v, refs) = read_variable(e)?;
            dimension_refs.push(refs);
            md.model_variables.push(v);
        }
    }
    resolve_dimensions(&mut md, &dimension_refs)?;
    if let Some(s) = root.child("ModelStructure") {
        let list = |name: &str| {
            s.children_named(name)
                .map(read_unknown)
                .collect::<Result<Vec<_>, _>>()
        };
        md.model_structure = ModelStructure {
            outputs: list("Output")?,
            continuous_state_derivatives: list("ContinuousStateDerivative")?,
            initial_unknowns: list("InitialUnknown")?,
            event_indicators: list("EventIndicator")?,
        };
    }
    Ok(md)
}

/// Per variable: its `<Dimension>`s, each a fixed size or a structural parameter's vr.
type DimensionRefs = Vec<Result<u64, (u32, u64)>>;

fn read_variable(e: &Element) -> Result<(Variable, DimensionRefs), ReadError> {
    let name = e.required("name")?.to_string();
    let value_reference = e
        .uint("valueReference")?
        .ok_or_else(|| missing(e, "valueReference"))?;
    let float = matches!(e.name.as_str(), "Float64" | "Float32");
    let causality = match e.attr("causality") {
        Some("structuralParameter") => Causality::Parameter,
        _ => e
            .parsed(
                "causality",
                "parameter, structuralParameter, calculatedParameter, input, output, local or independent",
                Causality::from_xml_name,
            )?
            .unwrap_or(Causality::Local),
    };
    // FMI 3.0 §2.4.7.4: the default variability is continuous for Float types only.
    let variability = e
        .parsed(
            "variability",
            "constant, fixed, tunable, discrete or continuous",
            Variability::from_xml_name,
        )?
        .unwrap_or(if float {
            Variability::Continuous
        } else {
            Variability::Discrete
        });
    let initial = e.parsed(
        "initial",
        "exact, approx or calculated",
        Initial::from_xml_name,
    )?;
    let list = |parse: &dyn Fn(&str) -> Option<()>| -> Result<(), ReadError> {
        match e.attr("start") {
            Some(s) if s.split_whitespace().any(|t| parse(t).is_none()) => {
                Err(e.invalid("start", s, &format!("a list of {} values", e.name)))
            }
            _ => Ok(()),
        }
    };
    let tokens = || e.attr("start").unwrap_or("").split_whitespace();
    let starts_of = |child: &'static str| -> Vec<&str> {
        e.children_named(child)
            .filter_map(|c| c.attr("value"))
            .collect()
    };
    let kind = match e.name.as_str() {
        "Float64" | "Float32" => {
            list(&|t| parse_real(t).map(|_| ()))?;
            let start = tokens().filter_map(parse_real).collect();
            let derivative = e.uint("derivative")?;
            if e.name == "Float64" {
                VariableKind::Float64 {
                    attributes: read_real_attributes(e)?,
                    start,
                    derivative,
                }
            } else {
                VariableKind::Float32 { start, derivative }
            }
        }
        "Int32" => {
            list(&|t| t.parse::<i32>().ok().map(|_| ()))?;
            VariableKind::Int32 {
                min: e.int("min")?,
                max: e.int("max")?,
                start: tokens().filter_map(|t| t.parse().ok()).collect(),
            }
        }
        "Boolean" => {
            let parse = |t: &str| match t {
                "true" | "1" => Some(true),
                "false" | "0" => Some(false),
                _ => None,
            };
            list(&|t| parse(t).map(|_| ()))?;
            VariableKind::Boolean {
                start: tokens().filter_map(parse).collect(),
            }
        }
        "String" => VariableKind::String {
            start: starts_of("Start").into_iter().map(str::to_string).collect(),
        },
        "Binary" => {
            let hex = |s: &str| -> Option<Vec<u8>> {
                let s = s.trim();
                let s = s.strip_prefix("0x").unwrap_or(s);
                s.len()
                    .is_multiple_of(2)
                    .then(|| {
                        (0..s.len())
                            .step_by(2)
                            .map(|i| u8::from_str_radix(&s[i..i + 2], 16).ok())
                            .collect::<Option<Vec<u8>>>()
                    })
                    .flatten()
            };
            let mut start = Vec::new();
            for s in starts_of("Start") {
                start.push(hex(s).ok_or_else(|| e.invalid("Start", s, "hexadecimal bytes"))?);
            }
            VariableKind::Binary { start }
        }
        "Enumeration" => {
            list(&|t| t.parse::<i64>().ok().map(|_| ()))?;
            VariableKind::Enumeration {
                declared_type: e.required("declaredType")?.to_string(),
                start: tokens().filter_map(|t| t.parse().ok()).collect(),
            }
        }
        "Clock" => VariableKind::Clock,
        other => match IntType::ALL.into_iter().find(|t| t.name() == other) {
            Some(ty) => {
                let (lo, hi) = ty.range();
                list(&|t| {
                    t.parse::<i128>()
                        .ok()
                        .filter(|v| (lo..=hi).contains(v))
                        .map(|_| ())
                })?;
                VariableKind::Integer {
                    ty,
                    start: tokens().filter_map(|t| t.parse().ok()).collect(),
                }
            }
            None => {
                return Err(ReadError {
                    position: e.pos,
                    kind: ReadErrorKind::MissingElement {
                        element: format!("<{other} name=\"{name}\">"),
                        child: "a variable element (Float64, Int32, Boolean, …)".into(),
                    },
                })
            }
        },
    };
    let mut dims = Vec::new();
    for d in e.children_named("Dimension") {
        let fixed = d.parsed("start", "an xs:unsignedLong", |s| s.parse::<u64>().ok())?;
        match (fixed, d.uint("valueReference")?) {
            (Some(n), _) => dims.push(Ok(n)),
            (None, Some(vr)) => dims.push(Err((vr, d.pos))),
            (None, None) => return Err(missing(d, "start")),
        }
    }
    Ok((
        Variable {
            name,
            value_reference,
            description: e.string("description"),
            causality,
            variability,
            initial,
            kind,
            dimensions: Vec::new(),
            aliases: e
                .children_named("Alias")
                .filter_map(|a| a.attr("name").map(str::to_string))
                .collect(),
        },
        dims,
    ))
}

/// A `<Dimension valueReference>` takes the start of the integer parameter it names.
fn resolve_dimensions(md: &mut ModelDescription, refs: &[DimensionRefs]) -> Result<(), ReadError> {
    let size_of = |vr: u32| -> Option<u64> {
        md.model_variables
            .iter()
            .find(|v| v.value_reference == vr)
            .and_then(|v| match &v.kind {
                VariableKind::Integer { start, .. } => {
                    start.first().and_then(|s| u64::try_from(*s).ok())
                }
                VariableKind::Int32 { start, .. } => {
                    start.first().and_then(|s| u64::try_from(*s).ok())
                }
                _ => None,
            })
    };
    let mut resolved = Vec::with_capacity(refs.len());
    for dims in refs {
        let mut out = Vec::with_capacity(dims.len());
        for d in dims {
            out.push(match d {
                Ok(n) => *n,
                Err((vr, pos)) => size_of(*vr).ok_or_else(|| ReadError {
                    position: *pos,
                    kind: ReadErrorKind::InvalidValue {
                        element: "<Dimension>".into(),
                        attribute: "valueReference".into(),
                        value: vr.to_string(),
                        expected:
                            "the value reference of an integer structural parameter with a start"
                                .into(),
                    },
                })?,
            });
        }
        resolved.push(out);
    }
    for (v, dims) in md.model_variables.iter_mut().zip(resolved) {
        v.dimensions = dims;
    }
    Ok(())
}

fn read_unknown(e: &Element) -> Result<Unknown, ReadError> {
    let value_reference = e
        .uint("valueReference")?
        .ok_or_else(|| missing(e, "valueReference"))?;
    let dependencies = e.parsed(
        "dependencies",
        "a space-separated list of value references",
        |s| {
            s.split_whitespace()
                .map(|t| t.parse::<u32>().ok())
                .collect::<Option<Vec<u32>>>()
        },
    )?;
    // FMI 3.0 adds "independent"; kinds the FMI 2.0 model lacks leave the list unread.
    let dependencies_kind = e.attr("dependenciesKind").and_then(|s| {
        s.split_whitespace()
            .map(DependencyKind::from_xml_name)
            .collect::<Option<Vec<_>>>()
    });
    Ok(Unknown {
        value_reference,
        dependencies,
        dependencies_kind,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_writer_s_output_reads_back() {
        let md = ModelDescription {
            model_name: "M".into(),
            instantiation_token: "{t}".into(),
            model_variables: vec![
                Variable {
                    name: "n".into(),
                    value_reference: 1,
                    description: None,
                    causality: Causality::Parameter,
                    variability: Variability::Fixed,
                    initial: Some(Initial::Exact),
                    kind: VariableKind::Int32 {
                        min: None,
                        max: None,
                        start: vec![3],
                    },
                    dimensions: vec![],
                    aliases: vec![],
                },
                Variable {
                    name: "x".into(),
                    value_reference: 2,
                    description: Some("a & b".into()),
                    causality: Causality::Output,
                    variability: Variability::Continuous,
                    initial: None,
                    kind: VariableKind::Float64 {
                        attributes: RealAttributes::default(),
                        start: vec![],
                        derivative: None,
                    },
                    dimensions: vec![3],
                    aliases: vec![],
                },
            ],
            model_structure: ModelStructure {
                outputs: vec![Unknown {
                    value_reference: 2,
                    dependencies: Some(vec![1]),
                    dependencies_kind: Some(vec![DependencyKind::Dependent]),
                }],
                ..Default::default()
            },
            ..Default::default()
        };
        let back = from_xml(&super::super::write::to_xml(&md)).unwrap();
        assert_eq!(back, md);
    }

    #[test]
    fn dimensions_by_structural_parameter_and_every_type() {
        let xml = r#"<fmiModelDescription fmiVersion="3.0" modelName="S" instantiationToken="t">
          <ModelVariables>
            <UInt64 name="n" valueReference="1" causality="structuralParameter" variability="fixed" start="2"/>
            <Float64 name="u" valueReference="2" causality="input" start="1 2"><Dimension valueReference="1"/></Float64>
            <Int8 name="i" valueReference="3" causality="input" start="-3"/>
            <Binary name="b" valueReference="4" causality="input"><Start value="0aff"/></Binary>
            <String name="s" valueReference="5" causality="parameter" variability="fixed"><Start value="hi"/></String>
          </ModelVariables>
          <ModelStructure/>
        </fmiModelDescription>"#;
        let md = from_xml(xml).unwrap();
        assert_eq!(md.model_variables[1].dimensions, vec![2]);
        assert_eq!(md.model_variables[0].causality, Causality::Parameter);
        assert_eq!(md.model_variables[2].variability, Variability::Discrete);
        assert_eq!(
            md.model_variables[3].kind,
            VariableKind::Binary {
                start: vec![vec![0x0a, 0xff]]
            }
        );
        assert!(from_xml(&xml.replace(r#"start="-3""#, r#"start="300""#)).is_err());
    }
}
