//! The system a co-simulation runs, whatever file it came from: FMU instances (components)
//! with their parameters, the connections between them, the recorded variables and the
//! experiment. The TOML scenario files ([`crate::scenario`]) are one front end, SSP archives
//! ([`crate::ssp`]) the other, building the same [`System`]:
//! `<ssd:Component name source>` → [`Component`] (its `<ssd:Connector>`s → [`Connector`]s,
//! checked against the FMU when it is opened), `<ssd:ParameterBinding>` values →
//! [`Parameter`]s, `<ssd:Connection startElement startConnector endElement endConnector>` → a
//! [`Connection`], `<ssd:DefaultExperiment>` and the project's annotation → the
//! [`Experiment`] and the record list. Every item carries the [`Location`] it was read from,
//! so errors found when the FMUs are opened name the file, line and column.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use model_description::Causality;

use crate::error::{Error, Result};
use crate::master::{CoSimulation, Connection, Culprit, Experiment, RunOptions, RunResult, VarRef};
use crate::slave::{Interface, TempDir, VarType};
use crate::{Slave, Value};

/// Where an item was written: 1-based line and column (0: not known, e.g. a default).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Location {
    pub line: usize,
    pub column: usize,
}

/// A value with the place it was written.
#[derive(Clone, Debug, PartialEq)]
pub struct Located<T> {
    pub value: T,
    pub at: Location,
}

/// One parameter (or input start value) of a component, set after instantiation, before
/// `fmi2EnterInitializationMode`.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    pub name: String,
    pub value: Value,
    pub at: Location,
}

/// What a connector declares its variable to be (SSP's `kind`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConnectorKind {
    Input,
    Output,
    Parameter,
    CalculatedParameter,
}

impl ConnectorKind {
    /// The FMI 2.0 causality of the same name.
    pub fn causality(self) -> Causality {
        match self {
            ConnectorKind::Input => Causality::Input,
            ConnectorKind::Output => Causality::Output,
            ConnectorKind::Parameter => Causality::Parameter,
            ConnectorKind::CalculatedParameter => Causality::CalculatedParameter,
        }
    }

    /// The SSP name (`input`, `output`, `parameter`, `calculatedParameter`).
    pub fn ssp_name(self) -> &'static str {
        match self {
            ConnectorKind::Input => "input",
            ConnectorKind::Output => "output",
            ConnectorKind::Parameter => "parameter",
            ConnectorKind::CalculatedParameter => "calculatedParameter",
        }
    }
}

/// A variable of a component as a front end declares it (an SSP `<ssd:Connector>`): its
/// name, kind and, if given, type. [`System::instantiate`] checks it against the FMU's model
/// description: the variable exists, its causality is the kind, its type is the type (for
/// an Enumeration only that it is one: the type names of an SSD and an FMU need not agree).
#[derive(Clone, Debug, PartialEq)]
pub struct Connector {
    pub name: String,
    pub kind: ConnectorKind,
    /// `None`: the connector gives no type (the FMU's applies).
    pub ty: Option<VarType>,
    pub at: Location,
}

/// A folder a front end unpacked the FMUs into (an SSP archive): removed when the last
/// [`System`] that refers to it drops. Two are equal when they are the same folder.
#[derive(Clone, Debug)]
pub struct Unpacked(pub Arc<TempDir>);

impl PartialEq for Unpacked {
    fn eq(&self, other: &Unpacked) -> bool {
        self.0.path() == other.0.path()
    }
}

/// One FMU instance of the system.
#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    /// The instance name (`plant`): non-empty, no `.` (references are `instance.variable`,
    /// split at the first dot).
    pub name: String,
    /// The `.fmu` archive (resolved: front ends make relative paths absolute or relative to
    /// the working directory).
    pub fmu: PathBuf,
    /// In the order given (and so set).
    pub parameters: Vec<Parameter>,
    /// The variables the front end declares (SSP connectors; none from a TOML file).
    pub connectors: Vec<Connector>,
    /// Co-simulation (the default) or Model Exchange.
    pub interface: Interface,
    pub at: Location,
}

/// A co-simulation system: components in stepping order, connections, the record list and
/// the experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct System {
    /// The file it was read from (for messages).
    pub path: PathBuf,
    pub description: Option<String>,
    pub experiment: Experiment,
    pub components: Vec<Component>,
    /// Output → input couplings (exchanged as the master documents, not in this order).
    pub connections: Vec<Located<Connection>>,
    /// The recorded variables, in column order.
    pub outputs: Vec<Located<VarRef>>,
    /// The folder the components' FMU paths point into, when a front end unpacked them
    /// (an SSP archive); kept as long as the system.
    pub unpacked: Option<Unpacked>,
}

impl System {
    /// The component named `name`.
    pub fn component(&self, name: &str) -> Option<&Component> {
        self.components.iter().find(|c| c.name == name)
    }

    /// An [`Error::Scenario`] at `at` of this system's file.
    pub fn error_at(&self, at: Location, message: impl Into<String>) -> Error {
        Error::Scenario {
            path: self.path.clone(),
            line: at.line,
            column: at.column,
            message: message.into(),
        }
    }

    fn at(&self, at: Location) -> impl FnOnce(Error) -> Error + '_ {
        move |source| {
            if at.line == 0 {
                source
            } else {
                Error::ScenarioLine {
                    path: self.path.clone(),
                    line: at.line,
                    column: at.column,
                    source: Box::new(source),
                }
            }
        }
    }

    /// The checks that need no FMU: instance names (unique, non-empty, without `.`), every
    /// connection and recorded variable names a component, something is recorded. Front
    /// ends call it after building the system.
    pub fn check(&self) -> Result<()> {
        if self.components.is_empty() {
            return Err(self.error_at(
                Location::default(),
                "no FMU: a system needs at least one [[fmu]]",
            ));
        }
        for (i, c) in self.components.iter().enumerate() {
            if c.name.is_empty() || c.name.contains('.') || c.name.contains(char::is_whitespace) {
                return Err(self.error_at(
                    c.at,
                    format!("the instance name {:?} must be non-empty, without `.` and spaces (instance.variable splits at the first dot)", c.name),
                ));
            }
            if let Some(first) = self.components[..i].iter().find(|o| o.name == c.name) {
                let line = first.at.line;
                return Err(self.error_at(
                    c.at,
                    format!(
                        "two FMU instances are named {:?} (the first on line {line})",
                        c.name
                    ),
                ));
            }
        }
        let names: Vec<&str> = self.components.iter().map(|c| c.name.as_str()).collect();
        let known = |r: &VarRef, at: Location, what: &str| {
            if names.contains(&r.slave.as_str()) {
                Ok(())
            } else {
                Err(self.error_at(
                    at,
                    format!(
                        "{what} {r}: no FMU instance named {:?} (instances: {})",
                        r.slave,
                        names.join(", ")
                    ),
                ))
            }
        };
        for c in &self.connections {
            known(&c.value.from, c.at, "connection from")?;
            known(&c.value.to, c.at, "connection to")?;
        }
        for o in &self.outputs {
            known(&o.value, o.at, "recorded variable")?;
        }
        if self.outputs.is_empty() {
            return Err(self.error_at(
                Location::default(),
                "nothing is recorded: [record] outputs is empty",
            ));
        }
        if let Err(Error::Experiment { message }) = self.experiment.steps() {
            return Err(self.error_at(
                Location::default(),
                format!("invalid experiment: {message}"),
            ));
        }
        Ok(())
    }

    /// Opens every component's FMU (in order: the stepping order), sets its parameters and
    /// resolves connections and outputs. Errors name the file, line and column.
    pub fn instantiate(&self) -> Result<CoSimulation> {
        self.instantiate_with(|c| Slave::open_as(&c.name, &c.fmu, c.interface))
    }

    /// [`System::instantiate`] with the slaves made by `open` (called once per component,
    /// in order): `cosim batch` makes them from FMUs it loaded once
    /// ([`LoadedFmu::instantiate`](crate::slave::LoadedFmu::instantiate)).
    pub fn instantiate_with(
        &self,
        mut open: impl FnMut(&Component) -> Result<Slave>,
    ) -> Result<CoSimulation> {
        let mut slaves = Vec::with_capacity(self.components.len());
        for c in &self.components {
            let slave = open(c).map_err(self.at(c.at))?;
            for connector in &c.connectors {
                self.check_connector(&slave, connector)?;
            }
            for p in &c.parameters {
                slave.set(&p.name, &p.value).map_err(self.at(p.at))?;
            }
            slaves.push(slave);
        }
        let slave = |name: &str| slaves.iter().find(|s| s.name() == name);
        let has = |r: &VarRef| slave(&r.slave).is_some_and(|s| s.declaration(&r.variable).is_ok());
        let mut connections: Vec<Located<Connection>> = Vec::with_capacity(self.connections.len());
        for c in &self.connections {
            let expanded = expand_connection(&c.value, has).map_err(|m| self.error_at(c.at, m))?;
            connections.extend(
                expanded
                    .into_iter()
                    .map(|value| Located { value, at: c.at }),
            );
        }
        let mut outputs: Vec<Located<VarRef>> = Vec::with_capacity(self.outputs.len());
        for o in &self.outputs {
            outputs.extend(
                expand_reference(&o.value, has)
                    .into_iter()
                    .map(|value| Located { value, at: o.at }),
            );
        }
        for c in &connections {
            let context = format!("in connection {}", c.value);
            for r in [&c.value.from, &c.value.to] {
                if let Some(s) = slave(&r.slave) {
                    s.variable_for(&r.variable, &context)
                        .map_err(self.at(c.at))?;
                }
            }
        }
        for o in &outputs {
            if let Some(s) = slave(&o.value.slave) {
                s.variable_for(&o.value.variable, "in the record list")
                    .map_err(self.at(o.at))?;
            }
        }
        let plain: Vec<Connection> = connections.iter().map(|c| c.value.clone()).collect();
        let recorded: Vec<VarRef> = outputs.iter().map(|o| o.value.clone()).collect();
        // Connection errors (causality, types, an input driven twice, an algebraic loop)
        // name the connection's line.
        CoSimulation::build(slaves, &plain, &recorded).map_err(|b| {
            let (culprit, e) = *b;
            let at = match culprit {
                Culprit::Connection(i) => connections.get(i).map(|c| c.at),
                Culprit::Record(i) => outputs.get(i).map(|o| o.at),
                Culprit::None => None,
            };
            self.at(at.unwrap_or_default())(e)
        })
    }

    /// The connections with whole arrays expanded into their elements ([`expand_connection`]),
    /// for an FMU set known by `has`; errors name the scenario line.
    pub fn expanded_connections(
        &self,
        has: impl Fn(&VarRef) -> bool,
    ) -> Result<Vec<Located<Connection>>> {
        let mut out = Vec::with_capacity(self.connections.len());
        for c in &self.connections {
            let expanded = expand_connection(&c.value, &has).map_err(|m| self.error_at(c.at, m))?;
            out.extend(
                expanded
                    .into_iter()
                    .map(|value| Located { value, at: c.at }),
            );
        }
        Ok(out)
    }

    /// A declared connector against the FMU's variable of that name.
    fn check_connector(&self, slave: &Slave, connector: &Connector) -> Result<()> {
        let context = format!(
            "connector {}.{} (kind {})",
            slave.name(),
            connector.name,
            connector.kind.ssp_name()
        );
        let v = slave
            .variable_for(&connector.name, &context)
            .map_err(self.at(connector.at))?;
        let problem = if v.causality != connector.kind.causality() {
            Some(format!(
                "the variable's causality is {}",
                v.causality.xml_name()
            ))
        } else {
            match &connector.ty {
                Some(ty) if std::mem::discriminant(ty) != std::mem::discriminant(&v.ty) => {
                    Some(format!(
                        "type mismatch: the connector is a {}, the FMU's variable a {}",
                        ty.describe(),
                        v.ty.describe()
                    ))
                }
                _ => None,
            }
        };
        match problem {
            None => Ok(()),
            Some(p) => Err(self.error_at(
                connector.at,
                format!("{context} of FMU {}: {p}", slave.label()),
            )),
        }
    }

    /// [`System::instantiate`], then [`CoSimulation::run`].
    pub fn run(&self, options: &RunOptions) -> Result<RunResult> {
        self.instantiate()?.run(&self.experiment, options)
    }

    /// The folder relative paths of this system's file are resolved against.
    pub fn folder(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new(""))
    }
}

/// The elements `x[1]` … `x[n]` a reference to a whole array `x` stands for (an FMI 3.0 array
/// or FMI 2.0 structured names), where `has` knows the variables; the reference itself when
/// it names a variable or no array.
pub fn expand_reference(r: &VarRef, has: impl Fn(&VarRef) -> bool) -> Vec<VarRef> {
    if has(r) {
        return vec![r.clone()];
    }
    let element = |k: usize| VarRef {
        slave: r.slave.clone(),
        variable: format!("{}[{k}]", r.variable),
    };
    let n = (1..).take_while(|k| has(&element(*k))).count();
    if n == 0 {
        return vec![r.clone()];
    }
    (1..=n).map(element).collect()
}

/// A connection of two whole arrays as the connections of their elements, pairwise; `Err`
/// when their sizes differ.
pub fn expand_connection(
    c: &Connection,
    has: impl Fn(&VarRef) -> bool,
) -> std::result::Result<Vec<Connection>, String> {
    let (from, to) = (
        expand_reference(&c.from, &has),
        expand_reference(&c.to, &has),
    );
    if from.len() != to.len() {
        return Err(format!(
            "connection {c}: the arrays have {} and {} elements",
            from.len(),
            to.len()
        ));
    }
    Ok(from
        .into_iter()
        .zip(to)
        .map(|(from, to)| Connection { from, to })
        .collect())
}
