//! Scenario files: TOML, read by the `toml` crate into a [`System`]. The format is
//! documented in `scenarios/README.md`; in short (format 2):
//!
//! ```toml
//! format = 2
//! description = "Fig. 8 of the paper"
//!
//! [experiment]
//! start = 0                    # s, optional (default 0)
//! step = 1e-3                  # s, the communication step
//! stop = 1.0                   # s
//!
//! [[fmu]]                      # one table per FMU instance, in stepping order
//! name = "plant"
//! path = "../dist/HydraulicServo.fmu"   # relative to this file's folder
//! parameters = { m_load = 60 }
//!
//! [[fmu]]
//! name = "controller"
//! path = "../dist/JointSpaceController.fmu"
//! [fmu.parameters]             # the parameters of the last [[fmu]]
//! reference = "quintic"        # an enumeration item by name
//!
//! connections = [ ... ]        # no: top-level keys go before the first table, e.g.
//! ```
//!
//! (see the README for where `connections` goes). Format 1, the hand-parsed subset of
//! earlier versions (`plant = "..."` and `[plant]` in one file, which TOML forbids), is
//! still read: its `[plant]` and `[controller]` headers are taken as the parameters of the
//! two FMUs (see [`FORMAT_1`]).
//!
//! Every error names the file, line and column: `scenarios/x.toml:12:8: invalid type: ...`.

use std::path::{Path, PathBuf};

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use toml::Spanned;

use crate::error::{io_error, Error, Result};
use crate::master::{default_coupling, Connection, Experiment, VarRef, CONTROLLER, PLANT};
use crate::slave::Interface;
use crate::system::{Component, Located, Location, Parameter, System};
use crate::Value;

/// The format version this crate writes and documents.
pub const FORMAT_VERSION: i64 = 2;

/// The earlier version, still read. A file is read as format 1 when its first line that is
/// neither blank nor a comment is `format = 1` (format 1 required that); its lines
/// `[plant]` and `[controller]` are then read as `[parameters.plant]` and
/// `[parameters.controller]` (the line numbers stay).
pub const FORMAT_1: i64 = 1;

/// A parameter value as written: TOML integer, float, string or Boolean.
#[derive(Debug)]
enum ParamValue {
    Integer(i64),
    Float(f64),
    Str(String),
    Bool(bool),
}

impl<'de> Deserialize<'de> for ParamValue {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = ParamValue;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(
                    "a parameter value: a number, a \"string\" (an enumeration item) or true/false",
                )
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<ParamValue, E> {
                Ok(ParamValue::Integer(v))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<ParamValue, E> {
                i64::try_from(v)
                    .map(ParamValue::Integer)
                    .map_err(|_| E::custom(format!("{v} is too large")))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<ParamValue, E> {
                Ok(ParamValue::Float(v))
            }
            fn visit_bool<E: de::Error>(self, v: bool) -> std::result::Result<ParamValue, E> {
                Ok(ParamValue::Bool(v))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<ParamValue, E> {
                Ok(ParamValue::Str(v.to_owned()))
            }
        }
        d.deserialize_any(V)
    }
}

impl ParamValue {
    /// An integer sets a Real, an Integer or an Enumeration; beyond i32 only a Real.
    fn into_value(self) -> Value {
        match self {
            ParamValue::Integer(n) => match i32::try_from(n) {
                Ok(n) => Value::Integer(n),
                Err(_) => Value::Real(n as f64),
            },
            ParamValue::Float(x) => Value::Real(x),
            ParamValue::Str(s) => Value::Enum(s),
            ParamValue::Bool(b) => Value::Boolean(b),
        }
    }
}

/// The [`Value`] of a TOML parameter value, as a scenario file's `[fmu.parameters]` reads it
/// (an integer beyond i32 sets only a Real); `None` for arrays, tables and dates.
pub(crate) fn value_of(v: &toml::Value) -> Option<Value> {
    let p = match v {
        toml::Value::Integer(n) => ParamValue::Integer(*n),
        toml::Value::Float(x) => ParamValue::Float(*x),
        toml::Value::String(s) => ParamValue::Str(s.clone()),
        toml::Value::Boolean(b) => ParamValue::Bool(*b),
        _ => return None,
    };
    Some(p.into_value())
}

/// `name = value` entries of a parameter table, in the order written.
#[derive(Debug, Default)]
struct Parameters(Vec<(Spanned<String>, Spanned<ParamValue>)>);

impl<'de> Deserialize<'de> for Parameters {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Parameters;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a table of parameters (name = value)")
            }
            fn visit_map<A: MapAccess<'de>>(
                self,
                mut map: A,
            ) -> std::result::Result<Parameters, A::Error> {
                let mut entries = Vec::new();
                while let Some(entry) = map.next_entry()? {
                    entries.push(entry);
                }
                Ok(Parameters(entries))
            }
        }
        d.deserialize_map(V)
    }
}

/// Format 2.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileV2 {
    #[allow(dead_code)]
    format: i64,
    description: Option<String>,
    experiment: ExperimentV2,
    #[serde(rename = "fmu")]
    fmus: Vec<Spanned<FmuV2>>,
    #[serde(default)]
    connections: Vec<Spanned<ConnectionV2>>,
    record: Record,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExperimentV2 {
    start: Option<f64>,
    step: Spanned<f64>,
    stop: Spanned<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FmuV2 {
    name: Spanned<String>,
    path: String,
    interface: Option<Spanned<String>>,
    #[serde(default)]
    parameters: Parameters,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConnectionV2 {
    from: Spanned<String>,
    to: Spanned<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Record {
    outputs: Vec<Spanned<String>>,
}

/// Format 1 (with `[plant]`/`[controller]` read as `[parameters.*]`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileV1 {
    #[allow(dead_code)]
    format: i64,
    description: Option<String>,
    plant: Spanned<String>,
    controller: Spanned<String>,
    start: Option<f64>,
    step: Spanned<f64>,
    stop: Spanned<f64>,
    connections: Option<Vec<Spanned<String>>>,
    #[serde(default)]
    parameters: ParametersV1,
    record: Record,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ParametersV1 {
    #[serde(default)]
    plant: Parameters,
    #[serde(default)]
    controller: Parameters,
}

/// Only the version, read first (any other key is left for the full read).
#[derive(Debug, Deserialize)]
struct Version {
    format: Option<Spanned<toml::Value>>,
}

/// Byte offsets to 1-based lines and columns (in characters).
struct Lines<'a> {
    text: &'a str,
}

impl Lines<'_> {
    fn at(&self, offset: usize) -> Location {
        let offset = offset.min(self.text.len());
        let before = self.text.get(..offset).unwrap_or(self.text);
        let line = before.matches('\n').count() + 1;
        let start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = before.get(start..).map_or(0, |s| s.chars().count()) + 1;
        Location { line, column }
    }
}

/// Is the first line that is not blank or a comment `format = 1`?
fn is_format_1(text: &str) -> bool {
    text.lines()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        .find(|l| !l.is_empty())
        .is_some_and(|l| l.split('=').map(str::trim).eq(["format", "1"]))
}

/// A format-1 file as TOML: `[plant]` → `[parameters.plant]`, `[controller]` →
/// `[parameters.controller]`, on the same lines.
fn format_1_as_toml(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 64);
    for line in text.split_inclusive('\n') {
        let (body, comment) = line
            .split_once('#')
            .map_or((line, None), |(b, c)| (b, Some(c)));
        let header = body.trim();
        let renamed = [PLANT, CONTROLLER].into_iter().find(|name| {
            header
                .strip_prefix('[')
                .and_then(|h| h.strip_suffix(']'))
                .map(str::trim)
                == Some(*name)
        });
        match renamed {
            Some(name) => {
                out.push_str(&format!("[parameters.{name}]"));
                match comment {
                    Some(c) => {
                        out.push_str(" #");
                        out.push_str(c);
                    }
                    None if line.ends_with('\n') => out.push('\n'),
                    None => {}
                }
            }
            None => out.push_str(line),
        }
    }
    out
}

/// The reader of one file: turns spans into locations and errors into [`Error::Scenario`].
struct Reader<'a> {
    path: &'a Path,
    lines: Lines<'a>,
}

impl Reader<'_> {
    fn error(&self, at: Location, message: impl Into<String>) -> Error {
        Error::Scenario {
            path: self.path.to_path_buf(),
            line: at.line,
            column: at.column,
            message: message.into(),
        }
    }

    fn at<T>(&self, s: &Spanned<T>) -> Location {
        self.lines.at(s.span().start)
    }

    fn toml<'de, T: Deserialize<'de>>(&self, text: &'de str) -> Result<T> {
        toml::from_str(text).map_err(|e| {
            let at = e
                .span()
                .map_or(Location::default(), |s| self.lines.at(s.start));
            self.error(at, e.message().trim_end().to_owned())
        })
    }

    /// Only the syntax (and the version): a syntax error also shows the text it is at.
    fn syntax(&self, text: &str) -> Result<Version> {
        toml::from_str(text).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            let at = self.lines.at(span.start);
            let mut message = e.message().trim_end().to_owned();
            let found = text.get(span.clone()).unwrap_or("");
            let found = if found.is_empty() {
                // A point: the rest of its line, for context.
                text.get(span.start..)
                    .and_then(|r| r.lines().next())
                    .unwrap_or("")
                    .trim_end()
            } else {
                found
            };
            if !found.is_empty() && found.len() <= 60 && !found.contains('\n') {
                message.push_str(&format!(" (at `{found}`)"));
            }
            self.error(at, message)
        })
    }

    fn var_ref(&self, s: &Spanned<String>) -> Result<Located<VarRef>> {
        let at = self.at(s);
        VarRef::parse(s.get_ref())
            .map(|value| Located { value, at })
            .map_err(|m| self.error(at, m))
    }

    fn parameters(&self, table: Parameters) -> Vec<Parameter> {
        table
            .0
            .into_iter()
            .map(|(name, value)| Parameter {
                at: self.at(&name),
                name: name.into_inner(),
                value: value.into_inner().into_value(),
            })
            .collect()
    }

    fn outputs(&self, record: &Record) -> Result<Vec<Located<VarRef>>> {
        record.outputs.iter().map(|o| self.var_ref(o)).collect()
    }

    /// The experiment; an invalid one is an error at the line of `step` (a bad step) or
    /// `stop`.
    fn experiment(
        &self,
        start: Option<f64>,
        step: &Spanned<f64>,
        stop: &Spanned<f64>,
    ) -> Result<Experiment> {
        let experiment = Experiment {
            start: start.unwrap_or(0.0),
            step: *step.get_ref(),
            stop: *stop.get_ref(),
        };
        if let Err(Error::Experiment { message }) = experiment.steps() {
            let at = if *step.get_ref() <= 0.0 || !step.get_ref().is_finite() {
                self.at(step)
            } else {
                self.at(stop)
            };
            return Err(self.error(at, format!("invalid experiment: {message}")));
        }
        Ok(experiment)
    }

    /// `interface = "cs" | "me"` of an `[[fmu]]` (default `"cs"`).
    fn interface(&self, written: Option<&Spanned<String>>) -> Result<Interface> {
        let Some(w) = written else {
            return Ok(Interface::CoSimulation);
        };
        [Interface::CoSimulation, Interface::ModelExchange]
            .into_iter()
            .find(|i| i.short_name() == w.get_ref())
            .ok_or_else(|| {
                self.error(
                    self.at(w),
                    format!(
                        "interface = {:?}: expected \"cs\" (co-simulation) or \"me\" (Model Exchange)",
                        w.get_ref()
                    ),
                )
            })
    }

    fn v2(&self, text: &str) -> Result<System> {
        let file: FileV2 = self.toml(text)?;
        let dir = self.path.parent().unwrap_or(Path::new(""));
        let experiment = self.experiment(
            file.experiment.start,
            &file.experiment.step,
            &file.experiment.stop,
        )?;
        let components = file
            .fmus
            .into_iter()
            .map(|f| {
                let at = self.at(&f);
                let f = f.into_inner();
                let interface = self.interface(f.interface.as_ref())?;
                Ok(Component {
                    at: self.at(&f.name),
                    name: f.name.into_inner(),
                    fmu: dir.join(&f.path),
                    parameters: self.parameters(f.parameters),
                    connectors: Vec::new(),
                    interface,
                }
                .with_table_at(at))
            })
            .collect::<Result<Vec<_>>>()?;
        let connections = file
            .connections
            .iter()
            .map(|c| {
                let (from, to) = (
                    self.var_ref(&c.get_ref().from)?,
                    self.var_ref(&c.get_ref().to)?,
                );
                Ok(Located {
                    value: Connection {
                        from: from.value,
                        to: to.value,
                    },
                    at: self.at(c),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        self.system(
            file.description,
            experiment,
            components,
            connections,
            &file.record,
        )
    }

    fn v1(&self, text: &str) -> Result<System> {
        let file: FileV1 = self.toml(text)?;
        let dir = self.path.parent().unwrap_or(Path::new(""));
        let experiment = self.experiment(file.start, &file.step, &file.stop)?;
        let component = |name: &str, path: &Spanned<String>, parameters: Parameters| Component {
            name: name.to_owned(),
            fmu: dir.join(path.get_ref()),
            parameters: self.parameters(parameters),
            connectors: Vec::new(),
            interface: Interface::CoSimulation,
            at: self.at(path),
        };
        let components = vec![
            component(PLANT, &file.plant, file.parameters.plant),
            component(CONTROLLER, &file.controller, file.parameters.controller),
        ];
        let connections = match &file.connections {
            None => default_coupling()
                .into_iter()
                .map(|value| Located {
                    value,
                    at: Location::default(),
                })
                .collect(),
            Some(list) => list
                .iter()
                .map(|c| {
                    let at = self.at(c);
                    Connection::parse(c.get_ref())
                        .map(|value| Located { value, at })
                        .map_err(|m| self.error(at, m))
                })
                .collect::<Result<Vec<_>>>()?,
        };
        self.system(
            file.description,
            experiment,
            components,
            connections,
            &file.record,
        )
    }

    /// The [`System`] of this file (both formats), with its record list.
    fn system(
        &self,
        description: Option<String>,
        experiment: Experiment,
        components: Vec<Component>,
        connections: Vec<Located<Connection>>,
        record: &Record,
    ) -> Result<System> {
        Ok(System {
            path: self.path.to_path_buf(),
            description,
            experiment,
            components,
            connections,
            outputs: self.outputs(record)?,
            unpacked: None,
        })
    }
}

impl Component {
    /// An instance without a usable name location is placed at its `[[fmu]]` table.
    fn with_table_at(mut self, at: Location) -> Component {
        if self.at.line == 0 {
            self.at = at;
        }
        self
    }
}

impl System {
    /// Reads a scenario file (TOML, format 2 or 1) and [checks](System::check) it; an
    /// `.ssp` or `.ssd` file is read by [`crate::ssp::load`] (its step from the file).
    pub fn load(path: &Path) -> Result<System> {
        if crate::ssp::is_ssp(path) {
            return crate::ssp::load(path, &crate::ssp::Options::default());
        }
        let text = std::fs::read_to_string(path).map_err(io_error(|| {
            format!("cannot read scenario {}", path.display())
        }))?;
        System::parse(&text, path)
    }

    /// [`System::load`] from a string; `path` names the file in messages and relative FMU
    /// paths are resolved against its folder.
    pub fn parse(text: &str, path: &Path) -> Result<System> {
        let system = if is_format_1(text) {
            let converted = format_1_as_toml(text);
            let reader = Reader {
                path,
                lines: Lines { text: &converted },
            };
            reader.syntax(&converted)?;
            reader.v1(&converted)?
        } else {
            let reader = Reader {
                path,
                lines: Lines { text },
            };
            let version = reader.syntax(text)?;
            match version.format {
                None => {
                    return Err(reader.error(
                        Location { line: 1, column: 1 },
                        format!(
                            "missing `format = {FORMAT_VERSION}` (the scenario format version)"
                        ),
                    ))
                }
                Some(v) if v.get_ref().as_integer() == Some(FORMAT_VERSION) => reader.v2(text)?,
                Some(v) => {
                    let at = reader.at(&v);
                    let shown = match v.get_ref() {
                        toml::Value::Integer(n) => n.to_string(),
                        toml::Value::Float(x) => x.to_string(),
                        toml::Value::String(s) => format!("{s:?}"),
                        other => format!("({})", other.type_str()),
                    };
                    return Err(reader.error(
                        at,
                        format!(
                            "unsupported format version {shown}: this cosim reads format = {FORMAT_VERSION} (and {FORMAT_1}, as the first line)"
                        ),
                    ));
                }
            }
        };
        system.check()?;
        Ok(system)
    }

    /// The FMU archive of component `name`.
    pub fn fmu_of(&self, name: &str) -> Option<&PathBuf> {
        self.component(name).map(|c| &c.fmu)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
# a comment
format = 2   # version
description = "test \"quoted\""
connections = [
    { from = "plant.x_p", to = "controller.x_p" },
    { from = "controller.i_v", to = "gain.u" },
    { from = "gain.y", to = "plant.i_v[1]" },
]

[experiment]
step = 1e-3
stop = 1

[[fmu]]
name = "plant"
path = "../dist/HydraulicServo.fmu"
parameters = { m_load = 60, x_0 = 0.1 }

[[fmu]]
name = "controller"
path = "../dist/JointSpaceController.fmu"
[fmu.parameters]
reference = "quintic"
omega = 31.41592653589793
leakage_compensation = false
flow_velocity = 2

[[fmu]]
name = "gain"
path = "/abs/Gain.fmu"

[record]
outputs = [
    "plant.x_p",   # first
    "controller.e",
]
"#;

    fn parse(text: &str) -> Result<System> {
        System::parse(text, Path::new("scenarios/t.toml"))
    }

    fn message(text: &str) -> String {
        parse(text).err().map(|e| e.to_string()).unwrap_or_default()
    }

    #[test]
    fn parses_a_full_scenario() {
        let s = parse(GOOD).unwrap();
        assert_eq!(s.description.as_deref(), Some("test \"quoted\""));
        let names: Vec<&str> = s.components.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["plant", "controller", "gain"]);
        assert_eq!(
            s.components[0].fmu,
            Path::new("scenarios/../dist/HydraulicServo.fmu")
        );
        assert_eq!(s.components[2].fmu, Path::new("/abs/Gain.fmu"));
        assert_eq!(
            s.components[0].at,
            Location {
                line: 16,
                column: 8
            }
        );
        assert_eq!(
            s.experiment,
            Experiment {
                start: 0.0,
                step: 1e-3,
                stop: 1.0
            }
        );
        assert_eq!(
            s.components[0].parameters,
            vec![
                Parameter {
                    name: "m_load".into(),
                    value: Value::Integer(60),
                    at: Location {
                        line: 18,
                        column: 16
                    }
                },
                Parameter {
                    name: "x_0".into(),
                    value: Value::Real(0.1),
                    at: Location {
                        line: 18,
                        column: 29
                    }
                },
            ]
        );
        let c = &s.components[1].parameters;
        assert_eq!(c[0].value, Value::Enum("quintic".into()));
        assert_eq!(c[1].value, Value::Real(std::f64::consts::PI * 10.0));
        assert_eq!(c[2].value, Value::Boolean(false));
        assert_eq!((c[3].value.clone(), c[3].at.line), (Value::Integer(2), 27));
        let outputs: Vec<(String, usize)> = s
            .outputs
            .iter()
            .map(|o| (o.value.to_string(), o.at.line))
            .collect();
        assert_eq!(
            outputs,
            vec![("plant.x_p".into(), 35), ("controller.e".into(), 36)]
        );
        let connections: Vec<(String, usize)> = s
            .connections
            .iter()
            .map(|c| (c.value.to_string(), c.at.line))
            .collect();
        assert_eq!(connections[2], ("gain.y -> plant.i_v[1]".into(), 8));
        assert_eq!(s.connections[2].value.to.variable, "i_v[1]");
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let cases: &[(&str, &str, &str)] = &[
            ("stop = 1", "stop = 1\nfoo = 2", "scenarios/t.toml:14:1: unknown field `foo`, expected one of `start`, `step`, `stop`"),
            ("format = 2", "format = 3", "scenarios/t.toml:3:10: unsupported format version 3"),
            ("format = 2", "format = \"2\"", "scenarios/t.toml:3:10: unsupported format version \"2\""),
            ("step = 1e-3", "step = 1e-3x", "scenarios/t.toml:12:"),
            ("step = 1e-3", "step = \"fast\"", "scenarios/t.toml:12:8: invalid type: string \"fast\", expected f64"),
            ("m_load = 60", "m_load = [60]", "scenarios/t.toml:18:25: invalid type: sequence, expected a parameter value"),
            ("[[fmu]]\nname = \"gain\"", "[[fmu]]\nnam = \"gain\"", "scenarios/t.toml:30:1: unknown field `nam`"),
            ("name = \"gain\"", "name = \"ga.in\"", "scenarios/t.toml:30:8: the instance name \"ga.in\" must be non-empty"),
            ("name = \"gain\"", "name = \"plant\"", "scenarios/t.toml:30:8: two FMU instances are named \"plant\" (the first on line 16)"),
            ("[record]", "[recrod]", "scenarios/t.toml:33:2: unknown field `recrod`"),
            ("\"plant.x_p\",   # first", "\"x_p\",", "scenarios/t.toml:35:5: \"x_p\" is not of the form slave.variable"),
            ("to = \"gain.u\"", "to = \"gian.u\"", "scenarios/t.toml:7:5: connection to gian.u: no FMU instance named \"gian\" (instances: plant, controller, gain)"),
            ("stop = 1", "stop = 1.0005", "scenarios/t.toml:13:8: invalid experiment"),
            ("stop = 1", "", "scenarios/t.toml:11:1: missing field `stop`"),
        ];
        for (from, to, expected) in cases {
            assert!(GOOD.contains(from), "{from}");
            let m = message(&GOOD.replacen(from, to, 1));
            assert!(
                m.starts_with(expected),
                "{to:?}: got {m:?}, expected {expected:?}"
            );
        }
        assert!(message(&GOOD.replacen("format = 2   # version\n", "", 1))
            .starts_with("scenarios/t.toml:1:1: missing `format = 2`"));
        assert!(message("format = 2\ndescription = \"a\n").starts_with("scenarios/t.toml:2:"));
        assert!(message("").contains("missing `format = 2`"));
    }

    const V1: &str = r#"
# format 1: the FMUs' paths and their parameter tables share names
format = 1   # version
plant = "../dist/HydraulicServo.fmu"
controller = "../dist/JointSpaceController.fmu"
step = 1e-3
stop = 1

[plant]   # the plant's parameters
m_load = 60

[ controller ]
reference = "quintic"

[record]
outputs = ["plant.x_p", "controller.e"]
"#;

    #[test]
    fn format_1_is_still_read() {
        let s = parse(V1).unwrap();
        let names: Vec<&str> = s.components.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["plant", "controller"]);
        assert_eq!(s.components[0].parameters[0].name, "m_load");
        assert_eq!(s.components[0].parameters[0].at.line, 10);
        assert_eq!(
            s.components[1].parameters[0].value,
            Value::Enum("quintic".into())
        );
        let connections: Vec<String> = s.connections.iter().map(|c| c.value.to_string()).collect();
        assert_eq!(
            connections,
            [
                "plant.x_p -> controller.x_p",
                "plant.v_p -> controller.v_p",
                "controller.i_v -> plant.i_v"
            ]
        );
        assert!(message(&V1.replacen("stop = 1", "stop = 1\nfoo = 2", 1))
            .starts_with("scenarios/t.toml:8:1: unknown field `foo`"));
        let with_links = V1.replacen(
            "stop = 1",
            "stop = 1\nconnections = [\"plant.x_p -> controller.x_p\", \"x\"]",
            1,
        );
        assert!(message(&with_links).starts_with(
            "scenarios/t.toml:8:47: \"x\" is not of the form slave.output -> slave.input"
        ));
        assert_eq!(
            parse(&with_links.replacen(", \"x\"", "", 1))
                .unwrap()
                .connections
                .len(),
            1
        );
    }
}
