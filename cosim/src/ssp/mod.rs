//! SSP 1.0 (System Structure and Parameterization): the second front end of [`System`],
//! and its writer.
//!
//! **Reading** ([`load`]): an `.ssp` archive (a zip with `SystemStructure.ssd` at its root
//! and the FMUs inside, e.g. `resources/HydraulicServo.fmu`; unpacked safely into a
//! temporary folder that the [`System`] keeps) or a bare `.ssd` file (sources relative to its
//! folder). The subset read:
//!
//! | SSD | becomes |
//! |---|---|
//! | `ssd:System/ssd:Elements/ssd:Component name source` (`type` `application/x-fmu-sharedlibrary`) | a [`Component`], in document order (the stepping order) |
//! | its `ssd:Connectors/ssd:Connector name kind` with `ssc:Real`, `Integer`, `Boolean`, `String` or `Enumeration` | a [`Connector`], checked against the FMU's variable of that name when it is opened |
//! | its `ssd:ParameterBindings/ssd:ParameterBinding`: inline `ssd:ParameterValues/ssv:ParameterSet`, or `source` = an `.ssv` file in the archive | [`Parameter`]s (`ssv:Real`, `Integer`, `Boolean`, `String`, `Enumeration` by item name), set in order, by FMU variable name |
//! | `ssd:Connections/ssd:Connection startElement startConnector endElement endConnector` | a [`Connection`] (start: an output connector, end: an input connector of the same type) |
//! | `ssd:DefaultExperiment startTime stopTime` | the [`Experiment`]'s start (default 0) and stop (required) |
//! | its `ssd:Annotations/ssc:Annotation type="servo-fmus.cosim"` holding `<cosim:Experiment step="…">` with `<cosim:Record variable="plant.x_p"/>`… ([`COSIM_NS`]) | the communication step and the record list |
//!
//! SSP 1.0 has no communication step. The step is taken from, in this order: the `--step`
//! option ([`Options::step`]), the project's annotation, libcosim's annotation
//! (`type="com.opensimulationplatform"`: `osp:Algorithm/osp:FixedStepAlgorithm
//! baseStepSize`); without any the file is refused, saying so. Without a `cosim:Record` list,
//! every output connector is recorded, in document order.
//!
//! **Refused**, with the element named: whatever breaks the SSP 1.0 schema structurally
//! (an element of the `ssd`/`ssc`/`ssv` namespaces that SSP 1.0 does not define or allow
//! there, out of order, repeated, a required element or attribute missing, an attribute
//! SSP does not define: [`xml::check`]); a connection naming no component (missing
//! component), a connector its component does not declare (unknown connector), an endpoint
//! without `startElement`/`endElement` (dangling connection: a connector of the system
//! itself, which cosim does not read); a type mismatch between the two connectors of a
//! connection, between a parameter value and its connector, or, when the FMUs are opened,
//! between a connector and the FMU's variable (and a kind that is not the variable's
//! causality, a connector the FMU does not have). And what cosim does not implement:
//! nested systems, signal dictionaries, connectors and parameter bindings of the system
//! itself, connection transformations, parameter mappings, `prefix`,
//! `sourceBase="component"`, `inout` connectors, components
//! of another `type`, sources outside the archive.
//! Geometry, notes, units and enumeration definitions are read past.
//!
//! **Writing** ([`export`]): the SSD of a [`System`] (as the TOML reader built it) plus its
//! FMUs under `resources/`, as a byte-reproducible zip (fixed timestamps and permissions,
//! fixed entry order). Every connected variable is declared as a connector with its type
//! from the FMU's model description; the parameters go inline, typed by the FMU's variable
//! (an integer on a Real is an `ssv:Real`). An Enumeration parameter is written as
//! `ssv:Integer` with the item's value (FMI 2.0 sets enumerations with `fmi2SetInteger`) and
//! the item's name as the parameter's `description`: libcosim (libcosimpy 0.0.6) aborts the
//! process on an `ssv:Enumeration` value and drops FMI 2.0 Enumeration variables, while an
//! Integer it ignores with a warning. The step is written in both annotations, the
//! project's and libcosim's, whose `osp` prefix is declared on the root element (libcosim
//! reads annotation content as a property tree and would take an `xmlns` attribute for an
//! algorithm).

pub mod xml;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::error::{io_error, Error, Result};
use crate::master::{Connection, Experiment, VarRef};
use crate::slave::Interface;
use crate::slave::{TempDir, VarType};
use crate::system::{
    Component, Connector, ConnectorKind, Located, Location, Parameter, System, Unpacked,
};
use crate::Value;
use xml::{Node, Ns};

/// The SSD's file name at the archive's root.
pub const SSD_ENTRY: &str = "SystemStructure.ssd";
/// The `type` of the project's annotation.
pub const COSIM_ANNOTATION: &str = "servo-fmus.cosim";
/// The namespace of the project's annotation content (prefix `cosim`).
pub const COSIM_NS: &str = "urn:servo-fmus:cosim:ssp:1";
/// The `type` of libcosim's annotation.
pub const OSP_ANNOTATION: &str = "com.opensimulationplatform";
/// The namespace of libcosim's annotation content (prefix `osp`).
pub const OSP_NS: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";

/// OMSimulator's annotation type and namespace, written on `ssd:System` by [`export`].
pub const OMS_ANNOTATION: &str = "org.openmodelica";
pub const OMS_NS: &str =
    "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";
/// The component type cosim runs.
pub const FMU_TYPE: &str = "application/x-fmu-sharedlibrary";

/// Options of [`load`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Options {
    /// The communication step (s): overrides the file's annotations.
    pub step: Option<f64>,
}

/// Is this the path of an SSP file (`.ssp` archive or `.ssd` description)?
pub fn is_ssp(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("ssp") || e.eq_ignore_ascii_case("ssd"))
}

/// Reads an `.ssp` archive or an `.ssd` file into a [`System`] and [checks](System::check)
/// it. Errors name the file (`x.ssp/SystemStructure.ssd`), line, column and element.
pub fn load(path: &Path, options: &Options) -> Result<System> {
    let is_archive = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("ssp"));
    let (base, shown, unpacked) = if is_archive {
        let dir = TempDir::new("ssp")?;
        fmi_import::unpack(path, dir.path()).map_err(|e| Error::Scenario {
            path: path.to_path_buf(),
            line: 0,
            column: 0,
            message: format!("cannot unpack the SSP archive: {e}"),
        })?;
        let base = dir.path().to_path_buf();
        (base, path.join(SSD_ENTRY), Some(Unpacked(Arc::new(dir))))
    } else {
        (
            path.parent().unwrap_or(Path::new("")).to_path_buf(),
            path.to_path_buf(),
            None,
        )
    };
    let ssd = if is_archive {
        base.join(SSD_ENTRY)
    } else {
        path.to_path_buf()
    };
    if is_archive && !ssd.is_file() {
        return Err(Error::Scenario {
            path: path.to_path_buf(),
            line: 0,
            column: 0,
            message: format!("no {SSD_ENTRY} at the archive's root (SSP 1.0 requires it)"),
        });
    }
    let text = read_text(&ssd, &shown)?;
    let reader = Reader {
        shown: &shown,
        base: &base,
        display_base: shown.parent().unwrap_or(Path::new("")),
    };
    let mut system = reader.system(&text, options)?;
    system.unpacked = unpacked;
    system.check()?;
    Ok(system)
}

fn read_text(path: &Path, shown: &Path) -> Result<String> {
    let bytes =
        std::fs::read(path).map_err(io_error(|| format!("cannot read {}", shown.display())))?;
    String::from_utf8(bytes).map_err(|e| Error::Scenario {
        path: shown.to_path_buf(),
        line: 0,
        column: 0,
        message: format!("not UTF-8 (SSP files are UTF-8): {e}"),
    })
}

/// Reads one SSD: `shown` is its name in messages, `base` the folder its sources are
/// relative to, `display_base` that folder as shown.
struct Reader<'a> {
    shown: &'a Path,
    base: &'a Path,
    display_base: &'a Path,
}

/// Parses an `xs:double` (`INF`, `-INF`, `NaN` included; not Rust's `inf`, `infinity`).
fn xs_double(text: &str) -> Option<f64> {
    let t = text.trim();
    match t {
        "INF" | "+INF" => Some(f64::INFINITY),
        "-INF" => Some(f64::NEG_INFINITY),
        "NaN" => Some(f64::NAN),
        _ if t
            .chars()
            .any(|c| c.is_ascii_alphabetic() && c != 'e' && c != 'E') =>
        {
            None
        }
        _ => t.parse().ok(),
    }
}

/// Writes an `xs:double` that reads back to the same bits.
fn write_double(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 {
            "INF".into()
        } else {
            "-INF".into()
        }
    } else if x == 0.0 || (1e-5..1e16).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

fn xs_boolean(text: &str) -> Option<bool> {
    match text.trim() {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

fn xs_int(text: &str) -> Option<i32> {
    let t = text.trim();
    t.strip_prefix('+').unwrap_or(t).parse().ok()
}

/// The type a connector element declares, for messages.
fn type_name(ty: &VarType) -> String {
    match ty {
        VarType::Real => "ssc:Real".into(),
        VarType::Integer => "ssc:Integer".into(),
        VarType::Boolean => "ssc:Boolean".into(),
        VarType::String => "ssc:String".into(),
        VarType::Binary => "ssc:Binary".into(),
        VarType::Enumeration(name) => format!("ssc:Enumeration ({name})"),
    }
}

impl Reader<'_> {
    fn error(&self, at: Location, message: impl Into<String>) -> Error {
        Error::Scenario {
            path: self.shown.to_path_buf(),
            line: at.line,
            column: at.column,
            message: message.into(),
        }
    }

    fn unsupported(&self, node: &Node, what: &str) -> Error {
        self.error(
            node.at,
            format!("{}: not supported by cosim: {what}", node.tag()),
        )
    }

    fn system(&self, text: &str, options: &Options) -> Result<System> {
        let root = xml::parse(text).map_err(|e| self.error(e.at, e.message))?;
        if !root.is(&Ns::Ssd, "SystemStructureDescription") {
            return Err(self.error(
                root.at,
                format!(
                    "the root element is <{}>, expected <ssd:SystemStructureDescription> (namespace {})",
                    root.qname,
                    xml::SSD_NS
                ),
            ));
        }
        xml::check(&root).map_err(|e| self.error(e.at, e.message))?;
        let version = root.attr("version").unwrap_or("");
        if !version.starts_with("1.") {
            return Err(self.error(
                root.at,
                format!("{}: version {version:?}: cosim reads SSP 1.0", root.tag()),
            ));
        }
        let ssd = &Ns::Ssd;
        // Present by the schema check.
        let Some(sys) = root.child(ssd, "System") else {
            return Err(self.error(root.at, format!("{} lacks <ssd:System>", root.tag())));
        };
        for (child, what) in [
            (
                "Connectors",
                "connectors of the system itself (cosim runs a flat system of FMUs)",
            ),
            (
                "ParameterBindings",
                "parameter bindings of the system itself (bind them to its components)",
            ),
            ("SignalDictionaries", "signal dictionaries"),
        ] {
            if let Some(n) = sys.child(ssd, child) {
                return Err(self.unsupported(n, what));
            }
        }
        let mut components = Vec::new();
        for element in sys
            .child(ssd, "Elements")
            .map(|e| e.children.as_slice())
            .unwrap_or(&[])
        {
            if element.is(ssd, "Component") {
                components.push(self.component(element)?);
            } else if element.is(ssd, "System") {
                return Err(
                    self.unsupported(element, "nested systems (cosim runs a flat system of FMUs)")
                );
            } else {
                return Err(self.unsupported(element, "signal dictionary references"));
            }
        }
        for (i, c) in components.iter().enumerate() {
            if components[..i].iter().any(|o: &Component| o.name == c.name) {
                return Err(self.error(c.at, format!("two components are named {:?}", c.name)));
            }
        }
        let mut connections = Vec::new();
        for c in sys
            .child(ssd, "Connections")
            .into_iter()
            .flat_map(|n| n.all(ssd, "Connection"))
        {
            connections.push(self.connection(c, &components)?);
        }
        let (experiment, outputs) = self.experiment(&root, options, &components)?;
        Ok(System {
            path: self.shown.to_path_buf(),
            description: root.attr("description").map(str::to_owned),
            experiment,
            components,
            connections,
            outputs,
            unpacked: None,
        })
    }

    /// A file of the archive named by a `source` attribute (a relative URI reference).
    fn resource(&self, node: &Node, source: &str) -> Result<(PathBuf, PathBuf)> {
        let bad =
            |why: &str| self.error(node.at, format!("{}: source {source:?}: {why}", node.tag()));
        let scheme = source.split_once(':').is_some_and(|(s, _)| {
            s.len() > 1
                && s.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c))
        });
        if scheme || source.starts_with('/') || source.starts_with('\\') {
            return Err(bad("cosim reads FMUs and parameter files inside the archive: a relative path is needed"));
        }
        let decoded = percent_decode(source).ok_or_else(|| bad("bad percent encoding"))?;
        let mut relative = PathBuf::new();
        for part in decoded.split('/') {
            match part {
                "" | "." => {}
                ".." => return Err(bad("`..` leaves the archive")),
                p if p.contains('\\') => return Err(bad("`\\` is no URI path separator")),
                p => relative.push(p),
            }
        }
        let path = self.base.join(&relative);
        if !path.is_file() {
            return Err(bad("no such file in the archive"));
        }
        Ok((path, self.display_base.join(relative)))
    }

    fn component(&self, node: &Node) -> Result<Component> {
        let ssd = &Ns::Ssd;
        let name = node.attr("name").unwrap_or("").to_owned();
        let ty = node.attr("type").unwrap_or(FMU_TYPE);
        if ty != FMU_TYPE {
            return Err(self.unsupported(
                node,
                &format!("components of type {ty:?} (cosim runs {FMU_TYPE:?})"),
            ));
        }
        let interface = match node.attr("implementation") {
            None | Some("any") | Some("CoSimulation") => Interface::CoSimulation,
            Some("ModelExchange") => Interface::ModelExchange,
            Some(other) => {
                return Err(self.error(
                    node.at,
                    format!(
                        "{}: implementation={other:?} is not one of SSP 1.0's any, CoSimulation, ModelExchange",
                        node.tag()
                    ),
                ))
            }
        };
        let (fmu, _) = self.resource(node, node.attr("source").unwrap_or(""))?;
        let mut connectors: Vec<Connector> = Vec::new();
        for c in node
            .child(ssd, "Connectors")
            .into_iter()
            .flat_map(|n| n.all(ssd, "Connector"))
        {
            let connector = self.connector(c)?;
            if connectors.iter().any(|o| o.name == connector.name) {
                return Err(self.error(
                    c.at,
                    format!(
                        "{}: component {name:?} declares two connectors of this name",
                        c.tag()
                    ),
                ));
            }
            connectors.push(connector);
        }
        let mut parameters = Vec::new();
        for b in node
            .child(ssd, "ParameterBindings")
            .into_iter()
            .flat_map(|n| n.all(ssd, "ParameterBinding"))
        {
            parameters.extend(self.binding(b, &name, &connectors)?);
        }
        Ok(Component {
            name,
            fmu,
            parameters,
            connectors,
            interface,
            at: node.at,
        })
    }

    fn connector(&self, node: &Node) -> Result<Connector> {
        let kind = match node.attr("kind").unwrap_or("") {
            "input" => ConnectorKind::Input,
            "output" => ConnectorKind::Output,
            "parameter" => ConnectorKind::Parameter,
            "calculatedParameter" => ConnectorKind::CalculatedParameter,
            "inout" => return Err(self.unsupported(node, "kind=\"inout\" (FMI 2.0 has no such causality)")),
            other => {
                return Err(self.error(
                    node.at,
                    format!("schema violation (SSP 1.0): {}: kind {other:?} is none of input, output, parameter, calculatedParameter, inout", node.tag()),
                ))
            }
        };
        let ssc = &Ns::Ssc;
        let mut ty = None;
        for c in &node.children {
            ty = match c.local.as_str() {
                _ if c.ns != *ssc => continue,
                "Real" => Some(VarType::Real),
                "Integer" => Some(VarType::Integer),
                "Boolean" => Some(VarType::Boolean),
                "String" => Some(VarType::String),
                "Enumeration" => Some(VarType::Enumeration(
                    c.attr("name").unwrap_or("").to_owned(),
                )),
                "Binary" => Some(VarType::Binary),
                _ => continue,
            };
        }
        Ok(Connector {
            name: node.attr("name").unwrap_or("").to_owned(),
            kind,
            ty,
            at: node.at,
        })
    }

    fn binding(
        &self,
        node: &Node,
        component: &str,
        connectors: &[Connector],
    ) -> Result<Vec<Parameter>> {
        let ssd = &Ns::Ssd;
        if let Some(t) = node
            .attr("type")
            .filter(|t| *t != "application/x-ssp-parameter-set")
        {
            return Err(self.unsupported(
                node,
                &format!(
                    "parameter sources of type {t:?} (cosim reads application/x-ssp-parameter-set)"
                ),
            ));
        }
        if node.attr("sourceBase") == Some("component") {
            return Err(self.unsupported(
                node,
                "sourceBase=\"component\" (parameter files inside the FMU)",
            ));
        }
        if node.attr("prefix").is_some_and(|p| !p.is_empty()) {
            return Err(self.unsupported(node, "a parameter name prefix"));
        }
        if let Some(m) = node.child(ssd, "ParameterMapping") {
            return Err(self.unsupported(m, "parameter mappings"));
        }
        let inline = node.child(ssd, "ParameterValues");
        match (node.attr("source"), inline) {
            (Some(_), Some(v)) => Err(self.error(
                v.at,
                format!("{}: both a source and inline values", node.tag()),
            )),
            (None, None) => Err(self.error(
                node.at,
                format!(
                    "{}: neither a source nor inline <ssd:ParameterValues>",
                    node.tag()
                ),
            )),
            (None, Some(values)) => match values.child(&Ns::Ssv, "ParameterSet") {
                Some(set) => self.parameter_set(set, component, connectors, None),
                None => Err(self.error(
                    values.at,
                    format!("{} must hold an <ssv:ParameterSet>", values.tag()),
                )),
            },
            (Some(source), None) => {
                let (path, shown) = self.resource(node, source)?;
                let text = read_text(&path, &shown)?;
                let file = Reader {
                    shown: &shown,
                    base: self.base,
                    display_base: self.display_base,
                };
                let root = xml::parse(&text).map_err(|e| file.error(e.at, e.message))?;
                if !root.is(&Ns::Ssv, "ParameterSet") {
                    return Err(file.error(
                        root.at,
                        format!(
                            "the root element is <{}>, expected <ssv:ParameterSet> (namespace {})",
                            root.qname,
                            xml::SSV_NS
                        ),
                    ));
                }
                xml::check(&root).map_err(|e| file.error(e.at, e.message))?;
                // The parameters are placed at the binding: the SSD is the system's file.
                file.parameter_set(&root, component, connectors, Some(node.at))
            }
        }
    }

    /// The parameters of one `ssv:ParameterSet` (of this reader's file). `at`: where the
    /// parameters are placed (default: their own elements).
    fn parameter_set(
        &self,
        set: &Node,
        component: &str,
        connectors: &[Connector],
        at: Option<Location>,
    ) -> Result<Vec<Parameter>> {
        let ssv = &Ns::Ssv;
        let mut out = Vec::new();
        for p in set
            .child(ssv, "Parameters")
            .into_iter()
            .flat_map(|n| n.all(ssv, "Parameter"))
        {
            let name = p.attr("name").unwrap_or("").to_owned();
            let Some(v) = p
                .children
                .iter()
                .find(|c| c.ns == *ssv && c.local != "Annotations")
            else {
                return Err(self.error(p.at, format!("{} holds no value", p.tag())));
            };
            let raw = v.attr("value").unwrap_or("");
            let invalid = |expected: &str| {
                self.error(
                    v.at,
                    format!("{}: value {raw:?} is not {expected}", p.tag()),
                )
            };
            let value = match v.local.as_str() {
                "Real" => Value::Real(xs_double(raw).ok_or_else(|| invalid("an xs:double"))?),
                "Integer" => Value::Integer(xs_int(raw).ok_or_else(|| invalid("an xs:int"))?),
                "Boolean" => {
                    Value::Boolean(xs_boolean(raw).ok_or_else(|| invalid("an xs:boolean"))?)
                }
                "String" | "Enumeration" => Value::Enum(raw.to_owned()),
                // xs:hexBinary, passed on as the hexadecimal text a Binary variable takes.
                "Binary" => {
                    let hex = raw.trim();
                    if fmi_import::fmi3::from_hex(hex).is_none() {
                        return Err(invalid("an xs:hexBinary"));
                    }
                    Value::Enum(hex.to_owned())
                }
                _ => return Err(self.unsupported(v, "this parameter type")),
            };
            if let Some(Connector { ty: Some(ty), .. }) = connectors.iter().find(|c| c.name == name)
            {
                let fits = matches!(
                    (ty, v.local.as_str()),
                    (VarType::Real, "Real")
                        | (VarType::Integer, "Integer")
                        | (VarType::Boolean, "Boolean")
                        | (VarType::String, "String")
                        | (VarType::Binary, "Binary")
                        | (VarType::Enumeration(_), "Enumeration" | "Integer")
                );
                if !fits {
                    return Err(self.error(
                        v.at,
                        format!(
                            "type mismatch: {} is an ssv:{}, the connector {component}.{name} an {}",
                            p.tag(),
                            v.local,
                            type_name(ty)
                        ),
                    ));
                }
            }
            out.push(Parameter {
                name,
                value,
                at: at.unwrap_or(p.at),
            });
        }
        Ok(out)
    }

    fn connection(&self, node: &Node, components: &[Component]) -> Result<Located<Connection>> {
        if let Some(t) = node.children.iter().find(|c| c.ns == Ns::Ssc) {
            return Err(self.unsupported(
                t,
                "transformations in connections (cosim copies values unchanged)",
            ));
        }
        let end = |element: &str, connector: &str| -> Result<(VarRef, &Connector)> {
            let tag = node.tag();
            let Some(connector_name) = node.attr(connector) else {
                return Err(self.error(
                    node.at,
                    format!("dangling connection: {tag} has no {connector}"),
                ));
            };
            let Some(element_name) = node.attr(element) else {
                return Err(self.error(
                    node.at,
                    format!(
                        "dangling connection: {tag} has no {element}, so {connector_name:?} would be a connector of the system itself; cosim reads no system connectors"
                    ),
                ));
            };
            let Some(component) = components.iter().find(|c| c.name == element_name) else {
                let names: Vec<&str> = components.iter().map(|c| c.name.as_str()).collect();
                return Err(self.error(
                    node.at,
                    format!("missing component: {tag}: no component named {element_name:?} (components: {})", names.join(", ")),
                ));
            };
            let Some(decl) = component
                .connectors
                .iter()
                .find(|c| c.name == connector_name)
            else {
                let names: Vec<&str> = component
                    .connectors
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect();
                return Err(self.error(
                    node.at,
                    format!(
                        "unknown connector: {tag}: component {element_name:?} declares no connector {connector_name:?} (its connectors: {})",
                        if names.is_empty() { "none".to_owned() } else { names.join(", ") }
                    ),
                ));
            };
            Ok((VarRef::new(element_name, connector_name), decl))
        };
        let (from, start) = end("startElement", "startConnector")?;
        let (to, finish) = end("endElement", "endConnector")?;
        let tag = node.tag();
        if !matches!(start.kind, ConnectorKind::Output) {
            return Err(self.error(
                node.at,
                format!("{tag}: the start connector {from} is of kind {}; a connection runs from an output", start.kind.ssp_name()),
            ));
        }
        if !matches!(finish.kind, ConnectorKind::Input) {
            return Err(self.error(
                node.at,
                format!(
                    "{tag}: the end connector {to} is of kind {}; a connection runs to an input",
                    finish.kind.ssp_name()
                ),
            ));
        }
        if let (Some(a), Some(b)) = (&start.ty, &finish.ty) {
            let same = match (a, b) {
                (VarType::Enumeration(x), VarType::Enumeration(y)) => x == y,
                _ => a == b,
            };
            if !same {
                return Err(self.error(
                    node.at,
                    format!(
                        "type mismatch: {tag}: {from} is an {}, {to} an {}",
                        type_name(a),
                        type_name(b)
                    ),
                ));
            }
        }
        Ok(Located {
            value: Connection { from, to },
            at: node.at,
        })
    }

    /// The experiment and the record list.
    fn experiment(
        &self,
        root: &Node,
        options: &Options,
        components: &[Component],
    ) -> Result<(Experiment, Vec<Located<VarRef>>)> {
        let Some(de) = root.child(&Ns::Ssd, "DefaultExperiment") else {
            return Err(self.error(
                root.at,
                format!(
                    "{}: no <ssd:DefaultExperiment stopTime=\"...\">: cosim needs the stop time",
                    root.tag()
                ),
            ));
        };
        let double = |name: &str| -> Result<Option<f64>> {
            de.attr(name)
                .map(|raw| {
                    xs_double(raw).ok_or_else(|| {
                        self.error(
                            de.at,
                            format!("{}: {name} {raw:?} is not an xs:double", de.tag()),
                        )
                    })
                })
                .transpose()
        };
        let start = double("startTime")?.unwrap_or(0.0);
        let Some(stop) = double("stopTime")? else {
            return Err(self.error(
                de.at,
                format!("{}: no stopTime (cosim runs to it)", de.tag()),
            ));
        };
        let mut ours: Option<(f64, Vec<Located<VarRef>>, bool)> = None;
        let mut osp: Option<f64> = None;
        for a in de
            .child(&Ns::Ssd, "Annotations")
            .into_iter()
            .flat_map(|n| n.all(&Ns::Ssc, "Annotation"))
        {
            match a.attr("type") {
                Some(COSIM_ANNOTATION) => ours = Some(self.cosim_annotation(a)?),
                Some(OSP_ANNOTATION) => osp = self.osp_annotation(a)?.or(osp),
                _ => {}
            }
        }
        let step = match (options.step, &ours, osp) {
            (Some(s), _, _) => s,
            (None, Some((s, _, _)), _) => *s,
            (None, None, Some(s)) => s,
            (None, None, None) => {
                return Err(self.error(
                    de.at,
                    format!(
                        "no communication step: SSP 1.0 defines none; give `--step S` or, in {}, the annotation <ssc:Annotation type=\"{COSIM_ANNOTATION}\"><cosim:Experiment xmlns:cosim=\"{COSIM_NS}\" step=\"S\"/> (libcosim's type=\"{OSP_ANNOTATION}\" osp:FixedStepAlgorithm baseStepSize is read too)",
                        de.tag()
                    ),
                ))
            }
        };
        let experiment = Experiment { start, step, stop };
        if let Err(Error::Experiment { message }) = experiment.steps() {
            return Err(self.error(
                de.at,
                format!("{}: invalid experiment: {message}", de.tag()),
            ));
        }
        let outputs = match ours {
            Some((_, list, true)) => list,
            _ => components
                .iter()
                .flat_map(|c| {
                    c.connectors
                        .iter()
                        .filter(|k| k.kind == ConnectorKind::Output)
                        .map(|k| Located {
                            value: VarRef::new(&c.name, &k.name),
                            at: k.at,
                        })
                })
                .collect(),
        };
        Ok((experiment, outputs))
    }

    /// `<cosim:Experiment step="..."><cosim:Record variable="..."/>...`: the step, the
    /// record list and whether one was given.
    fn cosim_annotation(&self, a: &Node) -> Result<(f64, Vec<Located<VarRef>>, bool)> {
        let ns = Ns::Other(COSIM_NS.to_owned());
        let bad = |at: Location, what: String| {
            self.error(at, format!("annotation {COSIM_ANNOTATION}: {what}"))
        };
        let Some(e) = a.child(&ns, "Experiment").filter(|_| a.children.len() == 1) else {
            return Err(bad(
                a.at,
                format!(
                    "{} must hold one <cosim:Experiment> of namespace {COSIM_NS}",
                    a.tag()
                ),
            ));
        };
        if let Some((k, _)) = e.attrs.iter().find(|(k, _)| k != "step") {
            return Err(bad(
                e.at,
                format!("<{}> has no attribute {k:?} (only step)", e.qname),
            ));
        }
        let Some(raw) = e.attr("step") else {
            return Err(bad(e.at, format!("<{}> lacks the attribute step", e.qname)));
        };
        let step =
            xs_double(raw).ok_or_else(|| bad(e.at, format!("step {raw:?} is not an xs:double")))?;
        let mut outputs = Vec::new();
        for r in &e.children {
            if !r.is(&ns, "Record") || r.attrs.len() != 1 || !r.children.is_empty() {
                return Err(bad(r.at, format!("<{}> is not allowed in <{}> (only <cosim:Record variable=\"instance.variable\"/>)", r.qname, e.qname)));
            }
            let Some(v) = r.attr("variable") else {
                return Err(bad(
                    r.at,
                    format!("<{}> lacks the attribute variable", r.qname),
                ));
            };
            let value = VarRef::parse(v).map_err(|m| bad(r.at, m))?;
            outputs.push(Located { value, at: r.at });
        }
        let given = !outputs.is_empty();
        Ok((step, outputs, given))
    }

    /// `<osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="..."/>`.
    fn osp_annotation(&self, a: &Node) -> Result<Option<f64>> {
        let ns = Ns::Other(OSP_NS.to_owned());
        let Some(f) = a
            .child(&ns, "Algorithm")
            .and_then(|al| al.child(&ns, "FixedStepAlgorithm"))
        else {
            return Ok(None);
        };
        let raw = f.attr("baseStepSize").unwrap_or("");
        xs_double(raw).map(Some).ok_or_else(|| {
            self.error(
                f.at,
                format!("<{}>: baseStepSize {raw:?} is not an xs:double", f.qname),
            )
        })
    }
}

/// `%XX` decoded; `None` for a bad escape or bytes that are not UTF-8.
fn percent_decode(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = text.get(i + 1..i + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

mod export;
pub use export::export;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn doubles_round_trip() {
        for x in [
            0.0,
            1e-3,
            60.0,
            31.41592653589793,
            1e-20,
            1.5e300,
            -2.5e-7,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            let text = write_double(x);
            assert_eq!(
                xs_double(&text).map(f64::to_bits),
                Some(x.to_bits()),
                "{text}"
            );
        }
        assert!(xs_double("NaN").is_some_and(f64::is_nan));
        for bad in ["inf", "infinity", "nan", "1.0x", ""] {
            assert_eq!(xs_double(bad), None, "{bad}");
        }
        assert_eq!(
            (
                xs_int("+4"),
                xs_int("4.0"),
                xs_boolean("1"),
                xs_boolean("yes")
            ),
            (Some(4), None, Some(true), None)
        );
        assert_eq!(percent_decode("a%20b.fmu").as_deref(), Some("a b.fmu"));
        assert_eq!(percent_decode("a%2").as_deref(), None);
    }

    /// Any prefixes (here the default namespace for SSD and `c:` for SSC) read the same.
    #[test]
    fn namespaces_not_prefixes() {
        let dir = test_support::TempDir::new("ssp-unit");
        std::fs::write(dir.path().join("a.fmu"), b"").unwrap();
        let ssd = format!(
            r#"<?xml version="1.0"?>
<SystemStructureDescription xmlns="{}" xmlns:c="{}" version="1.0" name="s">
  <System name="s">
    <Elements>
      <Component name="a" source="a.fmu">
        <Connectors><Connector name="y" kind="output"><c:Real/></Connector><Connector name="u" kind="input"><c:Real/></Connector></Connectors>
      </Component>
    </Elements>
    <Connections><Connection startElement="a" startConnector="y" endElement="a" endConnector="u"/></Connections>
  </System>
  <DefaultExperiment stopTime="0.5"/>
</SystemStructureDescription>
"#,
            xml::SSD_NS,
            xml::SSC_NS
        );
        let path = dir.path().join("s.ssd");
        std::fs::write(&path, &ssd).unwrap();
        let s = load(&path, &Options { step: Some(0.1) }).unwrap();
        assert_eq!(
            s.experiment,
            Experiment {
                start: 0.0,
                step: 0.1,
                stop: 0.5
            }
        );
        assert_eq!(s.components[0].connectors[0].ty, Some(VarType::Real));
        assert_eq!(s.connections[0].value.to_string(), "a.y -> a.u");
        assert_eq!(
            s.connections[0].at,
            Location {
                line: 9,
                column: 18
            }
        );
        assert_eq!(s.outputs.len(), 1);
        // An undeclared prefix and a wrong root are named.
        std::fs::write(&path, ssd.replacen("<c:Real/>", "<d:Real/>", 1)).unwrap();
        let m = load(&path, &Options::default())
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            m.contains("s.ssd:6:") && m.contains("the namespace prefix \"d\" is not declared"),
            "{m}"
        );
        std::fs::write(&path, "<fmiModelDescription/>").unwrap();
        let m = load(&path, &Options::default())
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(m.contains("s.ssd:1:1: the root element is <fmiModelDescription>, expected <ssd:SystemStructureDescription>"), "{m}");
    }
}
