//! Writes a [`ModelDescription`] as an FMI 2.0 `modelDescription.xml`.
//!
//! Element order follows the schema `fmi2ModelDescription.xsd` (FMI 2.0 §2.2): ModelExchange,
//! CoSimulation, UnitDefinitions, TypeDefinitions, LogCategories, DefaultExperiment, ModelVariables,
//! ModelStructure (Outputs, Derivatives, InitialUnknowns). List elements without entries and
//! absent optional attributes are omitted; boolean capability flags are written only when true
//! (their schema default is false). The output is deterministic.

use std::io;

use quick_xml::events::{BytesDecl, Event};
use quick_xml::Writer;

use crate::model::*;

pub(crate) type XmlWriter = Writer<Vec<u8>>;

/// Serializes `md` as an indented FMI 2.0 model description, starting with
/// `<?xml version="1.0" encoding="UTF-8"?>`.
pub fn to_xml(md: &ModelDescription) -> String {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    // Writing into a `Vec<u8>` cannot fail: the io::Result is only part of the writer's API.
    let _infallible = write_document(&mut w, md);
    let mut bytes = w.into_inner();
    bytes.push(b'\n');
    // All input is `&str`, so the output is valid UTF-8.
    String::from_utf8(bytes).unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned())
}

/// Formats an `xs:double` so that `str::parse::<f64>` gives back the identical bits.
///
/// Uses Rust's shortest round-trip representation, in exponent notation (`1e-13`,
/// `2.5e20`) for magnitudes below 1e-4 or from 1e15 on; `INF`, `-INF` and `NaN` are the
/// XML Schema spellings of the special values.
pub fn format_real(x: f64) -> String {
    if x.is_nan() {
        "NaN".to_string()
    } else if x.is_infinite() {
        if x > 0.0 { "INF" } else { "-INF" }.to_string()
    } else if x == 0.0 || (1e-4..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

pub(crate) fn bool_str(b: bool) -> &'static str {
    if b {
        "true"
    } else {
        "false"
    }
}

/// Attributes of one element, collected in schema order, then written in one go.
#[derive(Default)]
pub(crate) struct Attrs(Vec<(&'static str, String)>);

impl Attrs {
    pub(crate) fn s(&mut self, key: &'static str, value: &str) -> &mut Self {
        self.0.push((key, value.to_string()));
        self
    }
    pub(crate) fn opt_s(&mut self, key: &'static str, value: &Option<String>) -> &mut Self {
        if let Some(v) = value {
            self.s(key, v);
        }
        self
    }
    pub(crate) fn real(&mut self, key: &'static str, value: f64) -> &mut Self {
        self.0.push((key, format_real(value)));
        self
    }
    pub(crate) fn opt_real(&mut self, key: &'static str, value: Option<f64>) -> &mut Self {
        if let Some(v) = value {
            self.real(key, v);
        }
        self
    }
    pub(crate) fn opt_int<T: ToString>(
        &mut self,
        key: &'static str,
        value: Option<T>,
    ) -> &mut Self {
        if let Some(v) = value {
            self.0.push((key, v.to_string()));
        }
        self
    }
    pub(crate) fn opt_bool(&mut self, key: &'static str, value: Option<bool>) -> &mut Self {
        if let Some(v) = value {
            self.s(key, bool_str(v));
        }
        self
    }
    /// A capability flag: written only when true (schema default false).
    pub(crate) fn flag(&mut self, key: &'static str, value: bool) -> &mut Self {
        if value {
            self.s(key, "true");
        }
        self
    }
}

pub(crate) fn empty(w: &mut XmlWriter, name: &str, attrs: &Attrs) -> io::Result<()> {
    w.create_element(name)
        .with_attributes(attrs.0.iter().map(|(k, v)| (*k, v.as_str())))
        .write_empty()?;
    Ok(())
}

pub(crate) fn with_children<F>(
    w: &mut XmlWriter,
    name: &str,
    attrs: &Attrs,
    children: F,
) -> io::Result<()>
where
    F: FnOnce(&mut XmlWriter) -> io::Result<()>,
{
    w.create_element(name)
        .with_attributes(attrs.0.iter().map(|(k, v)| (*k, v.as_str())))
        .write_inner_content(children)?;
    Ok(())
}

fn write_document(w: &mut XmlWriter, md: &ModelDescription) -> io::Result<()> {
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let mut a = Attrs::default();
    a.s("fmiVersion", &md.fmi_version)
        .s("modelName", &md.model_name)
        .s("guid", &md.guid)
        .opt_s("description", &md.description)
        .opt_s("author", &md.author)
        .opt_s("version", &md.version)
        .opt_s("copyright", &md.copyright)
        .opt_s("license", &md.license)
        .opt_s("generationTool", &md.generation_tool)
        .opt_s("generationDateAndTime", &md.generation_date_and_time)
        .opt_s("variableNamingConvention", &md.variable_naming_convention)
        .opt_int("numberOfEventIndicators", md.number_of_event_indicators);
    with_children(w, "fmiModelDescription", &a, |w| {
        if let Some(me) = &md.model_exchange {
            write_model_exchange(w, me)?;
        }
        if let Some(cs) = &md.co_simulation {
            write_co_simulation(w, cs)?;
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
                    .try_for_each(|t| write_simple_type(w, t))
            })?;
        }
        write_log_categories(w, &md.log_categories)?;
        write_default_experiment(w, md.default_experiment.as_ref())?;
        if !md.model_variables.is_empty() {
            with_children(w, "ModelVariables", &Attrs::default(), |w| {
                md.model_variables
                    .iter()
                    .try_for_each(|v| write_variable(w, v))
            })?;
        }
        write_model_structure(w, &md.model_structure)
    })
}

/// `<LogCategories>` (the same in FMI 2.0 and FMI 3.0), omitted when empty.
pub(crate) fn write_log_categories(
    w: &mut XmlWriter,
    categories: &[LogCategory],
) -> io::Result<()> {
    if categories.is_empty() {
        return Ok(());
    }
    with_children(w, "LogCategories", &Attrs::default(), |w| {
        categories.iter().try_for_each(|c| {
            let mut a = Attrs::default();
            a.s("name", &c.name).opt_s("description", &c.description);
            empty(w, "Category", &a)
        })
    })
}

/// `<DefaultExperiment>` (the same in FMI 2.0 and FMI 3.0), when there is one.
pub(crate) fn write_default_experiment(
    w: &mut XmlWriter,
    experiment: Option<&DefaultExperiment>,
) -> io::Result<()> {
    let Some(de) = experiment else {
        return Ok(());
    };
    let mut a = Attrs::default();
    a.opt_real("startTime", de.start_time)
        .opt_real("stopTime", de.stop_time)
        .opt_real("tolerance", de.tolerance)
        .opt_real("stepSize", de.step_size);
    empty(w, "DefaultExperiment", &a)
}

fn write_model_exchange(w: &mut XmlWriter, me: &ModelExchange) -> io::Result<()> {
    let mut a = Attrs::default();
    a.s("modelIdentifier", &me.model_identifier)
        .flag("needsExecutionTool", me.needs_execution_tool)
        .flag(
            "completedIntegratorStepNotNeeded",
            me.completed_integrator_step_not_needed,
        )
        .flag(
            "canBeInstantiatedOnlyOncePerProcess",
            me.can_be_instantiated_only_once_per_process,
        )
        .flag(
            "canNotUseMemoryManagementFunctions",
            me.can_not_use_memory_management_functions,
        )
        .flag("canGetAndSetFMUstate", me.can_get_and_set_fmu_state)
        .flag("canSerializeFMUstate", me.can_serialize_fmu_state)
        .flag(
            "providesDirectionalDerivative",
            me.provides_directional_derivative,
        );
    empty(w, "ModelExchange", &a)
}

fn write_co_simulation(w: &mut XmlWriter, cs: &CoSimulation) -> io::Result<()> {
    let mut a = Attrs::default();
    a.s("modelIdentifier", &cs.model_identifier)
        .flag("needsExecutionTool", cs.needs_execution_tool)
        .flag(
            "canHandleVariableCommunicationStepSize",
            cs.can_handle_variable_communication_step_size,
        )
        .flag("canInterpolateInputs", cs.can_interpolate_inputs);
    if cs.max_output_derivative_order > 0 {
        a.opt_int(
            "maxOutputDerivativeOrder",
            Some(cs.max_output_derivative_order),
        );
    }
    a.flag("canRunAsynchronuously", cs.can_run_asynchronuously)
        .flag(
            "canBeInstantiatedOnlyOncePerProcess",
            cs.can_be_instantiated_only_once_per_process,
        )
        .flag(
            "canNotUseMemoryManagementFunctions",
            cs.can_not_use_memory_management_functions,
        )
        .flag("canGetAndSetFMUstate", cs.can_get_and_set_fmu_state)
        .flag("canSerializeFMUstate", cs.can_serialize_fmu_state)
        .flag(
            "providesDirectionalDerivative",
            cs.provides_directional_derivative,
        );
    empty(w, "CoSimulation", &a)
}

pub(crate) fn write_unit(w: &mut XmlWriter, u: &Unit) -> io::Result<()> {
    let mut a = Attrs::default();
    a.s("name", &u.name);
    if u.base_unit.is_none() && u.display_units.is_empty() {
        return empty(w, "Unit", &a);
    }
    with_children(w, "Unit", &a, |w| {
        if let Some(b) = &u.base_unit {
            // Attributes equal to their schema default (exponent 0, factor 1, offset 0) are
            // omitted; the reader restores the defaults.
            let mut a = Attrs::default();
            for (key, exp) in [
                ("kg", b.kg),
                ("m", b.m),
                ("s", b.s),
                ("A", b.a),
                ("K", b.k),
                ("mol", b.mol),
                ("cd", b.cd),
                ("rad", b.rad),
            ] {
                if exp != 0 {
                    a.opt_int(key, Some(exp));
                }
            }
            write_factor_offset(&mut a, b.factor, b.offset);
            empty(w, "BaseUnit", &a)?;
        }
        u.display_units.iter().try_for_each(|d| {
            let mut a = Attrs::default();
            a.s("name", &d.name);
            write_factor_offset(&mut a, d.factor, d.offset);
            empty(w, "DisplayUnit", &a)
        })
    })
}

/// `factor`/`offset` omitted when equal to the defaults 1 and 0 (bitwise, so `-0` is kept).
fn write_factor_offset(a: &mut Attrs, factor: f64, offset: f64) {
    if factor.to_bits() != 1.0f64.to_bits() {
        a.real("factor", factor);
    }
    if offset.to_bits() != 0.0f64.to_bits() {
        a.real("offset", offset);
    }
}

pub(crate) fn real_attributes(a: &mut Attrs, r: &RealAttributes) {
    a.opt_s("quantity", &r.quantity)
        .opt_s("unit", &r.unit)
        .opt_s("displayUnit", &r.display_unit)
        .opt_bool("relativeQuantity", r.relative_quantity)
        .opt_real("min", r.min)
        .opt_real("max", r.max)
        .opt_real("nominal", r.nominal)
        .opt_bool("unbounded", r.unbounded);
}

fn write_simple_type(w: &mut XmlWriter, t: &SimpleType) -> io::Result<()> {
    let mut a = Attrs::default();
    a.s("name", &t.name).opt_s("description", &t.description);
    with_children(w, "SimpleType", &a, |w| {
        let mut a = Attrs::default();
        match &t.kind {
            SimpleTypeKind::Real(r) => {
                real_attributes(&mut a, r);
                empty(w, "Real", &a)
            }
            SimpleTypeKind::Integer { quantity, min, max } => {
                a.opt_s("quantity", quantity)
                    .opt_int("min", *min)
                    .opt_int("max", *max);
                empty(w, "Integer", &a)
            }
            SimpleTypeKind::Boolean => empty(w, "Boolean", &a),
            SimpleTypeKind::String => empty(w, "String", &a),
            SimpleTypeKind::Enumeration { quantity, items } => {
                a.opt_s("quantity", quantity);
                if items.is_empty() {
                    return empty(w, "Enumeration", &a);
                }
                with_children(w, "Enumeration", &a, |w| {
                    items.iter().try_for_each(|item| {
                        let mut a = Attrs::default();
                        a.s("name", &item.name)
                            .opt_int("value", Some(item.value))
                            .opt_s("description", &item.description);
                        empty(w, "Item", &a)
                    })
                })
            }
        }
    })
}

fn write_variable(w: &mut XmlWriter, v: &ScalarVariable) -> io::Result<()> {
    let mut a = Attrs::default();
    a.s("name", &v.name)
        .opt_int("valueReference", Some(v.value_reference))
        .opt_s("description", &v.description)
        .s("causality", v.causality.xml_name())
        .s("variability", v.variability.xml_name());
    if let Some(i) = v.initial {
        a.s("initial", i.xml_name());
    }
    a.opt_bool(
        "canHandleMultipleSetPerTimeInstant",
        v.can_handle_multiple_set_per_time_instant,
    );
    with_children(w, "ScalarVariable", &a, |w| {
        let mut a = Attrs::default();
        match &v.kind {
            VariableKind::Real {
                declared_type,
                attributes,
                start,
                derivative,
                reinit,
            } => {
                a.opt_s("declaredType", declared_type);
                real_attributes(&mut a, attributes);
                a.opt_real("start", *start)
                    .opt_int("derivative", *derivative);
                if *reinit {
                    a.s("reinit", "true");
                }
                empty(w, "Real", &a)
            }
            VariableKind::Integer {
                declared_type,
                min,
                max,
                start,
            } => {
                a.opt_s("declaredType", declared_type)
                    .opt_int("min", *min)
                    .opt_int("max", *max)
                    .opt_int("start", *start);
                empty(w, "Integer", &a)
            }
            VariableKind::Boolean {
                declared_type,
                start,
            } => {
                a.opt_s("declaredType", declared_type)
                    .opt_bool("start", *start);
                empty(w, "Boolean", &a)
            }
            VariableKind::String {
                declared_type,
                start,
            } => {
                a.opt_s("declaredType", declared_type).opt_s("start", start);
                empty(w, "String", &a)
            }
            VariableKind::Enumeration {
                declared_type,
                min,
                max,
                start,
            } => {
                a.s("declaredType", declared_type)
                    .opt_int("min", *min)
                    .opt_int("max", *max)
                    .opt_int("start", *start);
                empty(w, "Enumeration", &a)
            }
        }
    })
}

fn write_model_structure(w: &mut XmlWriter, ms: &ModelStructure) -> io::Result<()> {
    // <ModelStructure> is required by the schema even when all its lists are empty.
    if ms.outputs.is_empty() && ms.derivatives.is_empty() && ms.initial_unknowns.is_empty() {
        return empty(w, "ModelStructure", &Attrs::default());
    }
    with_children(w, "ModelStructure", &Attrs::default(), |w| {
        for (name, list) in [
            ("Outputs", &ms.outputs),
            ("Derivatives", &ms.derivatives),
            ("InitialUnknowns", &ms.initial_unknowns),
        ] {
            if !list.is_empty() {
                with_children(w, name, &Attrs::default(), |w| {
                    list.iter().try_for_each(|u| write_unknown(w, u))
                })?;
            }
        }
        Ok(())
    })
}

fn write_unknown(w: &mut XmlWriter, u: &Unknown) -> io::Result<()> {
    let mut a = Attrs::default();
    a.opt_int("index", Some(u.index));
    if let Some(deps) = &u.dependencies {
        let list: Vec<String> = deps.iter().map(u32::to_string).collect();
        a.s("dependencies", &list.join(" "));
    }
    if let Some(kinds) = &u.dependencies_kind {
        let list: Vec<&str> = kinds.iter().map(|k| k.xml_name()).collect();
        a.s("dependenciesKind", &list.join(" "));
    }
    empty(w, "Unknown", &a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reals_round_trip_bit_identically() {
        let values = [
            0.0,
            -0.0,
            1.0,
            -1.5,
            0.1,
            1.0 / 3.0,
            1e-13,
            2.5e-300,
            f64::MIN_POSITIVE,
            5e-324,
            1e15,
            1.7976931348623157e308,
            -123456.789,
            210e5,
            1e-4,
            9.999999999999999e-5,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for x in values {
            let s = format_real(x);
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{x:?} written as {s}");
        }
        assert!(format_real(f64::NAN).parse::<f64>().unwrap().is_nan());
    }

    #[test]
    fn small_and_large_reals_use_exponent_notation() {
        assert_eq!(format_real(1e-13), "1e-13");
        assert_eq!(format_real(2.5e20), "2.5e20");
        assert_eq!(format_real(0.001), "0.001");
        assert_eq!(format_real(2.1e7), "21000000");
        assert_eq!(format_real(-0.0), "-0");
        assert_eq!(format_real(f64::NEG_INFINITY), "-INF");
    }

    #[test]
    fn minimal_description_has_declaration_and_no_empty_lists() {
        let md = ModelDescription {
            fmi_version: "2.0".into(),
            model_name: "M".into(),
            guid: "{g}".into(),
            ..Default::default()
        };
        let xml = to_xml(&md);
        assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription"));
        assert!(xml.contains("<ModelStructure/>"));
        for absent in [
            "UnitDefinitions",
            "TypeDefinitions",
            "LogCategories",
            "ModelVariables",
            "Outputs",
            "CoSimulation",
        ] {
            assert!(!xml.contains(absent), "{absent} in\n{xml}");
        }
        assert!(
            !xml.contains("description="),
            "absent optional attribute written:\n{xml}"
        );
    }

    #[test]
    fn co_simulation_flags_only_when_true() {
        let md = ModelDescription {
            co_simulation: Some(CoSimulation {
                model_identifier: "Plant".into(),
                can_handle_variable_communication_step_size: true,
                ..Default::default()
            }),
            ..Default::default()
        };
        let xml = to_xml(&md);
        assert!(xml.contains(r#"<CoSimulation modelIdentifier="Plant" canHandleVariableCommunicationStepSize="true"/>"#), "{xml}");
        assert!(!xml.contains("false"));
        assert!(!xml.contains("maxOutputDerivativeOrder"));
    }

    #[test]
    fn attribute_values_are_escaped() {
        let md = ModelDescription {
            model_name: "a<b & \"c\"\nd".into(),
            ..Default::default()
        };
        let xml = to_xml(&md);
        assert!(
            xml.contains(r#"modelName="a&lt;b &amp; &quot;c&quot;&#10;d""#),
            "{xml}"
        );
    }

    #[test]
    fn unknown_dependencies_empty_vs_absent() {
        let md = ModelDescription {
            model_structure: ModelStructure {
                outputs: vec![
                    Unknown {
                        index: 1,
                        dependencies: Some(vec![]),
                        dependencies_kind: Some(vec![]),
                    },
                    Unknown {
                        index: 2,
                        dependencies: None,
                        dependencies_kind: None,
                    },
                    Unknown {
                        index: 3,
                        dependencies: Some(vec![1, 2]),
                        dependencies_kind: Some(vec![
                            DependencyKind::Dependent,
                            DependencyKind::Constant,
                        ]),
                    },
                ],
                ..Default::default()
            },
            ..Default::default()
        };
        let xml = to_xml(&md);
        assert!(
            xml.contains(r#"<Unknown index="1" dependencies="" dependenciesKind=""/>"#),
            "{xml}"
        );
        assert!(xml.contains(r#"<Unknown index="2"/>"#), "{xml}");
        assert!(xml.contains(
            r#"<Unknown index="3" dependencies="1 2" dependenciesKind="dependent constant"/>"#
        ));
    }
}
