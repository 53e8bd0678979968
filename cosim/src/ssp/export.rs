//! The SSP writer ([`export`]): the SSD of a [`System`] and its FMUs as a byte-reproducible
//! archive (the module documentation of [`super`] says what is written and why).

use std::io::{Cursor, Read, Write};
use std::path::{Path, PathBuf};

use model_description::{ModelDescription, SimpleTypeKind, VariableKind};

use super::*;
use crate::slave::Interface;

/// The model description inside an `.fmu` archive.
fn archive_model_description(bytes: &[u8], shown: &Path) -> Result<ModelDescription> {
    let fail = |message: String| Error::Coupling {
        message: format!("{}: {message}", shown.display()),
    };
    let mut zip = zip::ZipArchive::new(Cursor::new(bytes))
        .map_err(|e| fail(format!("not a zip archive: {e}")))?;
    let mut entry = zip
        .by_name("modelDescription.xml")
        .map_err(|e| fail(format!("no modelDescription.xml: {e}")))?;
    let mut text = String::new();
    entry
        .read_to_string(&mut text)
        .map_err(|e| fail(format!("modelDescription.xml: {e}")))?;
    fmi_import::description_view(&text).map_err(fail)
}

/// One component being written.
struct Part<'a> {
    component: &'a Component,
    md: ModelDescription,
    entry: String,
    /// (variable, kind), in order of first use.
    connectors: Vec<(String, ConnectorKind)>,
}

impl Part<'_> {
    fn kind(&self, name: &str) -> Option<&VariableKind> {
        self.md
            .model_variables
            .iter()
            .find(|v| v.name == name)
            .map(|v| &v.kind)
    }
}

/// `<ssc:Real/>` etc. for a variable.
fn type_element(kind: &VariableKind) -> String {
    match kind {
        VariableKind::Real { .. } => "<ssc:Real/>".into(),
        VariableKind::Integer { .. } => "<ssc:Integer/>".into(),
        VariableKind::Boolean { .. } => "<ssc:Boolean/>".into(),
        _ if fmi_import::fmi3::is_binary(kind) => "<ssc:Binary/>".into(),
        VariableKind::String { .. } => "<ssc:String/>".into(),
        VariableKind::Enumeration { declared_type, .. } => {
            format!("<ssc:Enumeration name=\"{}\"/>", xml::escape(declared_type))
        }
    }
}

/// Writes `system` as an SSP archive at `out`: `SystemStructure.ssd` and the FMUs under
/// `resources/` (from `fmu_dir` by file name when given, else from the components' paths).
/// `name` is the SSD's and the system's name. The same inputs give the same bytes.
pub fn export(system: &System, name: &str, out: &Path, fmu_dir: Option<&Path>) -> Result<()> {
    let err = |at: Location, message: String| system.error_at(at, message);
    let mut parts: Vec<Part<'_>> = Vec::new();
    let mut files: Vec<(String, PathBuf, Vec<u8>)> = Vec::new();
    for c in &system.components {
        let file = c
            .fmu
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default();
        let path = match fmu_dir {
            Some(d) => d.join(&file),
            None => c.fmu.clone(),
        };
        let entry = format!("resources/{file}");
        let bytes = match files.iter().find(|(e, _, _)| *e == entry) {
            Some((_, p, bytes)) if *p == path => bytes.clone(),
            Some((_, p, _)) => {
                return Err(err(
                    c.at,
                    format!(
                        "two FMUs are named {file}: {} and {}",
                        p.display(),
                        path.display()
                    ),
                ))
            }
            None => {
                let bytes = std::fs::read(&path).map_err(io_error(|| {
                    format!("FMU {}: cannot read {}", c.name, path.display())
                }))?;
                files.push((entry.clone(), path.clone(), bytes.clone()));
                bytes
            }
        };
        let md = archive_model_description(&bytes, &path)?;
        parts.push(Part {
            component: c,
            md,
            entry,
            connectors: Vec::new(),
        });
    }
    let has = |r: &crate::VarRef| {
        parts
            .iter()
            .find(|p| p.component.name == r.slave)
            .is_some_and(|p| p.kind(&r.variable).is_some())
    };
    let connections = system.expanded_connections(has)?;
    for conn in &connections {
        for (r, kind) in [
            (&conn.value.from, ConnectorKind::Output),
            (&conn.value.to, ConnectorKind::Input),
        ] {
            let Some(part) = parts.iter_mut().find(|p| p.component.name == r.slave) else {
                return Err(err(
                    conn.at,
                    format!(
                        "connection {}: no FMU instance named {:?}",
                        conn.value, r.slave
                    ),
                ));
            };
            if part.kind(&r.variable).is_none() {
                return Err(err(
                    conn.at,
                    format!(
                        "connection {}: FMU {} has no variable {:?}",
                        conn.value, part.entry, r.variable
                    ),
                ));
            }
            if !part.connectors.iter().any(|(n, _)| *n == r.variable) {
                part.connectors.push((r.variable.clone(), kind));
            }
        }
    }

    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    s.push_str(&format!(
        "<ssd:SystemStructureDescription xmlns:ssd=\"{}\" xmlns:ssc=\"{}\" xmlns:ssv=\"{}\" xmlns:osp=\"{OSP_NS}\" xmlns:cosim=\"{COSIM_NS}\"\n    version=\"1.0\" name=\"{}\"",
        xml::SSD_NS,
        xml::SSC_NS,
        xml::SSV_NS,
        xml::escape(name)
    ));
    if let Some(d) = &system.description {
        s.push_str(&format!(" description=\"{}\"", xml::escape(d)));
    }
    s.push_str(" generationTool=\"cosim export-ssp\">\n");
    s.push_str(&format!(
        "  <ssd:System name=\"{}\">\n    <ssd:Elements>\n",
        xml::escape(name)
    ));
    let mut enumerations: Vec<(String, Vec<(String, i32)>)> = Vec::new();
    for part in &parts {
        let c = part.component;
        let implementation = match c.interface {
            Interface::CoSimulation => "",
            Interface::ModelExchange => " implementation=\"ModelExchange\"",
        };
        s.push_str(&format!(
            "      <ssd:Component name=\"{}\" type=\"{FMU_TYPE}\" source=\"{}\"{implementation}>\n",
            xml::escape(&c.name),
            xml::escape(&part.entry)
        ));
        if !part.connectors.is_empty() {
            s.push_str("        <ssd:Connectors>\n");
            for (v, kind) in &part.connectors {
                let k = part.kind(v).map(type_element).unwrap_or_default();
                if let Some(VariableKind::Enumeration { declared_type, .. }) = part.kind(v) {
                    if !enumerations.iter().any(|(n, _)| n == declared_type) {
                        enumerations.push((declared_type.clone(), items(&part.md, declared_type)));
                    }
                }
                s.push_str(&format!(
                    "          <ssd:Connector name=\"{}\" kind=\"{}\">{k}</ssd:Connector>\n",
                    xml::escape(v),
                    kind.ssp_name()
                ));
            }
            s.push_str("        </ssd:Connectors>\n");
        }
        if !c.parameters.is_empty() {
            s.push_str("        <ssd:ParameterBindings>\n          <ssd:ParameterBinding>\n            <ssd:ParameterValues>\n");
            s.push_str(&format!(
                "              <ssv:ParameterSet version=\"1.0\" name=\"{}\">\n                <ssv:Parameters>\n",
                xml::escape(&c.name)
            ));
            for p in &c.parameters {
                let (value, description) = parameter_value(part, p).map_err(|m| err(p.at, m))?;
                let description = description
                    .map(|d| format!(" description=\"{}\"", xml::escape(&d)))
                    .unwrap_or_default();
                s.push_str(&format!(
                    "                  <ssv:Parameter name=\"{}\"{description}>{value}</ssv:Parameter>\n",
                    xml::escape(&p.name)
                ));
            }
            s.push_str("                </ssv:Parameters>\n              </ssv:ParameterSet>\n");
            s.push_str("            </ssd:ParameterValues>\n          </ssd:ParameterBinding>\n        </ssd:ParameterBindings>\n");
        }
        s.push_str("      </ssd:Component>\n");
    }
    s.push_str("    </ssd:Elements>\n");
    if !connections.is_empty() {
        s.push_str("    <ssd:Connections>\n");
        for c in &connections {
            let (f, t) = (&c.value.from, &c.value.to);
            s.push_str(&format!(
                "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>\n",
                xml::escape(&f.slave),
                xml::escape(&f.variable),
                xml::escape(&t.slave),
                xml::escape(&t.variable)
            ));
        }
        s.push_str("    </ssd:Connections>\n");
    }
    s.push_str(&openmodelica_annotation(system));
    s.push_str("  </ssd:System>\n");
    if !enumerations.is_empty() {
        s.push_str("  <ssd:Enumerations>\n");
        for (n, list) in &enumerations {
            s.push_str(&format!(
                "    <ssc:Enumeration name=\"{}\">\n",
                xml::escape(n)
            ));
            for (item, value) in list {
                s.push_str(&format!(
                    "      <ssc:Item name=\"{}\" value=\"{value}\"/>\n",
                    xml::escape(item)
                ));
            }
            s.push_str("    </ssc:Enumeration>\n");
        }
        s.push_str("  </ssd:Enumerations>\n");
    }
    let Experiment { start, step, stop } = system.experiment;
    s.push_str(&format!(
        "  <ssd:DefaultExperiment startTime=\"{}\" stopTime=\"{}\">\n    <ssd:Annotations>\n",
        write_double(start),
        write_double(stop)
    ));
    s.push_str(&format!(
        "      <ssc:Annotation type=\"{COSIM_ANNOTATION}\">\n        <cosim:Experiment step=\"{}\">\n",
        write_double(step)
    ));
    for o in &system.outputs {
        s.push_str(&format!(
            "          <cosim:Record variable=\"{}\"/>\n",
            xml::escape(&o.value.to_string())
        ));
    }
    s.push_str("        </cosim:Experiment>\n      </ssc:Annotation>\n");
    s.push_str(&format!(
        "      <ssc:Annotation type=\"{OSP_ANNOTATION}\">\n        <osp:Algorithm>\n          <osp:FixedStepAlgorithm baseStepSize=\"{}\"/>\n        </osp:Algorithm>\n      </ssc:Annotation>\n",
        write_double(step)
    ));
    s.push_str(
        "    </ssd:Annotations>\n  </ssd:DefaultExperiment>\n</ssd:SystemStructureDescription>\n",
    );

    write_zip(out, &s, &files)
}

/// The items of enumeration type `name`.
fn items(md: &ModelDescription, name: &str) -> Vec<(String, i32)> {
    match md.simple_type(name).map(|t| &t.kind) {
        Some(SimpleTypeKind::Enumeration { items, .. }) => {
            items.iter().map(|i| (i.name.clone(), i.value)).collect()
        }
        _ => Vec::new(),
    }
}

/// The `ssv:` value element of a parameter, typed by the FMU's variable, and the
/// description to write with it (an enumeration item's name).
fn parameter_value(
    part: &Part<'_>,
    p: &Parameter,
) -> std::result::Result<(String, Option<String>), String> {
    let Some(kind) = part.kind(&p.name) else {
        return Err(format!("FMU {} has no variable {:?}", part.entry, p.name));
    };
    let mismatch = || {
        format!(
            "type mismatch: cannot set a {} on {} {:?} of FMU {}",
            p.value.describe(),
            kind.type_name(),
            p.name,
            part.entry
        )
    };
    let value = |ty: &str, v: String| format!("<ssv:{ty} value=\"{}\"/>", xml::escape(&v));
    Ok(match (kind, &p.value) {
        (VariableKind::Real { .. }, Value::Real(x)) => (value("Real", write_double(*x)), None),
        (VariableKind::Real { .. }, Value::Integer(n)) => {
            (value("Real", write_double(f64::from(*n))), None)
        }
        (VariableKind::Integer { .. }, Value::Integer(n)) => {
            (value("Integer", n.to_string()), None)
        }
        (VariableKind::Boolean { .. }, Value::Boolean(b)) => {
            (value("Boolean", b.to_string()), None)
        }
        (VariableKind::String { .. }, Value::Enum(t)) if fmi_import::fmi3::is_binary(kind) => {
            (value("Binary", t.clone()), None)
        }
        (VariableKind::String { .. }, Value::Enum(t)) => (value("String", t.clone()), None),
        (VariableKind::Enumeration { declared_type, .. }, Value::Enum(item)) => {
            let list = items(&part.md, declared_type);
            let Some((_, n)) = list.iter().find(|(i, _)| i == item) else {
                return Err(format!(
                    "{item:?} is not an item of enumeration {declared_type} of FMU {}",
                    part.entry
                ));
            };
            (value("Integer", n.to_string()), Some(item.clone()))
        }
        (VariableKind::Enumeration { declared_type, .. }, Value::Integer(n)) => {
            let list = items(&part.md, declared_type);
            let Some((item, _)) = list.iter().find(|(_, v)| v == n) else {
                return Err(format!(
                    "{n} is not a value of enumeration {declared_type} of FMU {}",
                    part.entry
                ));
            };
            (value("Integer", n.to_string()), Some(item.clone()))
        }
        _ => return Err(mismatch()),
    })
}

/// The archive: the SSD first (deflated), then the FMUs (stored: they are zips already),
/// with fixed timestamps and permissions.
fn write_zip(out: &Path, ssd: &str, files: &[(String, PathBuf, Vec<u8>)]) -> Result<()> {
    use zip::write::SimpleFileOptions;
    use zip::{CompressionMethod, DateTime, ZipWriter};
    let fail = |e: String| Error::Io {
        context: format!("cannot write {}", out.display()),
        source: std::io::Error::other(e),
    };
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(io_error(|| format!("cannot create {}", dir.display())))?;
    }
    let mut buffer = Cursor::new(Vec::new());
    let mut zip = ZipWriter::new(&mut buffer);
    let options = SimpleFileOptions::default()
        .last_modified_time(DateTime::default())
        .unix_permissions(0o644);
    let mut entries: Vec<(&str, &[u8], CompressionMethod)> =
        vec![(SSD_ENTRY, ssd.as_bytes(), CompressionMethod::Deflated)];
    entries.extend(
        files
            .iter()
            .map(|(e, _, b)| (e.as_str(), b.as_slice(), CompressionMethod::Stored)),
    );
    for (name, bytes, method) in entries {
        zip.start_file(name, options.compression_method(method))
            .map_err(|e| fail(format!("{name}: {e}")))?;
        zip.write_all(bytes)
            .map_err(|e| fail(format!("{name}: {e}")))?;
    }
    zip.finish().map_err(|e| fail(e.to_string()))?;
    std::fs::write(out, buffer.into_inner())
        .map_err(io_error(|| format!("cannot write {}", out.display())))
}

/// OMSimulator's annotation of the system (`ssc:Annotation type="org.openmodelica"`, the
/// first one on `ssd:System`: OMSimulator reads the system's kind only from there): a
/// weakly coupled system with a `FixedStepMaster` of the communication step, or, when every
/// component is Model Exchange, a strongly coupled one solved by its `VariableStepSolver`
/// (CVODE) with steps of at most the communication step and the default tolerance of cosim.
fn openmodelica_annotation(system: &System) -> String {
    let step = write_double(system.experiment.step);
    let all_me = system
        .components
        .iter()
        .all(|c| c.interface == Interface::ModelExchange);
    let tolerance = write_double(crate::master::DEFAULT_TOLERANCE);
    let information = if all_me {
        format!(
            "<oms:VariableStepSolver description=\"cvode\" absoluteTolerance=\"{tolerance}\" relativeTolerance=\"{tolerance}\" minimumStepSize=\"1e-12\" maximumStepSize=\"{step}\" initialStepSize=\"1e-6\"/>"
        )
    } else {
        format!("<oms:FixedStepMaster description=\"oms-ma\" stepSize=\"{step}\"/>")
    };
    format!(
        "    <ssd:Annotations>\n      <ssc:Annotation type=\"{OMS_ANNOTATION}\">\n        <oms:Annotations xmlns:oms=\"{OMS_NS}\">\n          <oms:SimulationInformation>\n            {information}\n          </oms:SimulationInformation>\n        </oms:Annotations>\n      </ssc:Annotation>\n    </ssd:Annotations>\n"
    )
}
