//! Scenario files: a small, versioned subset of TOML, parsed by hand. The format is
//! documented in `scenarios/README.md`; in short:
//!
//! ```toml
//! format = 1                                   # required, first key
//! description = "Fig. 8 of the paper"          # optional
//! plant = "../dist/HydraulicServo.fmu"         # relative to this file's folder
//! controller = "../dist/JointSpaceController.fmu"
//! start = 0                                    # s, optional (default 0)
//! step = 1e-3                                  # s, communication step
//! stop = 1.0                                   # s
//! connections = ["plant.x_p -> controller.x_p"]  # optional (default: the closed loop)
//!
//! [plant]                                      # parameters set before initialization
//! m_load = 60
//!
//! [controller]
//! reference = "quintic"                        # enumeration item by name
//! leakage_compensation = false
//!
//! [record]
//! outputs = ["plant.x_p", "controller.e"]
//! ```

use std::path::{Path, PathBuf};

use crate::error::{io_error, Error, Result};
use crate::master::{
    default_coupling, CoSimulation, Connection, Experiment, RunOptions, RunResult, VarRef,
    CONTROLLER, PLANT,
};
use crate::{Slave, Value};

/// The format version this crate reads.
pub const FORMAT_VERSION: i64 = 1;

/// The tables a scenario may have.
const TABLES: [&str; 3] = [PLANT, CONTROLLER, "record"];

/// A value with the (1-based) line it was written on.
#[derive(Clone, Debug, PartialEq)]
pub struct Located<T> {
    pub value: T,
    pub line: usize,
}

/// One `name = value` line of `[plant]` or `[controller]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    pub name: String,
    pub value: Value,
    pub line: usize,
}

/// A parsed scenario file.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// The file (for messages); FMU paths are resolved against its folder.
    pub path: PathBuf,
    pub description: Option<String>,
    /// The plant archive, resolved against the scenario's folder.
    pub plant: PathBuf,
    /// The controller archive, resolved against the scenario's folder.
    pub controller: PathBuf,
    pub experiment: Experiment,
    pub plant_parameters: Vec<Parameter>,
    pub controller_parameters: Vec<Parameter>,
    /// The couplings, in the order they are applied ([`default_coupling`] if not given).
    pub connections: Vec<Located<Connection>>,
    /// The recorded variables, in column order.
    pub outputs: Vec<Located<VarRef>>,
}

/// A parsed right-hand side.
#[derive(Clone, Debug, PartialEq)]
enum Raw {
    Integer(i64),
    Float(f64),
    Str(String),
    Bool(bool),
    Array(Vec<Located<Raw>>),
}

impl Raw {
    fn kind(&self) -> &'static str {
        match self {
            Raw::Integer(_) => "an integer",
            Raw::Float(_) => "a number",
            Raw::Str(_) => "a string",
            Raw::Bool(_) => "a Boolean",
            Raw::Array(_) => "an array",
        }
    }
}

/// One `key = value` with the table it is in.
#[derive(Debug)]
struct Entry {
    table: Option<String>,
    key: String,
    value: Raw,
    line: usize,
}

struct Parser<'a> {
    chars: Vec<char>,
    pos: usize,
    line: usize,
    path: &'a Path,
}

fn is_bare_key(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_' || c == '-'
}

impl Parser<'_> {
    fn error(&self, line: usize, message: impl Into<String>) -> Error {
        Error::Scenario {
            path: self.path.to_path_buf(),
            line,
            message: message.into(),
        }
    }

    fn peek(&self) -> Option<char> {
        self.chars.get(self.pos).copied()
    }

    fn bump(&mut self) -> Option<char> {
        let c = self.peek()?;
        self.pos += 1;
        if c == '\n' {
            self.line += 1;
        }
        Some(c)
    }

    /// Spaces and tabs (and a `\r` before `\n`).
    fn skip_blanks(&mut self) {
        while let Some(c) = self.peek() {
            if c == ' ' || c == '\t' || (c == '\r' && self.chars.get(self.pos + 1) == Some(&'\n'))
            {
                self.pos += 1;
            } else {
                break;
            }
        }
    }

    fn skip_comment(&mut self) {
        if self.peek() == Some('#') {
            while let Some(c) = self.peek() {
                if c == '\n' {
                    break;
                }
                self.pos += 1;
            }
        }
    }

    /// Blanks, comments and newlines (inside arrays).
    fn skip_space(&mut self) {
        loop {
            self.skip_blanks();
            self.skip_comment();
            if self.peek() == Some('\n') {
                self.bump();
            } else {
                break;
            }
        }
    }

    /// The rest of the line must be blank or a comment.
    fn end_of_line(&mut self, what: &str) -> Result<()> {
        self.skip_blanks();
        self.skip_comment();
        match self.peek() {
            None => Ok(()),
            Some('\n') => {
                self.bump();
                Ok(())
            }
            Some(c) => Err(self.error(self.line, format!("unexpected {c:?} after {what}"))),
        }
    }

    fn parse(&mut self) -> Result<Vec<Entry>> {
        let mut entries = Vec::new();
        let mut table: Option<String> = None;
        let mut tables_seen: Vec<String> = Vec::new();
        loop {
            self.skip_blanks();
            self.skip_comment();
            match self.peek() {
                None => return Ok(entries),
                Some('\n') => {
                    self.bump();
                }
                Some('[') => {
                    let line = self.line;
                    self.bump();
                    self.skip_blanks();
                    let name = self.key()?;
                    self.skip_blanks();
                    if self.bump() != Some(']') {
                        return Err(self.error(line, "a table header is [name]"));
                    }
                    if !TABLES.contains(&name.as_str()) {
                        return Err(self.error(
                            line,
                            format!("unknown table [{name}] (tables: [plant], [controller], [record])"),
                        ));
                    }
                    if tables_seen.contains(&name) {
                        return Err(self.error(line, format!("table [{name}] appears twice")));
                    }
                    tables_seen.push(name.clone());
                    table = Some(name);
                    self.end_of_line("the table header")?;
                }
                Some(_) => {
                    let line = self.line;
                    let key = self.key()?;
                    self.skip_blanks();
                    if self.bump() != Some('=') {
                        return Err(self.error(line, format!("expected `=` after the key {key:?}")));
                    }
                    self.skip_blanks();
                    let value = self.value(true)?;
                    self.end_of_line("the value")?;
                    entries.push(Entry {
                        table: table.clone(),
                        key,
                        value,
                        line,
                    });
                }
            }
        }
    }

    /// A bare key (`A-Za-z0-9_-`) or a quoted one.
    fn key(&mut self) -> Result<String> {
        if self.peek() == Some('"') {
            return self.string();
        }
        let start = self.pos;
        while self.peek().is_some_and(is_bare_key) {
            self.pos += 1;
        }
        if start == self.pos {
            let found = self.peek().map_or("the end of the file".to_owned(), |c| format!("{c:?}"));
            return Err(self.error(self.line, format!("expected a key, found {found}")));
        }
        Ok(self.chars[start..self.pos].iter().collect())
    }

    fn string(&mut self) -> Result<String> {
        let line = self.line;
        self.bump(); // the opening quote
        let mut s = String::new();
        loop {
            match self.bump() {
                None | Some('\n') => return Err(self.error(line, "unterminated string")),
                Some('"') => return Ok(s),
                Some('\\') => match self.bump() {
                    Some('"') => s.push('"'),
                    Some('\\') => s.push('\\'),
                    Some('n') => s.push('\n'),
                    Some('t') => s.push('\t'),
                    other => {
                        let what = other.map_or("end of file".to_owned(), |c| format!("\\{c}"));
                        return Err(self.error(
                            line,
                            format!("unsupported escape {what} (only \\\" \\\\ \\n \\t)"),
                        ));
                    }
                },
                Some(c) => s.push(c),
            }
        }
    }

    fn value(&mut self, top: bool) -> Result<Raw> {
        let line = self.line;
        match self.peek() {
            Some('"') => self.string().map(Raw::Str),
            Some('[') => {
                if !top {
                    return Err(self.error(line, "nested arrays are not supported"));
                }
                self.bump();
                let mut items = Vec::new();
                loop {
                    self.skip_space();
                    if self.peek() == Some(']') {
                        self.bump();
                        return Ok(Raw::Array(items));
                    }
                    let item_line = self.line;
                    let value = self.value(false)?;
                    items.push(Located {
                        value,
                        line: item_line,
                    });
                    self.skip_space();
                    match self.bump() {
                        Some(',') => {}
                        Some(']') => return Ok(Raw::Array(items)),
                        Some(c) => {
                            return Err(self.error(
                                self.line,
                                format!("expected `,` or `]` in the array, found {c:?}"),
                            ))
                        }
                        None => return Err(self.error(line, "unterminated array")),
                    }
                }
            }
            None | Some('\n') | Some('#') => Err(self.error(line, "missing value after `=`")),
            Some(_) => {
                let start = self.pos;
                while self
                    .peek()
                    .is_some_and(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.' | '_'))
                {
                    self.pos += 1;
                }
                let token: String = self.chars[start..self.pos].iter().collect();
                parse_scalar(&token).ok_or_else(|| {
                    let shown = if token.is_empty() {
                        self.peek().map(String::from).unwrap_or_default()
                    } else {
                        token.clone()
                    };
                    self.error(
                        line,
                        format!(
                            "bad value {shown:?}: expected a number, a \"string\", true or false"
                        ),
                    )
                })
            }
        }
    }
}

/// A number (`60`, `-2`, `1e-3`, `0.5`, `3.2E+5`) or `true`/`false`.
fn parse_scalar(token: &str) -> Option<Raw> {
    match token {
        "true" => return Some(Raw::Bool(true)),
        "false" => return Some(Raw::Bool(false)),
        _ => {}
    }
    let digits = token.strip_prefix(['+', '-']).unwrap_or(token);
    if !digits.is_empty() && digits.chars().all(|c| c.is_ascii_digit()) {
        return token.parse::<i64>().ok().map(Raw::Integer);
    }
    // Decimal: digits [. digits] [e [+-] digits]; no inf/nan, no leading or trailing dot.
    let (mantissa, exponent) = match digits.find(['e', 'E']) {
        Some(i) => (&digits[..i], Some(&digits[i + 1..])),
        None => (digits, None),
    };
    let (int, frac) = match mantissa.split_once('.') {
        Some((i, f)) => (i, Some(f)),
        None => (mantissa, None),
    };
    let all_digits = |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_digit());
    let ok = all_digits(int)
        && frac.is_none_or(all_digits)
        && exponent.is_none_or(|e| all_digits(e.strip_prefix(['+', '-']).unwrap_or(e)))
        && (frac.is_some() || exponent.is_some());
    if !ok {
        return None;
    }
    token.parse::<f64>().ok().filter(|x| x.is_finite()).map(Raw::Float)
}

fn number(raw: &Raw) -> Option<f64> {
    match raw {
        Raw::Integer(n) => Some(*n as f64),
        Raw::Float(x) => Some(*x),
        _ => None,
    }
}

impl Scenario {
    /// Reads and parses a scenario file.
    pub fn load(path: &Path) -> Result<Scenario> {
        let text = std::fs::read_to_string(path)
            .map_err(io_error(|| format!("cannot read scenario {}", path.display())))?;
        Scenario::parse(&text, path)
    }

    /// Parses scenario text; `path` is where it comes from (for messages and to resolve
    /// the FMU paths against its folder).
    pub fn parse(text: &str, path: &Path) -> Result<Scenario> {
        let mut parser = Parser {
            chars: text.chars().collect(),
            pos: 0,
            line: 1,
            path,
        };
        let entries = parser.parse()?;
        let err = |line: usize, message: String| Error::Scenario {
            path: path.to_path_buf(),
            line,
            message,
        };

        // `format` first, so a file of another version is told so before anything else.
        match entries.first() {
            Some(Entry { table: None, key, value, line }) if key == "format" => match value {
                Raw::Integer(FORMAT_VERSION) => {}
                other => {
                    let shown = match other {
                        Raw::Integer(n) => n.to_string(),
                        Raw::Float(x) => x.to_string(),
                        Raw::Str(s) => format!("{s:?}"),
                        o => o.kind().to_owned(),
                    };
                    return Err(err(
                        *line,
                        format!(
                            "unsupported format version {shown}: this cosim reads format = {FORMAT_VERSION}"
                        ),
                    ));
                }
            },
            Some(e) => {
                return Err(err(
                    e.line,
                    "the first key must be `format = 1` (the scenario format version)".into(),
                ))
            }
            None => {
                return Err(err(0, "empty scenario: expected `format = 1` and the experiment".into()))
            }
        }

        let dir = path.parent().unwrap_or(Path::new(""));
        let mut seen: Vec<(Option<String>, String, usize)> = Vec::new();
        let mut description = None;
        let (mut plant, mut controller) = (None, None);
        let (mut start, mut step, mut stop) = (None, None, None);
        let mut connections = None;
        let mut outputs = None;
        let mut plant_parameters = Vec::new();
        let mut controller_parameters = Vec::new();

        for e in &entries[1..] {
            if let Some((_, _, first)) =
                seen.iter().find(|(t, k, _)| *t == e.table && *k == e.key)
            {
                return Err(err(
                    e.line,
                    format!("{:?} is given twice (first on line {first})", e.key),
                ));
            }
            seen.push((e.table.clone(), e.key.clone(), e.line));
            let expect_string = |what: &str| match &e.value {
                Raw::Str(s) => Ok(s.clone()),
                other => Err(err(
                    e.line,
                    format!("{what} must be a \"string\", found {}", other.kind()),
                )),
            };
            let expect_number = |what: &str| {
                number(&e.value).ok_or_else(|| {
                    err(e.line, format!("{what} must be a number, found {}", e.value.kind()))
                })
            };
            let expect_strings = |what: &str| match &e.value {
                Raw::Array(items) => items
                    .iter()
                    .map(|item| match &item.value {
                        Raw::Str(s) => Ok((s.clone(), item.line)),
                        other => Err(err(
                            item.line,
                            format!("{what} must hold \"strings\", found {}", other.kind()),
                        )),
                    })
                    .collect::<Result<Vec<_>>>(),
                other => Err(err(
                    e.line,
                    format!("{what} must be an array of \"strings\", found {}", other.kind()),
                )),
            };
            match (e.table.as_deref(), e.key.as_str()) {
                (None, "format") => {
                    return Err(err(e.line, "`format` must be the first key".into()))
                }
                (None, "description") => description = Some(expect_string("description")?),
                (None, "plant") => plant = Some(dir.join(expect_string("plant")?)),
                (None, "controller") => controller = Some(dir.join(expect_string("controller")?)),
                (None, "start") => start = Some((expect_number("start")?, e.line)),
                (None, "step") => step = Some((expect_number("step")?, e.line)),
                (None, "stop") => stop = Some((expect_number("stop")?, e.line)),
                (None, "connections") => {
                    let mut list = Vec::new();
                    for (text, line) in expect_strings("connections")? {
                        let c = Connection::parse(&text).map_err(|m| err(line, m))?;
                        list.push(Located { value: c, line });
                    }
                    connections = Some(list);
                }
                (None, key) => {
                    return Err(err(
                        e.line,
                        format!(
                            "unknown key {key:?} (top-level keys: format, description, plant, controller, start, step, stop, connections)"
                        ),
                    ))
                }
                (Some(table @ (PLANT | CONTROLLER)), key) => {
                    let value = match &e.value {
                        Raw::Integer(n) => match i32::try_from(*n) {
                            Ok(n) => Value::Integer(n),
                            Err(_) => Value::Real(*n as f64),
                        },
                        Raw::Float(x) => Value::Real(*x),
                        Raw::Str(s) => Value::Enum(s.clone()),
                        Raw::Bool(b) => Value::Boolean(*b),
                        Raw::Array(_) => {
                            return Err(err(
                                e.line,
                                format!("[{table}] {key}: a parameter value is a number, an \"enumeration item\" or true/false, not an array"),
                            ))
                        }
                    };
                    let p = Parameter {
                        name: key.to_owned(),
                        value,
                        line: e.line,
                    };
                    if table == PLANT {
                        plant_parameters.push(p);
                    } else {
                        controller_parameters.push(p);
                    }
                }
                (Some("record"), "outputs") => {
                    let mut list = Vec::new();
                    for (text, line) in expect_strings("outputs")? {
                        let r = VarRef::parse(&text).map_err(|m| err(line, m))?;
                        if r.slave != PLANT && r.slave != CONTROLLER {
                            return Err(err(
                                line,
                                format!("{text:?}: the FMU must be `plant` or `controller`"),
                            ));
                        }
                        list.push(Located { value: r, line });
                    }
                    outputs = Some(list);
                }
                (Some("record"), key) => {
                    return Err(err(
                        e.line,
                        format!("unknown key {key:?} in [record] (expected `outputs`)"),
                    ))
                }
                (Some(table), _) => {
                    return Err(err(
                        e.line,
                        format!("unknown table [{table}] (tables: [plant], [controller], [record])"),
                    ))
                }
            }
        }

        let missing = |what: &str| err(0, format!("missing top-level key `{what}`"));
        let plant = plant.ok_or_else(|| missing("plant"))?;
        let controller = controller.ok_or_else(|| missing("controller"))?;
        let (step, step_line) = step.ok_or_else(|| missing("step"))?;
        let (stop, stop_line) = stop.ok_or_else(|| missing("stop"))?;
        let (start, _) = start.unwrap_or((0.0, 0));
        let experiment = Experiment { start, step, stop };
        if let Err(Error::Experiment { message }) = experiment.steps() {
            let line = if step <= 0.0 { step_line } else { stop_line };
            return Err(err(line, format!("invalid experiment: {message}")));
        }
        let connections = connections.unwrap_or_else(|| {
            default_coupling()
                .into_iter()
                .map(|value| Located { value, line: 0 })
                .collect()
        });
        let outputs = outputs.ok_or_else(|| {
            err(0, "missing [record] outputs = [\"plant.x_p\", ...]".into())
        })?;
        if outputs.is_empty() {
            return Err(err(0, "[record] outputs is empty".into()));
        }
        Ok(Scenario {
            path: path.to_path_buf(),
            description,
            plant,
            controller,
            experiment,
            plant_parameters,
            controller_parameters,
            connections,
            outputs,
        })
    }

    fn at_line(&self, line: usize) -> impl FnOnce(Error) -> Error + '_ {
        move |source| {
            if line == 0 {
                source
            } else {
                Error::ScenarioLine {
                    path: self.path.clone(),
                    line,
                    source: Box::new(source),
                }
            }
        }
    }

    /// Opens both FMUs (`plant`, then `controller`: the stepping order), sets the
    /// parameters and resolves connections and outputs. Errors name the scenario line.
    pub fn instantiate(&self) -> Result<CoSimulation> {
        let plant = Slave::open(PLANT, &self.plant)?;
        let controller = Slave::open(CONTROLLER, &self.controller)?;
        for (slave, parameters) in [
            (&plant, &self.plant_parameters),
            (&controller, &self.controller_parameters),
        ] {
            for p in parameters {
                slave.set(&p.name, &p.value).map_err(self.at_line(p.line))?;
            }
        }
        let slave = |name: &str| if name == PLANT { &plant } else { &controller };
        for c in &self.connections {
            let context = format!("in connection {}", c.value);
            for r in [&c.value.from, &c.value.to] {
                if r.slave != PLANT && r.slave != CONTROLLER {
                    return Err(self.at_line(c.line)(Error::UnknownSlave {
                        name: r.slave.clone(),
                        known: vec![PLANT.into(), CONTROLLER.into()],
                    }));
                }
                slave(&r.slave)
                    .variable_for(&r.variable, &context)
                    .map_err(self.at_line(c.line))?;
            }
        }
        for o in &self.outputs {
            slave(&o.value.slave)
                .variable_for(&o.value.variable, "in the record list")
                .map_err(self.at_line(o.line))?;
        }
        let connections: Vec<Connection> =
            self.connections.iter().map(|c| c.value.clone()).collect();
        let outputs: Vec<VarRef> = self.outputs.iter().map(|o| o.value.clone()).collect();
        CoSimulation::new(vec![plant, controller], &connections, &outputs)
    }

    /// [`Scenario::instantiate`], then [`CoSimulation::run`].
    pub fn run(&self, options: &RunOptions) -> Result<RunResult> {
        self.instantiate()?.run(&self.experiment, options)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
# a comment
format = 1   # version
description = "test \"quoted\""
plant = "../dist/HydraulicServo.fmu"
controller = "../dist/JointSpaceController.fmu"
step = 1e-3
stop = 1

[plant]
m_load = 60
x_0 = 0.1

[controller]
reference = "quintic"
omega = 31.41592653589793
leakage_compensation = false
flow_velocity = 2

[record]
outputs = [
    "plant.x_p",   # first
    "controller.e",
]
"#;

    fn parse(text: &str) -> Result<Scenario> {
        Scenario::parse(text, Path::new("scenarios/t.toml"))
    }

    fn message(text: &str) -> String {
        parse(text).err().map(|e| e.to_string()).unwrap_or_default()
    }

    #[test]
    fn parses_a_full_scenario() {
        let s = parse(GOOD).unwrap();
        assert_eq!(s.description.as_deref(), Some("test \"quoted\""));
        assert_eq!(s.plant, Path::new("scenarios/../dist/HydraulicServo.fmu"));
        assert_eq!(s.experiment, Experiment { start: 0.0, step: 1e-3, stop: 1.0 });
        assert_eq!(
            s.plant_parameters,
            vec![
                Parameter { name: "m_load".into(), value: Value::Integer(60), line: 11 },
                Parameter { name: "x_0".into(), value: Value::Real(0.1), line: 12 },
            ]
        );
        assert_eq!(s.controller_parameters[0].value, Value::Enum("quintic".into()));
        assert_eq!(s.controller_parameters[1].value, Value::Real(std::f64::consts::PI * 10.0));
        assert_eq!(s.controller_parameters[2].value, Value::Boolean(false));
        assert_eq!(s.controller_parameters[3].value, Value::Integer(2));
        let outputs: Vec<(String, usize)> =
            s.outputs.iter().map(|o| (o.value.to_string(), o.line)).collect();
        assert_eq!(outputs, vec![("plant.x_p".into(), 22), ("controller.e".into(), 23)]);
        assert_eq!(s.connections.len(), 3);
        assert_eq!(s.connections[2].value.to_string(), "controller.i_v -> plant.i_v");
    }

    #[test]
    fn errors_name_the_line() {
        let cases: [(&str, &str, &str); 12] = [
            ("stop = 1", "stop = 1\nfoo = 2", "scenarios/t.toml:9: unknown key \"foo\""),
            ("format = 1", "format = 2", "scenarios/t.toml:3: unsupported format version 2"),
            ("format = 1", "format = \"1\"", "scenarios/t.toml:3: unsupported format version \"1\""),
            ("step = 1e-3", "step = 1e-3x", "scenarios/t.toml:7: bad value \"1e-3x\""),
            ("step = 1e-3", "step = \"fast\"", "scenarios/t.toml:7: step must be a number"),
            ("m_load = 60", "m_load = [60]", "scenarios/t.toml:11: [plant] m_load: a parameter value"),
            ("m_load = 60", "m_load = 6O", "scenarios/t.toml:11: bad value \"6O\""),
            ("x_0 = 0.1", "x_0 = .1", "scenarios/t.toml:12: bad value"),
            ("[controller]", "[controler]", "scenarios/t.toml:14: unknown table [controler]"),
            ("\"controller.e\",", "\"controller.e\" \"x\"", "scenarios/t.toml:23: expected `,` or `]`"),
            ("\"plant.x_p\",", "\"x_p\",", "scenarios/t.toml:22: \"x_p\" is not of the form slave.variable"),
            ("stop = 1", "stop = 1.0005", "scenarios/t.toml:8: invalid experiment"),
        ];
        for (from, to, expected) in cases {
            assert!(GOOD.contains(from), "{from}");
            let text = GOOD.replacen(from, to, 1);
            let m = message(&text);
            assert!(m.starts_with(expected), "{to:?}: got {m:?}, expected {expected:?}");
        }
        assert!(message(&GOOD.replacen("x_0 = 0.1", "m_load = 1", 1))
            .starts_with("scenarios/t.toml:12: \"m_load\" is given twice (first on line 11)"));
        assert!(message(&GOOD.replacen("format = 1   # version\n", "", 1))
            .starts_with("scenarios/t.toml:3: the first key must be `format = 1`"));
        assert!(message(&GOOD.replacen("stop = 1\n", "", 1)).contains("missing top-level key `stop`"));
        assert!(message("format = 1\nplant = \"a\n").starts_with("scenarios/t.toml:2: unterminated string"));
        assert!(message("").contains("empty scenario"));
    }

    #[test]
    fn scalars() {
        assert_eq!(parse_scalar("60"), Some(Raw::Integer(60)));
        assert_eq!(parse_scalar("-2"), Some(Raw::Integer(-2)));
        assert_eq!(parse_scalar("1e-3"), Some(Raw::Float(1e-3)));
        assert_eq!(parse_scalar("3.2E+5"), Some(Raw::Float(3.2e5)));
        assert_eq!(parse_scalar("true"), Some(Raw::Bool(true)));
        for bad in ["inf", "nan", "1.", ".5", "1e", "--1", "1_000", "0x10", "1e999", ""] {
            assert_eq!(parse_scalar(bad), None, "{bad}");
        }
    }
}
