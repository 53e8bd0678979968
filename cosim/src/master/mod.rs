//! The fixed-step master for any number of FMUs: connections, recording and the
//! communication loop.
//!
//! # The loop
//!
//! With `N = (stop − start)/step` (an integer, checked) and `t_n = start + n·step` (computed
//! from `n`, never accumulated), for `n = 0, 1, …, N`:
//!
//! 1. **exchange** every connection's value (get the source, set the destination) in
//!    stages along direct feedthrough: a connection is in stage 0 when its source output
//!    depends directly on no connected input (by the `<ModelStructure><Outputs>`; no
//!    `dependencies` attribute means every input), else in one stage more than the
//!    connections driving the inputs it depends on. Stage by stage: one `fmi2Get*` per
//!    (source slave, type), then one `fmi2Set*` per (destination slave, type). With
//!    [`default_coupling`] the plant's `x_p`, `v_p` go to the controller (stage 0), then
//!    the controller's `i_v` — a direct feedthrough output, computed from the inputs just
//!    set — to the plant (stage 1). A cycle of feedthrough (an algebraic loop) is refused
//!    by [`CoSimulation::new`] with an [`Error::Coupling`] naming it;
//! 2. record every requested variable at `t_n` (so `t_0` and the stop time are rows);
//! 3. unless `n = N`, call `fmi2DoStep(t_n, step)` on every slave, in order. All slaves
//!    step from the values of `t_n` (Jacobi type), so this order does not change results.
//!
//! The exchange is planned once ([`CoSimulation::exchange_calls`]): value references in
//! arrays, values in buffers allocated per run; the loop allocates nothing and looks up no
//! name (String connections: the importer copies the strings). [`Timing`] says what of the
//! wall time is measured.
//!
//! Initialization: parameters are set by the caller before [`CoSimulation::run`] (i.e.
//! before `fmi2EnterInitializationMode`); `run` then calls
//! `fmi2SetupExperiment(no tolerance, start, stop)`, `fmi2EnterInitializationMode` and
//! `fmi2ExitInitializationMode` on every slave. Any status other than OK/Warning stops the
//! run with an [`Error::Fmu`] naming the FMU, the call, its last successful time and what
//! it logged. Messages logged along the way (warnings, events) are returned in
//! [`RunResult::log`].

use std::collections::HashMap;
use std::fmt;
use std::io::Write;
use std::time::{Duration, Instant};

use fmi_import::LogRecord;
use model_description::Causality;

mod continuous;
mod exchange;

use continuous::Continuous;
pub use continuous::{
    ContinuousStats, DEFAULT_TOLERANCE, EVENT_TIME_TOLERANCE, MAX_EVENT_ITERATIONS,
};

use exchange::{access_index, Op, Plan};

use crate::error::{Error, Result};
use crate::slave::{Access, Slave};
use crate::table::Table;

/// `slave.variable`, e.g. `plant.x_p`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VarRef {
    pub slave: String,
    pub variable: String,
}

impl VarRef {
    pub fn new(slave: &str, variable: &str) -> VarRef {
        VarRef {
            slave: slave.to_owned(),
            variable: variable.to_owned(),
        }
    }

    /// Parses `slave.variable` (split at the first `.`; the variable name may contain dots).
    pub fn parse(text: &str) -> std::result::Result<VarRef, String> {
        let text = text.trim();
        match text.split_once('.') {
            Some((slave, variable)) if !slave.is_empty() && !variable.is_empty() => {
                Ok(VarRef::new(slave, variable))
            }
            _ => Err(format!(
                "{text:?} is not of the form slave.variable (e.g. plant.x_p)"
            )),
        }
    }
}

impl fmt::Display for VarRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.{}", self.slave, self.variable)
    }
}

/// A coupling: the value of output `from` is set on input `to` at every communication point.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Connection {
    pub from: VarRef,
    pub to: VarRef,
}

impl Connection {
    /// `from = (slave, output)`, `to = (slave, input)`.
    pub fn new(from: (&str, &str), to: (&str, &str)) -> Connection {
        Connection {
            from: VarRef::new(from.0, from.1),
            to: VarRef::new(to.0, to.1),
        }
    }

    /// Parses `slave.output -> slave.input`.
    pub fn parse(text: &str) -> std::result::Result<Connection, String> {
        let Some((from, to)) = text.split_once("->") else {
            return Err(format!(
                "{text:?} is not of the form slave.output -> slave.input"
            ));
        };
        Ok(Connection {
            from: VarRef::parse(from)?,
            to: VarRef::parse(to)?,
        })
    }
}

impl fmt::Display for Connection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} -> {}", self.from, self.to)
    }
}

/// The instance names of the servo loop (and of format-1 scenario files).
pub const PLANT: &str = "plant";
/// See [`PLANT`].
pub const CONTROLLER: &str = "controller";

/// The closed loop of the two FMUs: plant `x_p`, `v_p` → controller `x_p`, `v_p`, then
/// controller `i_v` → plant `i_v` (in this order: `i_v` is computed from the inputs just set).
pub fn default_coupling() -> Vec<Connection> {
    vec![
        Connection::new((PLANT, "x_p"), (CONTROLLER, "x_p")),
        Connection::new((PLANT, "v_p"), (CONTROLLER, "v_p")),
        Connection::new((CONTROLLER, "i_v"), (PLANT, "i_v")),
    ]
}

/// Start time, fixed communication step and stop time (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    pub start: f64,
    pub step: f64,
    pub stop: f64,
}

impl Experiment {
    /// The number of steps `N = (stop − start)/step`; an error unless it is a positive
    /// integer (to 1e-6 of a step).
    pub fn steps(&self) -> Result<u64> {
        let Experiment { start, step, stop } = *self;
        let bad = |message: String| Err(Error::Experiment { message });
        if !(start.is_finite() && step.is_finite() && stop.is_finite()) {
            return bad(format!(
                "start = {start}, step = {step}, stop = {stop} must be finite"
            ));
        }
        if step <= 0.0 {
            return bad(format!("step = {step} s must be positive"));
        }
        if stop <= start {
            return bad(format!("stop = {stop} s must be after start = {start} s"));
        }
        let x = (stop - start) / step;
        let n = x.round();
        if (x - n).abs() > 1e-6 || n < 1.0 {
            return bad(format!(
                "stop − start = {} s is not a whole number of steps of {step} s ({x} steps)",
                stop - start
            ));
        }
        if n > 1e12 {
            return bad(format!("{n} steps are too many"));
        }
        // In range and integral: checked above.
        Ok(n as u64)
    }

    /// `t_n = start + n·step`.
    pub fn time(&self, n: u64) -> f64 {
        self.start + n as f64 * self.step
    }
}

/// How CSV column headers are formed from recorded variables.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NameStyle {
    /// The plain variable name (`x_p`) when no other recorded variable has that name (and it
    /// is not `time`); the qualified name (`plant.x_p`) otherwise. The default.
    #[default]
    PlainWhenUnambiguous,
    /// Always `slave.variable`.
    Qualified,
}

/// When to print progress lines to stderr.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Progress {
    /// At every 10 % once the run is projected to take more than 1 s of wall time.
    #[default]
    Auto,
    /// At every 10 %.
    Always,
    /// Never.
    Never,
}

/// What [`CoSimulation::run`] measures of its wall time ([`RunStats`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Timing {
    /// Each FMU's `fmi2DoStep` and the exchange and recording at the communication points
    /// as a whole ([`RunStats::exchange`]): one clock reading per FMU and one per
    /// communication step. [`SlaveTiming::get_set`] stays zero. The default.
    #[default]
    PerFmu,
    /// Also every `fmi2Get*`/`fmi2Set*` call, per FMU ([`SlaveTiming::get_set`]): two clock
    /// readings per call more (about 30 ns each here), for benchmarks.
    PerCall,
    /// As `PerCall`, and the wall time of every `fmi2DoStep` of every FMU kept
    /// ([`SlaveTiming::steps`]): for the distribution a real-time user needs (worst steps).
    PerStep,
    /// Only the loop as a whole ([`RunStats::simulation`]).
    Off,
}

/// Options of [`CoSimulation::run`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunOptions {
    pub progress: Progress,
    pub names: NameStyle,
    pub timing: Timing,
    /// The relative tolerance of the Model Exchange integration (default
    /// [`DEFAULT_TOLERANCE`]); co-simulation FMUs keep their own.
    pub tolerance: Option<f64>,
    /// Stop at the communication point nearest this time and linearise the system there
    /// ([`RunResult::linearization`]; every FMU must be Model Exchange).
    pub linearize_at: Option<f64>,
    /// Linearise by central differences of the coupled derivatives instead of the chain
    /// rule over directional derivatives (a check of the latter).
    pub linearize_by_differences: bool,
}

/// A message an FMU logged during a run.
#[derive(Clone, Debug, PartialEq)]
pub struct LogEntry {
    /// The master's time at the communication point during or after which it was logged.
    pub time: f64,
    pub slave: String,
    pub record: LogRecord,
}

impl fmt::Display for LogEntry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "t = {} s, {}: [{:?}] {}: {}",
            self.time, self.slave, self.record.status, self.record.category, self.record.message
        )
    }
}

/// Wall time spent per slave.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SlaveTiming {
    pub slave: String,
    /// In `fmi2DoStep` (zero with [`Timing::Off`]).
    pub do_step: Duration,
    /// In `fmi2Get*`/`fmi2Set*` of the connections and the recording (only measured with
    /// [`Timing::PerCall`] and [`Timing::PerStep`]).
    pub get_set: Duration,
    /// Each `fmi2DoStep`'s wall time, in order (only with [`Timing::PerStep`]).
    pub steps: Vec<Duration>,
}

/// Where the wall time of a run went.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunStats {
    /// Communication steps done.
    pub steps: u64,
    /// Setup experiment and initialization mode.
    pub initialization: Duration,
    /// The communication loop (from `t_0` to the stop time).
    pub simulation: Duration,
    /// The exchange of values and the recording at every communication point, all FMUs
    /// together, master included (zero with [`Timing::Off`]).
    pub exchange: Duration,
    /// The integration of the Model Exchange FMUs, their calls included.
    pub integration: Duration,
    pub per_slave: Vec<SlaveTiming>,
    /// The counters of the Model Exchange integration (`None` without ME FMUs).
    pub model_exchange: Option<ContinuousStats>,
}

/// The outcome of a run: the recorded table, the FMUs' messages and timings.
#[derive(Debug)]
pub struct RunResult {
    pub recording: Recording,
    pub log: Vec<LogEntry>,
    pub stats: RunStats,
    /// The closed loop's state-space model at [`RunOptions::linearize_at`] (states
    /// `instance.state`; no inputs or outputs: the system is closed).
    pub linearization: Option<crate::linearize::StateSpace>,
}

/// The recorded variables: a [`Table`] (`time`, then one column per variable, headers per
/// the [`NameStyle`]) plus the qualified name of every column.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    pub table: Table,
    /// `qualified[i]` is the variable of `table.columns[i + 1]`.
    pub qualified: Vec<VarRef>,
}

impl Recording {
    /// The communication points.
    pub fn time(&self) -> &[f64] {
        self.table.column("time").unwrap_or(&[])
    }

    /// A column by header (`x_p`), qualified name (`plant.x_p`) or `time`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        if let Some(c) = self.table.column(name) {
            return Some(c);
        }
        let i = self.qualified.iter().position(|q| q.to_string() == name)?;
        self.table.columns.get(i + 1).map(Vec::as_slice)
    }

    /// [`Recording::column`], or an error listing the columns.
    pub fn require(&self, name: &str) -> Result<&[f64]> {
        self.column(name).ok_or_else(|| Error::Experiment {
            message: format!(
                "{name:?} was not recorded (columns: {})",
                self.table.headers.join(", ")
            ),
        })
    }
}

/// Recorded variables of one slave and access, read with one call.
#[derive(Debug)]
struct Probe {
    slave: usize,
    access: Access,
    vrs: Vec<u32>,
    /// Column index (0 = first recorded variable) of each vr.
    columns: Vec<usize>,
}

/// What an error of [`CoSimulation::build`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Culprit {
    None,
    /// The connection of this index.
    Connection(usize),
    /// The recorded variable of this index.
    Record(usize),
}

/// One resolved connection.
#[derive(Debug)]
struct Link {
    from: (usize, u32),
    to: (usize, u32),
    access: Access,
    /// The exchange stage: 0 when its source depends on no connected input, else one more
    /// than the stages of the connections driving the inputs it depends on directly.
    stage: usize,
}

/// Slaves, connections and the record list, resolved, type-checked and planned.
#[derive(Debug)]
pub struct CoSimulation {
    slaves: Vec<Slave>,
    connections: Vec<Connection>,
    links: Vec<Link>,
    /// The exchange of every connection at the communication points.
    exchange: Plan,
    /// The exchange of the connections between Model Exchange FMUs, at every evaluation
    /// of their derivatives.
    inner_exchange: Plan,
    probes: Vec<Probe>,
    record: Vec<VarRef>,
    /// The largest probe per access (Real, Integer, Boolean, String).
    probe: [usize; 4],
}

/// The inputs (0-based variable indices) output `output` (0-based) depends on directly, by
/// the ModelStructure: `None` for "all of them" (no `dependencies` attribute, or the output
/// is not listed).
fn direct_dependencies(slave: &Slave, output: usize) -> Option<Vec<usize>> {
    let outputs = &slave.model_description().model_structure.outputs;
    let unknown = outputs
        .iter()
        .find(|u| usize::try_from(u.index).is_ok_and(|i| i == output + 1))?;
    let list = unknown.dependencies.as_ref()?;
    Some(
        list.iter()
            .filter_map(|&i| usize::try_from(i).ok()?.checked_sub(1))
            .collect(),
    )
}

/// The stage of every link (see [`Link::stage`]), or the cycle of link indices of an
/// algebraic loop. `preds[b]`: the links that must be exchanged before link `b`.
fn stages(preds: &[Vec<usize>]) -> std::result::Result<Vec<usize>, Vec<usize>> {
    // Iterative depth-first search: 0 unvisited, 1 on the stack, 2 done.
    let n = preds.len();
    let mut state = vec![0u8; n];
    let mut stage = vec![0usize; n];
    for root in 0..n {
        if state[root] != 0 {
            continue;
        }
        let mut stack: Vec<(usize, usize)> = vec![(root, 0)];
        state[root] = 1;
        while let Some(&mut (node, ref mut next)) = stack.last_mut() {
            if let Some(&p) = preds[node].get(*next) {
                *next += 1;
                match state[p] {
                    0 => {
                        state[p] = 1;
                        stack.push((p, 0));
                    }
                    1 => {
                        // A back edge: the cycle is the stack from p up to node.
                        let from = stack.iter().position(|&(x, _)| x == p).unwrap_or(0);
                        let mut cycle: Vec<usize> = stack[from..].iter().map(|&(x, _)| x).collect();
                        // The stack runs against the data flow (node needs p): reverse it.
                        cycle.reverse();
                        return Err(cycle);
                    }
                    _ => {}
                }
            } else {
                stage[node] = preds[node].iter().map(|&p| stage[p] + 1).max().unwrap_or(0);
                state[node] = 2;
                stack.pop();
            }
        }
    }
    Ok(stage)
}

impl CoSimulation {
    /// Resolves `connections` (sources must be outputs, destinations inputs, of the same
    /// type; every input driven at most once) and `record` (any variable but a String) by
    /// name, and plans the exchange: the connections are exchanged in stages along the
    /// direct feedthrough of the ModelStructure ([module docs](self)); an algebraic loop is
    /// an [`Error::Coupling`] naming it. Slaves are stepped in the order given.
    pub fn new(slaves: Vec<Slave>, connections: &[Connection], record: &[VarRef]) -> Result<Self> {
        Self::build(slaves, connections, record).map_err(|b| b.1)
    }

    /// [`CoSimulation::new`], telling which connection or recorded variable an error is
    /// about (for the line of a scenario file).
    pub(crate) fn build(
        slaves: Vec<Slave>,
        connections: &[Connection],
        record: &[VarRef],
    ) -> std::result::Result<Self, Box<(Culprit, Error)>> {
        let mut culprit = Culprit::None;
        Self::plan(slaves, connections, record, &mut culprit).map_err(|e| Box::new((culprit, e)))
    }

    fn plan(
        slaves: Vec<Slave>,
        connections: &[Connection],
        record: &[VarRef],
        culprit: &mut Culprit,
    ) -> Result<Self> {
        let known: Vec<String> = slaves.iter().map(|s| s.name().to_owned()).collect();
        let find = |name: &str| {
            slaves
                .iter()
                .position(|s| s.name() == name)
                .ok_or_else(|| Error::UnknownSlave {
                    name: name.to_owned(),
                    known: known.clone(),
                })
        };
        for (i, s) in slaves.iter().enumerate() {
            if slaves[..i].iter().any(|o| o.name() == s.name()) {
                return Err(Error::Coupling {
                    message: format!("two FMUs are named {:?}", s.name()),
                });
            }
            if s.name().is_empty() || s.name().contains('.') {
                return Err(Error::Coupling {
                    message: format!(
                        "the FMU instance name {:?} must be non-empty and without a `.` (instance.variable splits at the first dot)",
                        s.name()
                    ),
                });
            }
        }

        // Resolve and check every connection; `inputs[(slave, variable index)]` = its link.
        let mut links = Vec::with_capacity(connections.len());
        let mut sources = Vec::with_capacity(connections.len());
        let mut driven: HashMap<(usize, usize), usize> = HashMap::new();
        for (ci, c) in connections.iter().enumerate() {
            *culprit = Culprit::Connection(ci);
            let context = format!("in connection {c}");
            let (fi, ti) = (find(&c.from.slave)?, find(&c.to.slave)?);
            let (fs, ts) = (&slaves[fi], &slaves[ti]);
            let from = fs.variable_for(&c.from.variable, &context)?;
            let to = ts.variable_for(&c.to.variable, &context)?;
            if from.causality != Causality::Output {
                return Err(Error::Variable {
                    fmu: fs.label().to_owned(),
                    variable: from.name,
                    message: format!(
                        "{context}: the source must be an output, its causality is {}",
                        from.causality.xml_name()
                    ),
                });
            }
            if to.causality != Causality::Input {
                return Err(Error::Variable {
                    fmu: ts.label().to_owned(),
                    variable: to.name,
                    message: format!(
                        "{context}: the destination must be an input, its causality is {}",
                        to.causality.xml_name()
                    ),
                });
            }
            if from.ty != to.ty {
                return Err(Error::Variable {
                    fmu: ts.label().to_owned(),
                    variable: to.name,
                    message: format!(
                        "{context}: type mismatch: the output {} of FMU {} is a {}, the input {} of FMU {} is a {}",
                        c.from,
                        fs.label(),
                        from.ty.describe(),
                        c.to,
                        ts.label(),
                        to.ty.describe()
                    ),
                });
            }
            let to_index = ts.index_of(&to.name).unwrap_or(usize::MAX);
            if let Some(&previous) = driven.get(&(ti, to_index)) {
                return Err(Error::Variable {
                    fmu: ts.label().to_owned(),
                    variable: to.name,
                    message: format!(
                        "{context}: the input is already driven by {}",
                        connections[previous]
                    ),
                });
            }
            driven.insert((ti, to_index), links.len());
            sources.push(fs.index_of(&from.name).unwrap_or(usize::MAX));
            links.push(Link {
                from: (fi, from.value_reference),
                to: (ti, to.value_reference),
                access: Access::of(&to.ty),
                stage: 0,
            });
        }

        // Direct feedthrough: link b waits for the links driving the inputs its source
        // depends on.
        let preds: Vec<Vec<usize>> = links
            .iter()
            .zip(&sources)
            .map(|(b, &output)| {
                let slave = b.from.0;
                let mut p: Vec<usize> = match direct_dependencies(&slaves[slave], output) {
                    Some(inputs) => inputs
                        .iter()
                        .filter_map(|&i| driven.get(&(slave, i)).copied())
                        .collect(),
                    None => links
                        .iter()
                        .enumerate()
                        .filter(|(_, a)| a.to.0 == slave)
                        .map(|(i, _)| i)
                        .collect(),
                };
                p.sort_unstable();
                p.dedup();
                p
            })
            .collect();
        match stages(&preds) {
            Ok(stage) => links.iter_mut().zip(stage).for_each(|(l, s)| l.stage = s),
            Err(mut cycle) => {
                // Named from its first connection in the order given.
                let first = cycle
                    .iter()
                    .enumerate()
                    .min_by_key(|(_, &c)| c)
                    .map_or(0, |(i, _)| i);
                cycle.rotate_left(first);
                *culprit = cycle
                    .first()
                    .map_or(Culprit::None, |&i| Culprit::Connection(i));
                let names: Vec<String> =
                    cycle.iter().map(|&i| connections[i].to_string()).collect();
                let through: Vec<String> = cycle
                    .iter()
                    .zip(cycle.iter().cycle().skip(1))
                    .map(|(&a, &b)| {
                        format!(
                            "{} depends directly on {}",
                            connections[b].from, connections[a].to
                        )
                    })
                    .collect();
                return Err(Error::Coupling {
                    message: format!(
                        "algebraic loop through direct feedthrough: {} ({}, by the ModelStructure); \
                         cosim exchanges each value once per communication point and cannot solve it: \
                         break the loop with an output that does not depend directly on an input",
                        names.join(", "),
                        through.join("; ")
                    ),
                });
            }
        }

        let exchange = Plan::new(&links, connections, |_| true);
        let me = |i: usize| slaves[i].instance().is_model_exchange();
        let inner_exchange = Plan::new(&links, connections, |l| me(l.from.0) && me(l.to.0));

        let mut probes: Vec<Probe> = Vec::new();
        let mut probe = [0usize; 4];
        for (column, r) in record.iter().enumerate() {
            *culprit = Culprit::Record(column);
            if record[..column].contains(r) {
                return Err(Error::Coupling {
                    message: format!("{r} is recorded twice"),
                });
            }
            let si = find(&r.slave)?;
            let v = slaves[si].variable_for(&r.variable, "in the record list")?;
            let access = Access::of(&v.ty);
            if access == Access::String {
                return Err(Error::Variable {
                    fmu: slaves[si].label().to_owned(),
                    variable: v.name,
                    message: format!("{} variables cannot be recorded", v.ty.describe()),
                });
            }
            match probes
                .iter_mut()
                .find(|p| p.slave == si && p.access == access)
            {
                Some(p) => {
                    p.vrs.push(v.value_reference);
                    p.columns.push(column);
                }
                None => probes.push(Probe {
                    slave: si,
                    access,
                    vrs: vec![v.value_reference],
                    columns: vec![column],
                }),
            }
        }
        *culprit = Culprit::None;
        for p in &probes {
            let k = access_index(p.access);
            probe[k] = probe[k].max(p.vrs.len());
        }
        Ok(CoSimulation {
            slaves,
            connections: connections.to_vec(),
            links,
            exchange,
            inner_exchange,
            probes,
            record: record.to_vec(),
            probe,
        })
    }

    /// The slaves, in stepping order.
    pub fn slaves(&self) -> &[Slave] {
        &self.slaves
    }

    /// The slave named `name`.
    pub fn slave(&self, name: &str) -> Result<&Slave> {
        self.slaves
            .iter()
            .find(|s| s.name() == name)
            .ok_or_else(|| Error::UnknownSlave {
                name: name.to_owned(),
                known: self.slaves.iter().map(|s| s.name().to_owned()).collect(),
            })
    }

    /// The connections with their exchange stage, in the order they are exchanged: stage
    /// by stage, within a stage in the order given.
    pub fn exchange_order(&self) -> Vec<(usize, Connection)> {
        let mut order: Vec<(usize, Connection)> = self
            .links
            .iter()
            .zip(&self.connections)
            .map(|(l, c)| (l.stage, c.clone()))
            .collect();
        order.sort_by_key(|(stage, _)| *stage);
        order
    }

    /// The FMI calls of one exchange, in order, e.g. `fmi2GetReal plant [0, 1]`.
    pub fn exchange_calls(&self) -> Vec<String> {
        self.exchange
            .ops
            .iter()
            .map(|op| {
                let (what, slave, access, vrs) = match op {
                    Op::Get {
                        slave, access, vrs, ..
                    } => ("Get", slave, access, vrs),
                    Op::Set {
                        slave, access, vrs, ..
                    } => ("Set", slave, access, vrs),
                };
                let name = self.slaves.get(*slave).map_or("?", |s| s.name());
                format!("fmi2{what}{access:?} {name} {vrs:?}")
            })
            .collect()
    }

    /// The CSV headers for the record list.
    pub fn headers(&self, style: NameStyle) -> Vec<String> {
        let mut headers = vec!["time".to_owned()];
        for r in &self.record {
            let ambiguous = r.variable == "time"
                || self
                    .record
                    .iter()
                    .filter(|o| o.variable == r.variable)
                    .count()
                    > 1;
            headers.push(if style == NameStyle::Qualified || ambiguous {
                r.to_string()
            } else {
                r.variable.clone()
            });
        }
        headers
    }

    /// Initializes every slave and runs the loop described in the [module docs](self).
    /// Consumes the co-simulation: an FMU instance runs one experiment.
    pub fn run(mut self, experiment: &Experiment, options: &RunOptions) -> Result<RunResult> {
        let n_steps = experiment.steps()?;
        let Experiment { start, step, stop } = *experiment;
        let mut log = Vec::new();
        let mut stats = RunStats {
            per_slave: self
                .slaves
                .iter()
                .map(|s| SlaveTiming {
                    slave: s.name().to_owned(),
                    // Reserved up front: a reallocation inside the loop would be timed as
                    // the next call's.
                    steps: if options.timing == Timing::PerStep {
                        Vec::with_capacity(usize::try_from(n_steps).unwrap_or(0).min(1 << 24))
                    } else {
                        Vec::new()
                    },
                    ..SlaveTiming::default()
                })
                .collect(),
            ..RunStats::default()
        };

        // The last communication point, t_N, may differ from `stop` by rounding.
        let stop = stop.max(experiment.time(n_steps));
        let began = Instant::now();
        for s in &self.slaves {
            let status = s.instance().setup_experiment(None, start, Some(stop));
            s.check(
                status,
                || format!("fmi2SetupExperiment(start = {start}, stop = {stop})"),
                None,
                false,
            )?;
        }
        for s in &self.slaves {
            let status = s.instance().enter_initialization_mode();
            s.check(status, || "fmi2EnterInitializationMode".into(), None, false)?;
        }
        // With Model Exchange FMUs, the inputs' values are also set in initialization mode,
        // so that the FMUs initialize from them (an ME controller's `saturated` flag, held
        // between events, would otherwise start from the inputs' start values). A pure
        // co-simulation run keeps its results of before, when this exchange did not exist.
        let mut buffers = self.exchange.buffers();
        if self.slaves.iter().any(|s| s.instance().is_model_exchange()) {
            self.exchange
                .run(&self.slaves, start, &mut buffers, &mut stats, false)?;
        }
        for s in &self.slaves {
            let status = s.instance().exit_initialization_mode();
            s.check(status, || "fmi2ExitInitializationMode".into(), None, false)?;
        }
        let rtol = options.tolerance.unwrap_or(DEFAULT_TOLERANCE);
        let inner = std::mem::take(&mut self.inner_exchange);
        let mut inner_buffers = inner.buffers();
        let inner_links: Vec<(usize, u32, usize, u32, usize)> = self
            .links
            .iter()
            .filter(|l| {
                let me = |i: usize| self.slaves[i].instance().is_model_exchange();
                me(l.from.0) && me(l.to.0) && l.access == Access::Real
            })
            .map(|l| (l.from.0, l.from.1, l.to.0, l.to.1, l.stage))
            .collect();
        let mut continuous = Continuous::new(&self.slaves, inner, &inner_links, rtol)?;
        // A connection into an ME FMU's discrete input (Integer, Boolean, String, or a Real
        // of discrete variability) may be set in event mode only (FMI 2.0 §3.2.3): each
        // communication point's exchange is then an event of the ME FMUs.
        let input_events = continuous.is_some()
            && self.links.iter().any(|l| {
                self.slaves[l.to.0].instance().is_model_exchange() && !self.continuous_input(l)
            });
        if let Some(c) = &mut continuous {
            c.initialize(&self.slaves, start, &mut inner_buffers, &mut stats)?;
        }
        let stepped: Vec<bool> = self
            .slaves
            .iter()
            .map(|s| !s.instance().is_model_exchange())
            .collect();
        self.drain_logs(start, &mut log);
        stats.initialization = began.elapsed();

        let width = self.record.len();
        // Preallocate (bounded: the vectors grow as needed beyond).
        let rows = usize::try_from(n_steps + 1)
            .unwrap_or(usize::MAX)
            .min(1 << 20);
        let mut time = Vec::with_capacity(rows);
        let mut columns: Vec<Vec<f64>> = (0..width).map(|_| Vec::with_capacity(rows)).collect();
        let mut probe_buffers = ProbeBuffers::new(self.probe);
        let mut reporter = ProgressReporter::new(options.progress, n_steps, stop);
        let calls = matches!(options.timing, Timing::PerCall | Timing::PerStep);
        let per_step = options.timing == Timing::PerStep;
        let mut clock = Clock {
            on: options.timing != Timing::Off,
            last: Instant::now(),
        };

        let began = clock.last;
        let mut linearization = None;
        let linearize_n = match options.linearize_at {
            None => None,
            Some(at) => {
                if stepped.iter().any(|cs| *cs) || continuous.is_none() {
                    return Err(Error::Experiment {
                        message: "linearising a scenario needs every FMU as Model Exchange (interface = \"me\"): a co-simulation FMU has no state the master can perturb".into(),
                    });
                }
                let n = ((at - start) / step).round();
                if !(n >= 0.0 && n <= n_steps as f64) {
                    return Err(Error::Experiment {
                        message: format!("--at {at} s is outside the run ({start} s to {stop} s)"),
                    });
                }
                Some(n as u64)
            }
        };
        for n in 0..=n_steps {
            let t = experiment.time(n);
            if input_events {
                if let Some(c) = &mut continuous {
                    c.enter_event_mode(&self.slaves, t)?;
                }
            }
            self.exchange
                .run(&self.slaves, t, &mut buffers, &mut stats, calls)?;
            if input_events {
                if let Some(c) = &mut continuous {
                    c.input_event(&self.slaves, t, &mut inner_buffers, &mut stats)?;
                }
            }
            self.sample(t, &mut probe_buffers, &mut columns, &mut stats, calls)?;
            clock.lap(&mut stats.exchange);
            time.push(t);
            if Some(n) == linearize_n {
                if let Some(c) = &mut continuous {
                    linearization = Some(c.linearize(
                        &self.slaves,
                        t,
                        &mut inner_buffers,
                        &mut stats,
                        options.linearize_by_differences,
                    )?);
                }
                self.drain_logs(t, &mut log);
                break;
            }
            if n == n_steps {
                self.drain_logs(t, &mut log);
                break;
            }
            for ((s, timing), _) in self
                .slaves
                .iter()
                .zip(stats.per_slave.iter_mut())
                .zip(&stepped)
                .filter(|(_, &cs)| cs)
            {
                let status = s.instance().do_step(t, step, true);
                let before = timing.do_step;
                clock.lap(&mut timing.do_step);
                if per_step {
                    timing.steps.push(timing.do_step - before);
                }
                if !status.is_ok_or_warning() {
                    return Err(s.failure(
                        format!("fmi2DoStep(t = {t}, h = {step})"),
                        status,
                        Some(t),
                        true,
                    ));
                }
            }
            if let Some(c) = &mut continuous {
                let t_next = experiment.time(n + 1);
                let advanced = c.advance(&self.slaves, t, t_next, &mut inner_buffers, &mut stats);
                clock.lap(&mut stats.integration);
                stats.model_exchange = Some(c.stats);
                match advanced {
                    Err(e) => {
                        self.drain_logs(t, &mut log);
                        return Err(e);
                    }
                    Ok(Some(te)) => {
                        // An FMU ended the simulation: a last row at that time.
                        self.exchange
                            .run(&self.slaves, te, &mut buffers, &mut stats, calls)?;
                        self.sample(te, &mut probe_buffers, &mut columns, &mut stats, calls)?;
                        time.push(te);
                        self.drain_logs(te, &mut log);
                        break;
                    }
                    Ok(None) => {}
                }
            }
            stats.steps += 1;
            self.drain_logs(t, &mut log);
            reporter.step(n + 1, t + step, began);
        }
        if let Some(c) = &continuous {
            stats.model_exchange = Some(c.stats);
        }
        stats.simulation = began.elapsed();
        for s in &self.slaves {
            let status = s.instance().terminate();
            s.check(status, || "fmi2Terminate".into(), Some(stop), false)?;
        }
        self.drain_logs(stop, &mut log);

        let mut headers = self.headers(options.names);
        let mut all = Vec::with_capacity(width + 1);
        all.push(time);
        all.extend(columns);
        headers.truncate(all.len());
        Ok(RunResult {
            recording: Recording {
                table: Table {
                    headers,
                    columns: all,
                },
                qualified: self.record.clone(),
            },
            log,
            stats,
            linearization,
        })
    }

    /// Whether the destination of `l` is a Real input of continuous variability.
    fn continuous_input(&self, l: &Link) -> bool {
        l.access == Access::Real
            && self.slaves[l.to.0]
                .model_description()
                .model_variables
                .iter()
                .find(|v| {
                    v.value_reference == l.to.1
                        && matches!(v.kind, model_description::VariableKind::Real { .. })
                })
                .is_some_and(|v| v.variability == model_description::Variability::Continuous)
    }

    fn drain_logs(&self, t: f64, log: &mut Vec<LogEntry>) {
        for s in &self.slaves {
            log.extend(s.take_log().into_iter().map(|record| LogEntry {
                time: t,
                slave: s.name().to_owned(),
                record,
            }));
        }
    }

    /// Step 2 of the loop: read every recorded variable into `columns`.
    fn sample(
        &self,
        t: f64,
        b: &mut ProbeBuffers,
        columns: &mut [Vec<f64>],
        stats: &mut RunStats,
        calls: bool,
    ) -> Result<()> {
        for p in &self.probes {
            let s = &self.slaves[p.slave];
            let inst = s.instance();
            let n = p.vrs.len();
            let before = calls.then(Instant::now);
            let (call, result) = match p.access {
                Access::Real => ("fmi2GetReal", inst.get_real(&p.vrs, &mut b.reals[..n])),
                Access::Integer => (
                    "fmi2GetInteger",
                    inst.get_integer(&p.vrs, &mut b.integers[..n]),
                ),
                Access::Boolean | Access::String => (
                    "fmi2GetBoolean",
                    inst.get_boolean(&p.vrs, &mut b.booleans[..n]),
                ),
            };
            charge(stats, p.slave, before);
            let status = result.map_err(|e| {
                exchange::import_error(
                    &self.slaves,
                    p.slave,
                    call,
                    "of the recorded variables",
                    t,
                    e,
                )
            })?;
            s.check(
                status,
                || format!("{call} (recorded variables)"),
                Some(t),
                true,
            )?;
            for (k, &c) in p.columns.iter().enumerate() {
                let x = match p.access {
                    Access::Real => b.reals[k],
                    Access::Integer => f64::from(b.integers[k]),
                    Access::Boolean | Access::String => f64::from(u8::from(b.booleans[k])),
                };
                if let Some(col) = columns.get_mut(c) {
                    col.push(x);
                }
            }
        }
        Ok(())
    }
}

/// Adds the time since `before` to the slave's get/set time ([`Timing::PerCall`]).
#[inline]
fn charge(stats: &mut RunStats, slave: usize, before: Option<Instant>) {
    if let (Some(before), Some(timing)) = (before, stats.per_slave.get_mut(slave)) {
        timing.get_set += before.elapsed();
    }
}

/// The recording buffers, allocated once per run.
#[derive(Debug)]
struct ProbeBuffers {
    reals: Vec<f64>,
    integers: Vec<i32>,
    booleans: Vec<bool>,
}

impl ProbeBuffers {
    fn new(probe: [usize; 4]) -> ProbeBuffers {
        ProbeBuffers {
            reals: vec![0.0; probe[0]],
            integers: vec![0; probe[1]],
            booleans: vec![false; probe[2]],
        }
    }
}

/// A chained stopwatch: each lap adds the time since the previous one.
struct Clock {
    on: bool,
    last: Instant,
}

impl Clock {
    #[inline]
    fn lap(&mut self, into: &mut Duration) {
        if self.on {
            let now = Instant::now();
            *into += now - self.last;
            self.last = now;
        }
    }
}

/// Prints `cosim: 30% (t = 0.3 s of 1 s, 0.42 s wall)` at every 10 %.
struct ProgressReporter {
    mode: Progress,
    n_steps: u64,
    stop: f64,
    next_tenth: u64,
}

impl ProgressReporter {
    fn new(mode: Progress, n_steps: u64, stop: f64) -> Self {
        ProgressReporter {
            mode,
            n_steps,
            stop,
            next_tenth: 1,
        }
    }

    fn step(&mut self, done: u64, t: f64, began: Instant) {
        if self.mode == Progress::Never || self.next_tenth > 10 {
            return;
        }
        if done.saturating_mul(10) < self.next_tenth.saturating_mul(self.n_steps) {
            return;
        }
        let tenth = (done.saturating_mul(10) / self.n_steps.max(1)).min(10);
        self.next_tenth = tenth + 1;
        let elapsed = began.elapsed().as_secs_f64();
        let projected = elapsed * self.n_steps as f64 / done.max(1) as f64;
        if self.mode == Progress::Always || projected > 1.0 {
            let _ = writeln!(
                std::io::stderr(),
                "cosim: {:3}% (t = {t:.6} s of {} s, {elapsed:.2} s wall)",
                tenth * 10,
                self.stop
            );
        }
    }
}
