//! Reads an FMI 2.0 `modelDescription.xml` into a [`ModelDescription`].
//!
//! The document is first parsed into a small element tree (checking well-formedness), which is
//! then mapped onto the data model. Elements the model does not hold (`SourceFiles`, `Annotations`, `VendorAnnotations`, ...) and unknown attributes are ignored.
//! Missing required attributes (per `fmi2ModelDescription.xsd`), unparseable values and
//! unknown enumeration values (causality, variability, initial, dependenciesKind) are errors.

use std::fmt;

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

use crate::model::*;

/// Why a model description could not be read. `position` is the byte offset in the input of
/// the element concerned (or where the XML parser stopped).
#[derive(Clone, Debug, PartialEq)]
pub struct ReadError {
    pub position: u64,
    pub kind: ReadErrorKind,
}

/// The kinds of [`ReadError`]. `element` names the element, with the `name` attribute where
/// it has one, e.g. `ScalarVariable "x"`.
#[derive(Clone, Debug, PartialEq)]
pub enum ReadErrorKind {
    /// The input is not well-formed XML.
    Xml(String),
    /// The root element is not `<fmiModelDescription>`.
    WrongRoot(String),
    /// A required attribute is absent.
    MissingAttribute { element: String, attribute: String },
    /// An attribute value cannot be parsed as its schema type.
    InvalidValue {
        element: String,
        attribute: String,
        value: String,
        expected: String,
    },
    /// A required child element is absent.
    MissingElement { element: String, child: String },
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "modelDescription.xml, byte {}: ", self.position)?;
        match &self.kind {
            ReadErrorKind::Xml(msg) => write!(f, "not well-formed XML: {msg}"),
            ReadErrorKind::WrongRoot(name) => {
                write!(
                    f,
                    "root element is <{name}>, expected <fmiModelDescription>"
                )
            }
            ReadErrorKind::MissingAttribute { element, attribute } => {
                write!(f, "{element} lacks the required attribute \"{attribute}\"")
            }
            ReadErrorKind::InvalidValue {
                element,
                attribute,
                value,
                expected,
            } => write!(
                f,
                "{element}: attribute {attribute}=\"{value}\" is invalid (expected {expected})"
            ),
            ReadErrorKind::MissingElement { element, child } => {
                write!(f, "{element} lacks the required child element <{child}>")
            }
        }
    }
}

impl std::error::Error for ReadError {}

/// The `fmiVersion` of the root element of `xml`, read without parsing the document (to pick
/// the FMI 2.0 or the FMI 3.0 reader).
pub fn declared_version(xml: &str) -> Option<&str> {
    let root = xml.find("<fmiModelDescription")?;
    let head = &xml[root..];
    let head = &head[..head.find('>').unwrap_or(head.len())];
    let rest = head
        .split("fmiVersion")
        .nth(1)?
        .trim_start()
        .strip_prefix('=')?;
    let rest = rest.trim_start();
    let quote = rest.chars().next().filter(|c| *c == '"' || *c == '\'')?;
    let value = &rest[1..];
    Some(&value[..value.find(quote)?])
}

/// Parses an FMI 2.0 model description.
pub fn from_xml(xml: &str) -> Result<ModelDescription, ReadError> {
    let root = parse_tree(xml)?;
    if root.name != "fmiModelDescription" {
        return Err(ReadError {
            position: root.pos,
            kind: ReadErrorKind::WrongRoot(root.name),
        });
    }
    read_model_description(&root)
}

// ---------------------------------------------------------------------------------------------
// Element tree
// ---------------------------------------------------------------------------------------------

pub(crate) struct Element {
    pub(crate) name: String,
    pub(crate) attrs: Vec<(String, String)>,
    pub(crate) children: Vec<Element>,
    pub(crate) pos: u64,
}

fn xml_error(position: u64, msg: impl fmt::Display) -> ReadError {
    ReadError {
        position,
        kind: ReadErrorKind::Xml(msg.to_string()),
    }
}

fn element_from(start: &BytesStart, pos: u64, version: XmlVersion) -> Result<Element, ReadError> {
    let mut attrs = Vec::new();
    for attr in start.attributes() {
        let attr = attr.map_err(|e| xml_error(pos, e))?;
        let value = attr
            .normalized_value(version)
            .map_err(|e| xml_error(pos, e))?;
        attrs.push((attr.key.as_ref().to_string(), value.into_owned()));
    }
    Ok(Element {
        name: start.name().as_ref().to_string(),
        attrs,
        children: Vec::new(),
        pos,
    })
}

pub(crate) fn parse_tree(xml: &str) -> Result<Element, ReadError> {
    let mut reader = Reader::from_str(xml);
    reader.config_mut().check_end_names = true;
    let mut version = XmlVersion::Implicit1_0;
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    loop {
        let pos = reader.buffer_position();
        let event = reader
            .read_event()
            .map_err(|e| xml_error(reader.error_position(), e))?;
        let element = match event {
            Event::Decl(d) => {
                version = d.xml_version().map_err(|e| xml_error(pos, e))?;
                continue;
            }
            Event::Start(s) => {
                let e = element_from(&s, pos, version)?;
                if stack.is_empty() && root.is_some() {
                    return Err(xml_error(pos, "more than one root element"));
                }
                stack.push(e);
                continue;
            }
            Event::Empty(s) => element_from(&s, pos, version)?,
            Event::End(_) => match stack.pop() {
                Some(e) => e,
                None => return Err(xml_error(pos, "closing tag without opening tag")),
            },
            Event::Text(t) => {
                let outside = stack.is_empty();
                if outside && !t.xml_content(version).trim().is_empty() {
                    return Err(xml_error(pos, "text outside the root element"));
                }
                continue;
            }
            Event::GeneralRef(_) | Event::CData(_) if stack.is_empty() => {
                return Err(xml_error(pos, "content outside the root element"));
            }
            Event::Eof => break,
            _ => continue,
        };
        match stack.last_mut() {
            Some(parent) => parent.children.push(element),
            None if root.is_none() => root = Some(element),
            None => return Err(xml_error(pos, "more than one root element")),
        }
    }
    if let Some(open) = stack.last() {
        return Err(xml_error(
            open.pos,
            format!("element <{}> is not closed", open.name),
        ));
    }
    root.ok_or_else(|| xml_error(0, "no root element"))
}

impl Element {
    /// `ScalarVariable "x"` or `<Unit>` style label for messages.
    pub(crate) fn label(&self) -> String {
        match self.attr("name") {
            Some(n) => format!("<{} name=\"{n}\">", self.name),
            None => format!("<{}>", self.name),
        }
    }

    pub(crate) fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    pub(crate) fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }

    pub(crate) fn children_named<'a>(
        &'a self,
        name: &'a str,
    ) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }

    pub(crate) fn required(&self, key: &str) -> Result<&str, ReadError> {
        self.attr(key).ok_or_else(|| ReadError {
            position: self.pos,
            kind: ReadErrorKind::MissingAttribute {
                element: self.label(),
                attribute: key.to_string(),
            },
        })
    }

    pub(crate) fn invalid(&self, key: &str, value: &str, expected: &str) -> ReadError {
        ReadError {
            position: self.pos,
            kind: ReadErrorKind::InvalidValue {
                element: self.label(),
                attribute: key.to_string(),
                value: value.to_string(),
                expected: expected.to_string(),
            },
        }
    }

    pub(crate) fn string(&self, key: &str) -> Option<String> {
        self.attr(key).map(str::to_string)
    }

    /// Parses an optional attribute with `parse`; `expected` describes the schema type.
    pub(crate) fn parsed<T>(
        &self,
        key: &str,
        expected: &str,
        parse: impl Fn(&str) -> Option<T>,
    ) -> Result<Option<T>, ReadError> {
        match self.attr(key) {
            None => Ok(None),
            Some(v) => parse(v.trim())
                .map(Some)
                .ok_or_else(|| self.invalid(key, v, expected)),
        }
    }

    pub(crate) fn real(&self, key: &str) -> Result<Option<f64>, ReadError> {
        self.parsed(key, "an xs:double", parse_real)
    }

    pub(crate) fn int(&self, key: &str) -> Result<Option<i32>, ReadError> {
        self.parsed(key, "an xs:int", |s| s.parse().ok())
    }

    pub(crate) fn uint(&self, key: &str) -> Result<Option<u32>, ReadError> {
        self.parsed(key, "an xs:unsignedInt", |s| s.parse().ok())
    }

    pub(crate) fn boolean(&self, key: &str) -> Result<Option<bool>, ReadError> {
        self.parsed(key, "true, false, 1 or 0", |s| match s {
            "true" | "1" => Some(true),
            "false" | "0" => Some(false),
            _ => None,
        })
    }

    pub(crate) fn flag(&self, key: &str) -> Result<bool, ReadError> {
        Ok(self.boolean(key)?.unwrap_or(false))
    }
}

/// `xs:double`: decimal or exponent notation, `INF`, `-INF`, `NaN`.
pub(crate) fn parse_real(s: &str) -> Option<f64> {
    match s {
        "INF" | "+INF" => Some(f64::INFINITY),
        "-INF" => Some(f64::NEG_INFINITY),
        "NaN" => Some(f64::NAN),
        // Rust also accepts "inf"/"infinity"/"nan" spellings, which xs:double does not.
        _ if s
            .bytes()
            .any(|b| b.is_ascii_alphabetic() && !matches!(b, b'e' | b'E')) =>
        {
            None
        }
        _ => s.parse().ok(),
    }
}

// ---------------------------------------------------------------------------------------------
// Mapping onto the model
// ---------------------------------------------------------------------------------------------

fn read_model_description(root: &Element) -> Result<ModelDescription, ReadError> {
    let mut md = ModelDescription {
        fmi_version: root.required("fmiVersion")?.to_string(),
        model_name: root.required("modelName")?.to_string(),
        guid: root.required("guid")?.to_string(),
        description: root.string("description"),
        author: root.string("author"),
        version: root.string("version"),
        copyright: root.string("copyright"),
        license: root.string("license"),
        generation_tool: root.string("generationTool"),
        generation_date_and_time: root.string("generationDateAndTime"),
        variable_naming_convention: root.string("variableNamingConvention"),
        number_of_event_indicators: root.uint("numberOfEventIndicators")?,
        ..Default::default()
    };
    if let Some(me) = root.child("ModelExchange") {
        md.model_exchange = Some(read_model_exchange(me)?);
    }
    if let Some(cs) = root.child("CoSimulation") {
        md.co_simulation = Some(read_co_simulation(cs)?);
    }
    if let Some(units) = root.child("UnitDefinitions") {
        md.unit_definitions = units
            .children_named("Unit")
            .map(read_unit)
            .collect::<Result<_, _>>()?;
    }
    if let Some(types) = root.child("TypeDefinitions") {
        md.type_definitions = types
            .children_named("SimpleType")
            .map(read_simple_type)
            .collect::<Result<_, _>>()?;
    }
    md.log_categories = read_log_categories(root)?;
    md.default_experiment = read_default_experiment(root)?;
    // ModelVariables and ModelStructure are required by the schema, but their absence is read
    // as empty (the writer omits an empty ModelVariables); `validate` judges the content.
    if let Some(vars) = root.child("ModelVariables") {
        md.model_variables = vars
            .children_named("ScalarVariable")
            .map(read_variable)
            .collect::<Result<_, _>>()?;
    }
    if let Some(ms) = root.child("ModelStructure") {
        let list = |name: &str| -> Result<Vec<Unknown>, ReadError> {
            match ms.child(name) {
                Some(l) => l.children_named("Unknown").map(read_unknown).collect(),
                None => Ok(Vec::new()),
            }
        };
        md.model_structure = ModelStructure {
            outputs: list("Outputs")?,
            derivatives: list("Derivatives")?,
            initial_unknowns: list("InitialUnknowns")?,
        };
    }
    Ok(md)
}

/// `<LogCategories>` (the same in FMI 2.0 and FMI 3.0).
pub(crate) fn read_log_categories(root: &Element) -> Result<Vec<LogCategory>, ReadError> {
    let Some(cats) = root.child("LogCategories") else {
        return Ok(Vec::new());
    };
    cats.children_named("Category")
        .map(|c| {
            Ok(LogCategory {
                name: c.required("name")?.to_string(),
                description: c.string("description"),
            })
        })
        .collect()
}

/// `<DefaultExperiment>` (the same in FMI 2.0 and FMI 3.0).
pub(crate) fn read_default_experiment(
    root: &Element,
) -> Result<Option<DefaultExperiment>, ReadError> {
    root.child("DefaultExperiment")
        .map(|de| {
            Ok(DefaultExperiment {
                start_time: de.real("startTime")?,
                stop_time: de.real("stopTime")?,
                tolerance: de.real("tolerance")?,
                step_size: de.real("stepSize")?,
            })
        })
        .transpose()
}

fn read_model_exchange(e: &Element) -> Result<ModelExchange, ReadError> {
    Ok(ModelExchange {
        model_identifier: e.required("modelIdentifier")?.to_string(),
        needs_execution_tool: e.flag("needsExecutionTool")?,
        completed_integrator_step_not_needed: e.flag("completedIntegratorStepNotNeeded")?,
        can_be_instantiated_only_once_per_process: e.flag("canBeInstantiatedOnlyOncePerProcess")?,
        can_not_use_memory_management_functions: e.flag("canNotUseMemoryManagementFunctions")?,
        can_get_and_set_fmu_state: e.flag("canGetAndSetFMUstate")?,
        can_serialize_fmu_state: e.flag("canSerializeFMUstate")?,
        provides_directional_derivative: e.flag("providesDirectionalDerivative")?,
    })
}

fn read_co_simulation(e: &Element) -> Result<CoSimulation, ReadError> {
    Ok(CoSimulation {
        model_identifier: e.required("modelIdentifier")?.to_string(),
        needs_execution_tool: e.flag("needsExecutionTool")?,
        can_handle_variable_communication_step_size: e
            .flag("canHandleVariableCommunicationStepSize")?,
        can_interpolate_inputs: e.flag("canInterpolateInputs")?,
        max_output_derivative_order: e.uint("maxOutputDerivativeOrder")?.unwrap_or(0),
        can_run_asynchronuously: e.flag("canRunAsynchronuously")?,
        can_be_instantiated_only_once_per_process: e.flag("canBeInstantiatedOnlyOncePerProcess")?,
        can_not_use_memory_management_functions: e.flag("canNotUseMemoryManagementFunctions")?,
        can_get_and_set_fmu_state: e.flag("canGetAndSetFMUstate")?,
        can_serialize_fmu_state: e.flag("canSerializeFMUstate")?,
        provides_directional_derivative: e.flag("providesDirectionalDerivative")?,
    })
}

pub(crate) fn read_unit(e: &Element) -> Result<Unit, ReadError> {
    let base_unit = match e.child("BaseUnit") {
        None => None,
        Some(b) => {
            let exp = |k: &str| Ok::<i32, ReadError>(b.int(k)?.unwrap_or(0));
            Some(BaseUnit {
                kg: exp("kg")?,
                m: exp("m")?,
                s: exp("s")?,
                a: exp("A")?,
                k: exp("K")?,
                mol: exp("mol")?,
                cd: exp("cd")?,
                rad: exp("rad")?,
                factor: b.real("factor")?.unwrap_or(1.0),
                offset: b.real("offset")?.unwrap_or(0.0),
            })
        }
    };
    let display_units = e
        .children_named("DisplayUnit")
        .map(|d| {
            Ok(DisplayUnit {
                name: d.required("name")?.to_string(),
                factor: d.real("factor")?.unwrap_or(1.0),
                offset: d.real("offset")?.unwrap_or(0.0),
            })
        })
        .collect::<Result<_, ReadError>>()?;
    Ok(Unit {
        name: e.required("name")?.to_string(),
        base_unit,
        display_units,
    })
}

pub(crate) fn read_real_attributes(e: &Element) -> Result<RealAttributes, ReadError> {
    Ok(RealAttributes {
        quantity: e.string("quantity"),
        unit: e.string("unit"),
        display_unit: e.string("displayUnit"),
        relative_quantity: e.boolean("relativeQuantity")?,
        min: e.real("min")?,
        max: e.real("max")?,
        nominal: e.real("nominal")?,
        unbounded: e.boolean("unbounded")?,
    })
}

const TYPE_ELEMENTS: [&str; 5] = ["Real", "Integer", "Boolean", "String", "Enumeration"];

/// The one type child (`Real`, `Integer`, ...) of a SimpleType or ScalarVariable.
fn type_child(e: &Element) -> Result<&Element, ReadError> {
    e.children
        .iter()
        .find(|c| TYPE_ELEMENTS.contains(&c.name.as_str()))
        .ok_or_else(|| ReadError {
            position: e.pos,
            kind: ReadErrorKind::MissingElement {
                element: e.label(),
                child: "Real, Integer, Boolean, String or Enumeration".to_string(),
            },
        })
}

fn read_simple_type(e: &Element) -> Result<SimpleType, ReadError> {
    let name = e.required("name")?.to_string();
    let t = type_child(e)?;
    let kind = match t.name.as_str() {
        "Real" => SimpleTypeKind::Real(read_real_attributes(t)?),
        "Integer" => SimpleTypeKind::Integer {
            quantity: t.string("quantity"),
            min: t.int("min")?,
            max: t.int("max")?,
        },
        "Boolean" => SimpleTypeKind::Boolean,
        "String" => SimpleTypeKind::String,
        _ => SimpleTypeKind::Enumeration {
            quantity: t.string("quantity"),
            items: t
                .children_named("Item")
                .map(|i| {
                    Ok(EnumerationItem {
                        name: i.required("name")?.to_string(),
                        value: match i.int("value")? {
                            Some(v) => v,
                            None => return Err(missing(i, "value")),
                        },
                        description: i.string("description"),
                    })
                })
                .collect::<Result<_, ReadError>>()?,
        },
    };
    Ok(SimpleType {
        name,
        description: e.string("description"),
        kind,
    })
}

fn read_variable(e: &Element) -> Result<ScalarVariable, ReadError> {
    let name = e.required("name")?.to_string();
    let value_reference = match e.uint("valueReference")? {
        Some(vr) => vr,
        None => return Err(missing(e, "valueReference")),
    };
    // Schema defaults: causality "local", variability "continuous".
    let causality = e
        .parsed(
            "causality",
            "parameter, calculatedParameter, input, output, local or independent",
            Causality::from_xml_name,
        )?
        .unwrap_or(Causality::Local);
    let variability = e
        .parsed(
            "variability",
            "constant, fixed, tunable, discrete or continuous",
            Variability::from_xml_name,
        )?
        .unwrap_or(Variability::Continuous);
    let initial = e.parsed(
        "initial",
        "exact, approx or calculated",
        Initial::from_xml_name,
    )?;
    let t = type_child(e)?;
    let declared_type = t.string("declaredType");
    let kind = match t.name.as_str() {
        "Real" => VariableKind::Real {
            declared_type,
            attributes: read_real_attributes(t)?,
            start: t.real("start")?,
            derivative: t.uint("derivative")?,
            reinit: t.flag("reinit")?,
        },
        "Integer" => VariableKind::Integer {
            declared_type,
            min: t.int("min")?,
            max: t.int("max")?,
            start: t.int("start")?,
        },
        "Boolean" => VariableKind::Boolean {
            declared_type,
            start: t.boolean("start")?,
        },
        "String" => VariableKind::String {
            declared_type,
            start: t.string("start"),
        },
        _ => VariableKind::Enumeration {
            declared_type: match declared_type {
                Some(d) => d,
                None => return Err(missing(t, "declaredType").in_variable(&name)),
            },
            min: t.int("min")?,
            max: t.int("max")?,
            start: t.int("start")?,
        },
    };
    Ok(ScalarVariable {
        name,
        value_reference,
        description: e.string("description"),
        causality,
        variability,
        initial,
        can_handle_multiple_set_per_time_instant: e
            .boolean("canHandleMultipleSetPerTimeInstant")?,
        kind,
    })
}

pub(crate) fn missing(e: &Element, key: &str) -> ReadError {
    ReadError {
        position: e.pos,
        kind: ReadErrorKind::MissingAttribute {
            element: e.label(),
            attribute: key.to_string(),
        },
    }
}

impl ReadError {
    /// Names the enclosing variable in the element label of a type element's error.
    fn in_variable(mut self, name: &str) -> Self {
        if let ReadErrorKind::MissingAttribute { element, .. }
        | ReadErrorKind::InvalidValue { element, .. } = &mut self.kind
        {
            *element = format!("{element} of <ScalarVariable name=\"{name}\">");
        }
        self
    }
}

fn read_unknown(e: &Element) -> Result<Unknown, ReadError> {
    let index = match e.uint("index")? {
        Some(i) => i,
        None => return Err(missing(e, "index")),
    };
    let dependencies = e.parsed(
        "dependencies",
        "a space-separated list of xs:unsignedInt",
        |s| {
            s.split_whitespace()
                .map(|t| t.parse::<u32>().ok())
                .collect::<Option<Vec<u32>>>()
        },
    )?;
    let dependencies_kind = e.parsed(
        "dependenciesKind",
        "a space-separated list of dependent, constant, fixed, tunable, discrete",
        |s| {
            s.split_whitespace()
                .map(DependencyKind::from_xml_name)
                .collect::<Option<Vec<_>>>()
        },
    )?;
    Ok(Unknown {
        index,
        dependencies,
        dependencies_kind,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_declared_version_is_read_without_parsing() {
        let xml = r#"<?xml version="1.0"?><fmiModelDescription modelName="M" fmiVersion = '3.0'>"#;
        assert_eq!(declared_version(xml), Some("3.0"));
        assert_eq!(
            declared_version("<fmiModelDescription fmiVersion=\"2.0\"/>"),
            Some("2.0")
        );
        assert_eq!(declared_version("<other/>"), None);
    }

    fn wrap(body: &str) -> String {
        format!(
            r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{{1}}">{body}</fmiModelDescription>"#
        )
    }

    fn err(xml: &str) -> ReadError {
        match from_xml(xml) {
            Ok(md) => panic!("expected an error, got {md:?}"),
            Err(e) => e,
        }
    }

    #[test]
    fn rejects_malformed_xml() {
        for bad in [
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"M\" guid=\"g\">",
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"M\" guid=\"g\"></ModelVariables>",
            "<fmiModelDescription fmiVersion=\"2.0 modelName=\"M\" guid=\"g\"/>",
            "<fmiModelDescription fmiVersion=\"2.0\" fmiVersion=\"2.0\" modelName=\"M\" guid=\"g\"/>",
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"a &bogus; b\" guid=\"g\"/>",
            "<a/><b/>",
            "",
        ] {
            let e = err(bad);
            assert!(matches!(e.kind, ReadErrorKind::Xml(_)), "{bad:?} gave {e}");
            assert!(e.to_string().contains("not well-formed XML"), "{e}");
        }
    }

    #[test]
    fn unclosed_element_reports_its_position() {
        let xml = r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g">
  <ModelVariables>"#;
        let e = err(xml);
        assert_eq!(e.position as usize, xml.find("<ModelVariables>").unwrap());
        assert!(
            e.to_string().contains("<ModelVariables> is not closed"),
            "{e}"
        );
        assert!(
            e.to_string().contains(&format!("byte {}", e.position)),
            "{e}"
        );

        // A mismatched closing tag is reported at that tag.
        let xml = wrap("<ModelVariables>");
        let e = err(&xml);
        assert_eq!(
            e.position as usize,
            xml.find("</fmiModelDescription>").unwrap()
        );
    }

    #[test]
    fn rejects_wrong_root() {
        let e = err("<fmiModelDescriptio fmiVersion=\"2.0\"/>");
        assert!(
            e.to_string().contains("expected <fmiModelDescription>"),
            "{e}"
        );
    }

    #[test]
    fn rejects_missing_required_root_attributes() {
        for attr in ["fmiVersion", "modelName", "guid"] {
            let xml = r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g"/>"#
                .replace(&format!("{attr}="), "x=")
                .replace(" x=\"M\"", "")
                .replace(" x=\"g\"", "")
                .replace(" x=\"2.0\"", "");
            let e = err(&xml);
            assert_eq!(
                e.kind,
                ReadErrorKind::MissingAttribute {
                    element: "<fmiModelDescription>".into(),
                    attribute: attr.into()
                }
            );
            assert!(
                e.to_string()
                    .contains(&format!("required attribute \"{attr}\"")),
                "{e}"
            );
        }
    }

    #[test]
    fn rejects_missing_variable_attributes_naming_the_variable() {
        let e = err(&wrap(
            r#"<ModelVariables><ScalarVariable name="x"><Real/></ScalarVariable></ModelVariables>"#,
        ));
        assert!(
            e.to_string().contains(
                "<ScalarVariable name=\"x\"> lacks the required attribute \"valueReference\""
            ),
            "{e}"
        );
        let e = err(&wrap(
            r#"<ModelVariables><ScalarVariable valueReference="1"><Real/></ScalarVariable></ModelVariables>"#,
        ));
        assert!(e.to_string().contains("\"name\""), "{e}");
        let e = err(&wrap(
            r#"<ModelVariables><ScalarVariable name="e" valueReference="1"><Enumeration/></ScalarVariable></ModelVariables>"#,
        ));
        assert!(
            e.to_string().contains("\"declaredType\"") && e.to_string().contains("name=\"e\""),
            "{e}"
        );
        let e = err(&wrap(
            r#"<ModelVariables><ScalarVariable name="t" valueReference="1"/></ModelVariables>"#,
        ));
        assert!(
            matches!(e.kind, ReadErrorKind::MissingElement { .. }),
            "{e}"
        );
        let e = err(&wrap(r#"<CoSimulation/>"#));
        assert!(e.to_string().contains("\"modelIdentifier\""), "{e}");
        let e = err(&wrap(
            r#"<ModelStructure><Outputs><Unknown/></Outputs></ModelStructure>"#,
        ));
        assert!(
            e.to_string()
                .contains("<Unknown> lacks the required attribute \"index\""),
            "{e}"
        );
    }

    #[test]
    fn rejects_bad_values() {
        let cases = [
            (
                r#"<ModelVariables><ScalarVariable name="x" valueReference="1" causality="inptu"><Real/></ScalarVariable></ModelVariables>"#,
                "causality=\"inptu\"",
            ),
            (
                r#"<ModelVariables><ScalarVariable name="x" valueReference="-1"><Real/></ScalarVariable></ModelVariables>"#,
                "valueReference=\"-1\"",
            ),
            (
                r#"<ModelVariables><ScalarVariable name="x" valueReference="1"><Real start="1.0.0"/></ScalarVariable></ModelVariables>"#,
                "start=\"1.0.0\"",
            ),
            (
                r#"<ModelVariables><ScalarVariable name="x" valueReference="1"><Real start="inf"/></ScalarVariable></ModelVariables>"#,
                "start=\"inf\"",
            ),
            (
                r#"<ModelVariables><ScalarVariable name="x" valueReference="1"><Integer start="1.5"/></ScalarVariable></ModelVariables>"#,
                "start=\"1.5\"",
            ),
            (
                r#"<ModelVariables><ScalarVariable name="x" valueReference="1"><Boolean start="yes"/></ScalarVariable></ModelVariables>"#,
                "start=\"yes\"",
            ),
            (
                r#"<ModelVariables><ScalarVariable name="x" valueReference="1" variability="sometimes"><Real/></ScalarVariable></ModelVariables>"#,
                "variability",
            ),
            (
                r#"<ModelStructure><Outputs><Unknown index="1" dependencies="1 x"/></Outputs></ModelStructure>"#,
                "dependencies=\"1 x\"",
            ),
            (
                r#"<ModelStructure><Outputs><Unknown index="1" dependencies="1" dependenciesKind="linear"/></Outputs></ModelStructure>"#,
                "dependenciesKind",
            ),
            (r#"<DefaultExperiment stopTime="ten"/>"#, "stopTime=\"ten\""),
        ];
        for (body, needle) in cases {
            let e = err(&wrap(body));
            assert!(
                matches!(e.kind, ReadErrorKind::InvalidValue { .. }),
                "{body}: {e}"
            );
            assert!(e.to_string().contains(needle), "{body}: {e}");
        }
    }

    #[test]
    fn reads_foreign_file_with_unknown_elements_and_defaults() {
        let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
<!-- generated elsewhere -->
<fmiModelDescription
  fmiVersion="2.0" modelName="Other" guid="{abc}" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="Other"><SourceFiles><File name="a.c"/></SourceFiles></ModelExchange>
  <CoSimulation modelIdentifier="Other" canHandleVariableCommunicationStepSize="1"
                canGetAndSetFMUstate="false" maxOutputDerivativeOrder="2">
    <SourceFiles><File name="a.c"/></SourceFiles>
  </CoSimulation>
  <UnitDefinitions>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
  </UnitDefinitions>
  <VendorAnnotations><Tool name="T"><x/></Tool></VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="phi" valueReference="0">
      <Real unit="rad" displayUnit="deg" start="1.0E-3"></Real>
      <Annotations><Tool name="T"/></Annotations>
    </ScalarVariable>
    <ScalarVariable name="n" valueReference="1" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="2" dependencies=""/></Outputs>
  </ModelStructure>
</fmiModelDescription>
"#;
        let md = from_xml(xml).unwrap();
        let cs = md.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, "Other");
        assert!(cs.can_handle_variable_communication_step_size);
        assert!(!cs.can_get_and_set_fmu_state);
        assert_eq!(cs.max_output_derivative_order, 2);
        assert_eq!(md.number_of_event_indicators, Some(0));
        let rad = &md.unit_definitions[0];
        assert_eq!(
            rad.base_unit,
            Some(BaseUnit {
                rad: 1,
                ..Default::default()
            })
        );
        assert_eq!(rad.display_units[0].offset, 0.0);
        let phi = &md.model_variables[0];
        assert_eq!(phi.causality, Causality::Local);
        assert_eq!(phi.variability, Variability::Continuous);
        assert_eq!(phi.initial, None);
        match &phi.kind {
            VariableKind::Real {
                start,
                attributes,
                reinit,
                ..
            } => {
                assert_eq!(*start, Some(1e-3));
                assert_eq!(attributes.display_unit.as_deref(), Some("deg"));
                assert!(!reinit);
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(
            md.model_structure.outputs,
            vec![Unknown {
                index: 2,
                dependencies: Some(vec![]),
                dependencies_kind: None
            }]
        );
    }

    #[test]
    fn special_reals_and_entities() {
        let md = from_xml(&wrap(
            r#"<ModelVariables><ScalarVariable name="a&amp;b&#10;c" valueReference="7"><Real min="-INF" max="INF" start=" 2.5 "/></ScalarVariable></ModelVariables>"#,
        ))
        .unwrap();
        let v = &md.model_variables[0];
        assert_eq!(v.name, "a&b\nc");
        match &v.kind {
            VariableKind::Real {
                attributes, start, ..
            } => {
                assert_eq!(attributes.min, Some(f64::NEG_INFINITY));
                assert_eq!(attributes.max, Some(f64::INFINITY));
                assert_eq!(*start, Some(2.5));
            }
            other => panic!("{other:?}"),
        }
    }
}
