//! The fixed-step master: connections, recording and the communication loop.
//!
//! # The loop
//!
//! With `N = (stop − start)/step` (an integer, checked) and `t_n = start + n·step` (computed
//! from `n`, never accumulated), for `n = 0, 1, …, N`:
//!
//! 1. apply the connections **in the order given**: get the source value, set it on the
//!    destination. With the default coupling ([`default_coupling`]) this first sets the
//!    plant's `x_p`, `v_p` on the controller, then reads the controller's `i_v` — a direct
//!    feedthrough output, computed from the inputs just set — and sets it on the plant;
//! 2. record every requested variable at `t_n` (so `t_0` and the stop time are rows);
//! 3. unless `n = N`, call `fmi2DoStep(t_n, step)` on every slave, in order.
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

use fmi_import::{LogRecord, Status};
use model_description::Causality;

use crate::error::{Error, Result};
use crate::slave::{Access, Slave, Variable};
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

/// The slave names of the standard closed loop.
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

/// Options of [`CoSimulation::run`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RunOptions {
    pub progress: Progress,
    pub names: NameStyle,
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
    /// In `fmi2DoStep`.
    pub do_step: Duration,
    /// In `fmi2Get*`/`fmi2Set*` of the connections and the recording.
    pub get_set: Duration,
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
    pub per_slave: Vec<SlaveTiming>,
}

/// The outcome of a run: the recorded table, the FMUs' messages and timings.
#[derive(Debug)]
pub struct RunResult {
    pub recording: Recording,
    pub log: Vec<LogEntry>,
    pub stats: RunStats,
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

/// A resolved connection.
#[derive(Clone, Copy, Debug)]
struct Link {
    from: (usize, u32),
    to: (usize, u32),
    access: Access,
}

/// Consecutive links with the same slaves and access, done as one get and one set.
#[derive(Debug)]
struct LinkBatch {
    from: usize,
    to: usize,
    access: Access,
    from_vrs: Vec<u32>,
    to_vrs: Vec<u32>,
    names: String,
}

/// Recorded variables of one slave and access, read with one call.
#[derive(Debug)]
struct ProbeBatch {
    slave: usize,
    access: Access,
    vrs: Vec<u32>,
    /// Column index (0 = first recorded variable) of each vr.
    columns: Vec<usize>,
}

/// Slaves, connections and the record list, resolved and type-checked.
#[derive(Debug)]
pub struct CoSimulation {
    slaves: Vec<Slave>,
    links: Vec<LinkBatch>,
    probes: Vec<ProbeBatch>,
    record: Vec<VarRef>,
}

fn access_of(slave: &Slave, v: &Variable, what: &str) -> Result<Access> {
    Access::of(&v.ty).ok_or_else(|| Error::Variable {
        fmu: slave.label().to_owned(),
        variable: v.name.clone(),
        message: format!("{} variables cannot be {what}", v.ty.describe()),
    })
}

impl CoSimulation {
    /// Resolves `connections` (sources must be outputs, destinations inputs, of the same
    /// type) and `record` (any variable) by name. Slaves are stepped in the order given.
    pub fn new(slaves: Vec<Slave>, connections: &[Connection], record: &[VarRef]) -> Result<Self> {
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
                return Err(Error::Experiment {
                    message: format!("two FMUs are named {:?}", s.name()),
                });
            }
        }

        let mut links = Vec::new();
        let mut driven: HashMap<(usize, u32), &Connection> = HashMap::new();
        for c in connections {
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
                        "{context}: type mismatch: the output {} of FMU {} is a {}, the input is a {}",
                        c.from.variable,
                        fs.label(),
                        from.ty.describe(),
                        to.ty.describe()
                    ),
                });
            }
            let access = access_of(ts, &to, "connected")?;
            if let Some(previous) = driven.insert((ti, to.value_reference), c) {
                return Err(Error::Variable {
                    fmu: ts.label().to_owned(),
                    variable: to.name,
                    message: format!("{context}: the input is already driven by {previous}"),
                });
            }
            links.push(Link {
                from: (fi, from.value_reference),
                to: (ti, to.value_reference),
                access,
            });
        }
        let mut batches: Vec<LinkBatch> = Vec::new();
        for (link, c) in links.iter().zip(connections) {
            match batches.last_mut() {
                Some(b) if b.from == link.from.0 && b.to == link.to.0 && b.access == link.access => {
                    b.from_vrs.push(link.from.1);
                    b.to_vrs.push(link.to.1);
                    b.names.push_str(&format!(", {c}"));
                }
                _ => batches.push(LinkBatch {
                    from: link.from.0,
                    to: link.to.0,
                    access: link.access,
                    from_vrs: vec![link.from.1],
                    to_vrs: vec![link.to.1],
                    names: c.to_string(),
                }),
            }
        }

        let mut probes: Vec<ProbeBatch> = Vec::new();
        for (column, r) in record.iter().enumerate() {
            if record[..column].contains(r) {
                return Err(Error::Experiment {
                    message: format!("{r} is recorded twice"),
                });
            }
            let si = find(&r.slave)?;
            let v = slaves[si].variable_for(&r.variable, "in the record list")?;
            let access = access_of(&slaves[si], &v, "recorded")?;
            match probes.iter_mut().find(|p| p.slave == si && p.access == access) {
                Some(p) => {
                    p.vrs.push(v.value_reference);
                    p.columns.push(column);
                }
                None => probes.push(ProbeBatch {
                    slave: si,
                    access,
                    vrs: vec![v.value_reference],
                    columns: vec![column],
                }),
            }
        }
        Ok(CoSimulation {
            slaves,
            links: batches,
            probes,
            record: record.to_vec(),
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

    /// The CSV headers for the record list.
    pub fn headers(&self, style: NameStyle) -> Vec<String> {
        let mut headers = vec!["time".to_owned()];
        for r in &self.record {
            let ambiguous = r.variable == "time"
                || self.record.iter().filter(|o| o.variable == r.variable).count() > 1;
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
    pub fn run(self, experiment: &Experiment, options: &RunOptions) -> Result<RunResult> {
        let n_steps = experiment.steps()?;
        let Experiment { start, step, stop } = *experiment;
        let mut log = Vec::new();
        let mut stats = RunStats {
            per_slave: self
                .slaves
                .iter()
                .map(|s| SlaveTiming {
                    slave: s.name().to_owned(),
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
        for s in &self.slaves {
            let status = s.instance().exit_initialization_mode();
            s.check(status, || "fmi2ExitInitializationMode".into(), None, false)?;
        }
        self.drain_logs(start, &mut log);
        stats.initialization = began.elapsed();

        let width = self.record.len();
        // Preallocate (bounded: the vectors grow as needed beyond).
        let rows = usize::try_from(n_steps + 1).unwrap_or(usize::MAX).min(1 << 20);
        let mut time = Vec::with_capacity(rows);
        let mut columns: Vec<Vec<f64>> = (0..width).map(|_| Vec::with_capacity(rows)).collect();
        let mut scratch = Scratch::default();
        let mut reporter = ProgressReporter::new(options.progress, n_steps, stop);

        let began = Instant::now();
        for n in 0..=n_steps {
            let t = experiment.time(n);
            self.exchange(t, &mut scratch, &mut stats)?;
            self.sample(t, &mut scratch, &mut columns, &mut stats)?;
            time.push(t);
            if n == n_steps {
                self.drain_logs(t, &mut log);
                break;
            }
            for (i, s) in self.slaves.iter().enumerate() {
                let before = Instant::now();
                let status = s.instance().do_step(t, step, true);
                if let Some(timing) = stats.per_slave.get_mut(i) {
                    timing.do_step += before.elapsed();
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
            stats.steps += 1;
            self.drain_logs(t, &mut log);
            reporter.step(n + 1, t + step, began);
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
        })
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

    fn timed<T>(
        stats: &mut RunStats,
        slave: usize,
        f: impl FnOnce() -> std::result::Result<Status, T>,
    ) -> std::result::Result<Status, T> {
        let before = Instant::now();
        let r = f();
        if let Some(timing) = stats.per_slave.get_mut(slave) {
            timing.get_set += before.elapsed();
        }
        r
    }

    /// Step 1 of the loop: every connection batch, in order.
    fn exchange(&self, t: f64, scratch: &mut Scratch, stats: &mut RunStats) -> Result<()> {
        for b in &self.links {
            let (from, to) = (&self.slaves[b.from], &self.slaves[b.to]);
            let n = b.from_vrs.len();
            let import = |s: &Slave, what: &str| {
                let fmu = s.label().to_owned();
                let context = format!("{what} for {} at t = {t} s", b.names);
                move |source| Error::Import { fmu, context, source: Box::new(source) }
            };
            let (set_call, set) = match b.access {
                Access::Real => {
                    scratch.reals.resize(n, 0.0);
                    let g = Self::timed(stats, b.from, || {
                        from.instance().get_real(&b.from_vrs, &mut scratch.reals)
                    })
                    .map_err(import(from, "fmi2GetReal"))?;
                    from.check(g, || format!("fmi2GetReal ({})", b.names), Some(t), true)?;
                    let s = Self::timed(stats, b.to, || {
                        to.instance().set_real(&b.to_vrs, &scratch.reals)
                    })
                    .map_err(import(to, "fmi2SetReal"))?;
                    ("fmi2SetReal", s)
                }
                Access::Integer => {
                    scratch.integers.resize(n, 0);
                    let g = Self::timed(stats, b.from, || {
                        from.instance().get_integer(&b.from_vrs, &mut scratch.integers)
                    })
                    .map_err(import(from, "fmi2GetInteger"))?;
                    from.check(g, || format!("fmi2GetInteger ({})", b.names), Some(t), true)?;
                    let s = Self::timed(stats, b.to, || {
                        to.instance().set_integer(&b.to_vrs, &scratch.integers)
                    })
                    .map_err(import(to, "fmi2SetInteger"))?;
                    ("fmi2SetInteger", s)
                }
                Access::Boolean => {
                    scratch.booleans.resize(n, false);
                    let g = Self::timed(stats, b.from, || {
                        from.instance().get_boolean(&b.from_vrs, &mut scratch.booleans)
                    })
                    .map_err(import(from, "fmi2GetBoolean"))?;
                    from.check(g, || format!("fmi2GetBoolean ({})", b.names), Some(t), true)?;
                    let s = Self::timed(stats, b.to, || {
                        to.instance().set_boolean(&b.to_vrs, &scratch.booleans)
                    })
                    .map_err(import(to, "fmi2SetBoolean"))?;
                    ("fmi2SetBoolean", s)
                }
            };
            to.check(set, || format!("{set_call} ({})", b.names), Some(t), true)?;
        }
        Ok(())
    }

    /// Step 2 of the loop: read every recorded variable into `columns`.
    fn sample(
        &self,
        t: f64,
        scratch: &mut Scratch,
        columns: &mut [Vec<f64>],
        stats: &mut RunStats,
    ) -> Result<()> {
        for p in &self.probes {
            let s = &self.slaves[p.slave];
            let n = p.vrs.len();
            let import = |what: &'static str| {
                let fmu = s.label().to_owned();
                let context = format!("{what} of the recorded variables at t = {t} s");
                move |source| Error::Import { fmu, context, source: Box::new(source) }
            };
            let (call, status) = match p.access {
                Access::Real => {
                    scratch.reals.resize(n, 0.0);
                    let status = Self::timed(stats, p.slave, || {
                        s.instance().get_real(&p.vrs, &mut scratch.reals)
                    })
                    .map_err(import("fmi2GetReal"))?;
                    ("fmi2GetReal", status)
                }
                Access::Integer => {
                    scratch.integers.resize(n, 0);
                    let status = Self::timed(stats, p.slave, || {
                        s.instance().get_integer(&p.vrs, &mut scratch.integers)
                    })
                    .map_err(import("fmi2GetInteger"))?;
                    ("fmi2GetInteger", status)
                }
                Access::Boolean => {
                    scratch.booleans.resize(n, false);
                    let status = Self::timed(stats, p.slave, || {
                        s.instance().get_boolean(&p.vrs, &mut scratch.booleans)
                    })
                    .map_err(import("fmi2GetBoolean"))?;
                    ("fmi2GetBoolean", status)
                }
            };
            s.check(status, || format!("{call} (recorded variables)"), Some(t), true)?;
            for (k, &c) in p.columns.iter().enumerate() {
                let x = match p.access {
                    Access::Real => scratch.reals.get(k).copied(),
                    Access::Integer => scratch.integers.get(k).map(|&i| f64::from(i)),
                    Access::Boolean => scratch.booleans.get(k).map(|&b| if b { 1.0 } else { 0.0 }),
                };
                if let (Some(col), Some(x)) = (columns.get_mut(c), x) {
                    col.push(x);
                }
            }
        }
        Ok(())
    }
}

/// Reused buffers of the loop.
#[derive(Debug, Default)]
struct Scratch {
    reals: Vec<f64>,
    integers: Vec<i32>,
    booleans: Vec<bool>,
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
