//! Writes an FMI 3.0 [`ModelDescription`] as `modelDescription.xml`, in the element order of
//! `fmi3ModelDescription.xsd`: ModelExchange, CoSimulation, UnitDefinitions, TypeDefinitions,
//! LogCategories, DefaultExperiment, ModelVariables, ModelStructure (Output,
//! ContinuousStateDerivative, InitialUnknown, EventIndicator). Absent optional attributes and
//! false capability flags are omitted. The output is deterministic.

use super::*;
use crate::write::{empty, format_real, with_children, write_unit, Attrs, XmlWriter};
use quick_xml::events::{BytesDecl, Event};
use quick_xml::Writer;
use std::io;

/// Serializes `md` as an indented FMI 3.0 model description.
pub fn to_xml(md: &ModelDescription) -> String {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    // Writing into a `Vec<u8>` cannot fail: the io::Result is only part of the writer's API.
    let _infallible = write_document(&mut w, md);
    let mut bytes = w.into_inner();
    bytes.push(b'\n');
    String::from_utf8(bytes).unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned())
}

fn write_document(w: &mut XmlWriter, md: &ModelDescription) -> io::Result<()> {
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let mut a = Attrs::default();
    a.s("fmiVersion", "3.0")
        .s("modelName", &md.model_name)
        .s("instantiationToken", &md.instantiation_token)
        .opt_s("description", &md.description)
        .opt_s("author", &md.author)
        .opt_s("version", &md.version)
        .opt_s("copyright", &md.copyright)
        .opt_s("license", &md.license)
        .opt_s("generationTool", &md.generation_tool)
        .opt_s("generationDateAndTime", &md.generation_date_and_time)
        .opt_s("variableNamingConvention", &md.variable_naming_convention);
    with_children(w, "fmiModelDescription", &a, |w| {
        if let Some(me) = &md.model_exchange {
            let mut a = Attrs::default();
            a.s("modelIdentifier", &me.model_identifier)
                .flag("canGetAndSetFMUState", me.can_get_and_set_fmu_state)
                .flag("canSerializeFMUState", me.can_serialize_fmu_state)
                .flag(
                    "providesDirectionalDerivatives",
                    me.provides_directional_derivatives,
                )
                .flag(
                    "providesAdjointDerivatives",
                    me.provides_adjoint_derivatives,
                )
                .flag(
                    "needsCompletedIntegratorStep",
                    me.needs_completed_integrator_step,
                );
            empty(w, "ModelExchange", &a)?;
        }
        if let Some(cs) = &md.co_simulation {
            let mut a = Attrs::default();
            a.s("modelIdentifier", &cs.model_identifier)
                .flag("canGetAndSetFMUState", cs.can_get_and_set_fmu_state)
                .flag("canSerializeFMUState", cs.can_serialize_fmu_state)
                .flag(
                    "providesDirectionalDerivatives",
                    cs.provides_directional_derivatives,
                )
                .flag(
                    "providesAdjointDerivatives",
                    cs.provides_adjoint_derivatives,
                )
                .flag(
                    "canHandleVariableCommunicationStepSize",
                    cs.can_handle_variable_communication_step_size,
                );
            if cs.max_output_derivative_order > 0 {
                a.opt_int(
                    "maxOutputDerivativeOrder",
                    Some(cs.max_output_derivative_order),
                );
            }
            a.flag("hasEventMode", cs.has_event_mode);
            empty(w, "CoSimulation", &a)?;
        }
        if !md.unit_definitions.is_empty() {
            with_children(w, "UnitDefinitions", &Attrs::default(), |w| {
                md.unit_definitions
                    .iter()
                    .try_for_each(|u| write_unit(w, u))
            })?;
        }
        if !md.type_definitions.is_empty() {
            with_children(w, "TypeDefinitions", &Attrs::default(), |w| {
                md.type_definitions
                    .iter()
                    .try_for_each(|t| write_enumeration_type(w, t))
            })?;
        }
        crate::write::write_log_categories(w, &md.log_categories)?;
        crate::write::write_default_experiment(w, md.default_experiment.as_ref())?;
        with_children(w, "ModelVariables", &Attrs::default(), |w| {
            md.model_variables
                .iter()
                .try_for_each(|v| write_variable(w, v))
        })?;
        write_model_structure(w, &md.model_structure)
    })
}

fn write_enumeration_type(w: &mut XmlWriter, t: &EnumerationType) -> io::Result<()> {
    let mut a = Attrs::default();
    a.s("name", &t.name).opt_s("description", &t.description);
    with_children(w, "EnumerationType", &a, |w| {
        t.items.iter().try_for_each(|item| {
            let mut a = Attrs::default();
            a.s("name", &item.name)
                .opt_int("value", Some(item.value))
                .opt_s("description", &item.description);
            empty(w, "Item", &a)
        })
    })
}

/// A `start` list: the elements separated by blanks.
fn list<T>(values: &[T], format: impl Fn(&T) -> String) -> Option<String> {
    (!values.is_empty()).then(|| values.iter().map(format).collect::<Vec<_>>().join(" "))
}

fn write_variable(w: &mut XmlWriter, v: &Variable) -> io::Result<()> {
    let mut a = Attrs::default();
    a.s("name", &v.name)
        .opt_int("valueReference", Some(v.value_reference))
        .opt_s("description", &v.description)
        .s("causality", v.causality.xml_name())
        .s("variability", v.variability.xml_name());
    if let Some(i) = v.initial {
        a.s("initial", i.xml_name());
    }
    let mut strings: &[String] = &[];
    match &v.kind {
        VariableKind::Float64 {
            attributes,
            start,
            derivative,
        } => {
            crate::write::real_attributes(&mut a, attributes);
            a.opt_s("start", &list(start, |x| format_real(*x)))
                .opt_int("derivative", *derivative);
        }
        VariableKind::Int32 { min, max, start } => {
            a.opt_int("min", *min)
                .opt_int("max", *max)
                .opt_s("start", &list(start, i32::to_string));
        }
        VariableKind::Boolean { start } => {
            a.opt_s("start", &list(start, |b| crate::write::bool_str(*b).into()));
        }
        VariableKind::String { start } => strings = start,
        VariableKind::Enumeration {
            declared_type,
            start,
        } => {
            a.s("declaredType", declared_type)
                .opt_s("start", &list(start, i64::to_string));
        }
        VariableKind::Float32 { start, derivative } => {
            a.opt_s("start", &list(start, |x| format_real(*x)))
                .opt_int("derivative", *derivative);
        }
        VariableKind::Integer { start, .. } => {
            a.opt_s("start", &list(start, i128::to_string));
        }
        VariableKind::Binary { .. } | VariableKind::Clock => {}
    }
    let name = v.kind.type_name();
    if v.dimensions.is_empty() && strings.is_empty() {
        return empty(w, name, &a);
    }
    with_children(w, name, &a, |w| {
        for s in strings {
            let mut a = Attrs::default();
            a.s("value", s);
            empty(w, "Start", &a)?;
        }
        v.dimensions.iter().try_for_each(|n| {
            let mut a = Attrs::default();
            a.opt_int("start", Some(*n));
            empty(w, "Dimension", &a)
        })
    })
}

fn write_model_structure(w: &mut XmlWriter, ms: &ModelStructure) -> io::Result<()> {
    let lists = [
        ("Output", &ms.outputs),
        (
            "ContinuousStateDerivative",
            &ms.continuous_state_derivatives,
        ),
        ("InitialUnknown", &ms.initial_unknowns),
        ("EventIndicator", &ms.event_indicators),
    ];
    if lists.iter().all(|(_, l)| l.is_empty()) {
        return empty(w, "ModelStructure", &Attrs::default());
    }
    with_children(w, "ModelStructure", &Attrs::default(), |w| {
        for (name, list) in lists {
            for u in list {
                let mut a = Attrs::default();
                a.opt_int("valueReference", Some(u.value_reference));
                if let Some(deps) = &u.dependencies {
                    let list: Vec<String> = deps.iter().map(u32::to_string).collect();
                    a.s("dependencies", &list.join(" "));
                }
                if let Some(kinds) = &u.dependencies_kind {
                    let list: Vec<&str> = kinds.iter().map(|k| k.xml_name()).collect();
                    a.s("dependenciesKind", &list.join(" "));
                }
                empty(w, name, &a)?;
            }
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn variable(name: &str, vr: u32, kind: VariableKind, dimensions: Vec<u64>) -> Variable {
        Variable {
            name: name.into(),
            value_reference: vr,
            description: None,
            causality: Causality::Output,
            variability: Variability::Continuous,
            initial: None,
            kind,
            dimensions,
            aliases: Vec::new(),
        }
    }

    #[test]
    fn arrays_strings_and_structure_follow_the_schema() {
        let md = ModelDescription {
            model_name: "M".into(),
            instantiation_token: "{t}".into(),
            model_variables: vec![
                variable(
                    "x",
                    1,
                    VariableKind::Float64 {
                        attributes: RealAttributes::default(),
                        start: vec![0.5, 1e-13],
                        derivative: None,
                    },
                    vec![2],
                ),
                variable(
                    "s",
                    2,
                    VariableKind::String {
                        start: vec!["a&b".into()],
                    },
                    vec![],
                ),
            ],
            model_structure: ModelStructure {
                outputs: vec![Unknown {
                    value_reference: 1,
                    dependencies: Some(vec![]),
                    dependencies_kind: None,
                }],
                ..Default::default()
            },
            ..Default::default()
        };
        let xml = to_xml(&md);
        assert!(xml.contains(r#"fmiVersion="3.0""#), "{xml}");
        assert!(xml.contains(r#"start="0.5 1e-13""#), "{xml}");
        assert!(xml.contains(r#"<Dimension start="2"/>"#), "{xml}");
        assert!(xml.contains(r#"<Start value="a&amp;b"/>"#), "{xml}");
        assert!(
            xml.contains(r#"<Output valueReference="1" dependencies=""/>"#),
            "{xml}"
        );
        assert_eq!(md.number_of_continuous_states(), 0);
        assert_eq!(md.model_variables[0].size(), 2);
    }
}
