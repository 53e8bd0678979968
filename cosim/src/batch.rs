//! Many runs of one scenario with per-case parameter overrides (`cosim batch`): the FMUs
//! are unpacked and loaded once, each case gets fresh instances of them.
//!
//! A case is the scenario with some parameters replaced: an override `plant.C_11 = 1e-12`
//! replaces the value of `C_11` in the plant's `[fmu.parameters]` where it is written (so
//! the parameters are set in the same order), or is set after them when the scenario does
//! not set it. Each case runs exactly as `cosim run` would run the scenario file with those
//! values written into it: same parameter values (TOML values read the same way), same
//! order of calls, fresh instances (`fmi2Instantiate` of the same library after
//! `fmi2FreeInstance` of the previous case's), so the trajectories are the same to the bit
//! (`cosim/tests/batch.rs`, `python/tests/test_study.py`).
//!
//! A case that fails (a parameter the FMU refuses, an `fmi2Discard` or error during the run)
//! is reported with its error and the batch goes on.
//!
//! # The cases file (TOML, `format = 1`)
//!
//! ```toml
//! format = 1
//! record = ["plant.x_p", "controller.e"]      # optional: replaces the scenario's [record]
//! experiment = { stop = 0.5 }                 # optional: replaces start, step and/or stop
//!
//! [[case]]
//! id = 0                                      # any unsigned integer, echoed in the output
//! set = { "plant.C_11" = 1e-12, "plant.C_12" = 1e-12, "controller.omega" = 15.7 }
//!
//! [[case]]
//! id = 1
//! set = { "controller.reference" = "hold" }
//! ```
//!
//! # The output (`--out PREFIX`)
//!
//! `PREFIX.jsonl`: a header line
//! `{"format":1,"columns":["time","plant.x_p",...],"cases":2}`, then one line per case in
//! the order of the file, written and flushed as the case ends:
//! `{"id":0,"ok":true,"rows":501,"offset":0,"wall":0.0042}` or
//! `{"id":1,"ok":false,"stage":"setup","time":null,"error":"FMU plant ...: ..."}`
//! (`stage`: `setup` when instantiation or a parameter failed, `run` when a call failed
//! during initialization or the loop; `time`: the last successful time the FMU reported, or
//! the communication point of the failed call). `PREFIX.f64`: the trajectories of the
//! successful cases one after the other, each `rows × columns` little-endian f64, row by row
//! (`time`, then the recorded variables); `offset` counts f64 values from the file's start.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Deserialize;

use crate::error::{io_error, Error, Result};
use crate::master::{NameStyle, Progress, RunOptions, RunResult, VarRef};
use crate::scenario::value_of;
use crate::slave::LoadedFmu;
use crate::system::{Located, Location, Parameter, System};
use crate::Value;

/// The cases file format version this crate reads.
pub const CASES_FORMAT: i64 = 1;

/// One case: an identifier and its parameter overrides, in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    pub id: u64,
    pub set: Vec<(VarRef, Value)>,
}

/// What a cases file asks besides the cases.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CasesFile {
    pub record: Option<Vec<VarRef>>,
    pub start: Option<f64>,
    pub step: Option<f64>,
    pub stop: Option<f64>,
    pub cases: Vec<Case>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    format: i64,
    record: Option<Vec<String>>,
    experiment: Option<RawExperiment>,
    #[serde(default, rename = "case")]
    cases: Vec<RawCase>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawExperiment {
    start: Option<f64>,
    step: Option<f64>,
    stop: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCase {
    id: u64,
    #[serde(default)]
    set: toml::Table,
}

impl CasesFile {
    /// Reads a cases file.
    pub fn load(path: &Path) -> Result<CasesFile> {
        let text = std::fs::read_to_string(path).map_err(io_error(|| {
            format!("cannot read cases file {}", path.display())
        }))?;
        CasesFile::parse(&text, path)
    }

    /// [`CasesFile::load`] from a string (`path` for messages).
    pub fn parse(text: &str, path: &Path) -> Result<CasesFile> {
        let error = |message: String| Error::Scenario {
            path: path.to_path_buf(),
            line: 0,
            column: 0,
            message,
        };
        let raw: RawFile =
            toml::from_str(text).map_err(|e| error(e.message().trim_end().to_owned()))?;
        if raw.format != CASES_FORMAT {
            return Err(error(format!(
                "unsupported cases format {}: this cosim reads format = {CASES_FORMAT}",
                raw.format
            )));
        }
        let record = match raw.record {
            None => None,
            Some(list) => Some(
                list.iter()
                    .map(|r| VarRef::parse(r).map_err(&error))
                    .collect::<Result<Vec<_>>>()?,
            ),
        };
        let mut cases = Vec::with_capacity(raw.cases.len());
        for c in raw.cases {
            let mut set = Vec::with_capacity(c.set.len());
            for (name, value) in &c.set {
                let r = VarRef::parse(name).map_err(|m| error(format!("case {}: {m}", c.id)))?;
                let v = value_of(value).ok_or_else(|| {
                    error(format!(
                        "case {}: {name}: a {} is no parameter value (a number, a string or true/false)",
                        c.id,
                        value.type_str()
                    ))
                })?;
                set.push((r, v));
            }
            cases.push(Case { id: c.id, set });
        }
        let (start, step, stop) = raw
            .experiment
            .map_or((None, None, None), |e| (e.start, e.step, e.stop));
        Ok(CasesFile {
            record,
            start,
            step,
            stop,
            cases,
        })
    }
}

/// Why a case failed, and when.
#[derive(Debug)]
pub struct CaseFailure {
    /// `setup` (instantiation, parameters) or `run` (initialization, the loop).
    pub stage: &'static str,
    /// The last successful time the FMU reported, else the time of the failed call.
    pub time: Option<f64>,
    pub error: Error,
}

/// A scenario with its FMUs loaded once, to run cases of it.
pub struct Batch {
    system: System,
    loaded: Vec<LoadedFmu>,
}

impl Batch {
    /// Loads every component's FMU (one [`LoadedFmu`] per component, as `cosim run` opens
    /// one archive per component).
    pub fn new(system: System) -> Result<Batch> {
        let loaded = system
            .components
            .iter()
            .map(|c| LoadedFmu::load(&c.name, &c.fmu))
            .collect::<Result<Vec<_>>>()?;
        Ok(Batch { system, loaded })
    }

    /// The system (with any record list or experiment of [`Batch::apply`]).
    pub fn system(&self) -> &System {
        &self.system
    }

    /// Replaces the record list and parts of the experiment for every case.
    pub fn apply(&mut self, file: &CasesFile) -> Result<()> {
        if let Some(record) = &file.record {
            self.system.outputs = record
                .iter()
                .map(|r| Located {
                    value: r.clone(),
                    at: Location::default(),
                })
                .collect();
        }
        let e = &mut self.system.experiment;
        e.start = file.start.unwrap_or(e.start);
        e.step = file.step.unwrap_or(e.step);
        e.stop = file.stop.unwrap_or(e.stop);
        self.system.check()
    }

    /// The system of one case: the overrides replace parameters in place or are appended
    /// to their component's parameters.
    pub fn case_system(&self, set: &[(VarRef, Value)]) -> Result<System> {
        let mut system = self.system.clone();
        for (r, value) in set {
            let names: Vec<&str> = self
                .system
                .components
                .iter()
                .map(|c| c.name.as_str())
                .collect();
            let Some(c) = system.components.iter_mut().find(|c| c.name == r.slave) else {
                return Err(Error::UnknownSlave {
                    name: r.slave.clone(),
                    known: names.iter().map(|n| (*n).to_owned()).collect(),
                });
            };
            match c.parameters.iter_mut().find(|p| p.name == r.variable) {
                Some(p) => {
                    p.value = value.clone();
                    p.at = Location::default();
                }
                None => c.parameters.push(Parameter {
                    name: r.variable.clone(),
                    value: value.clone(),
                    at: Location::default(),
                }),
            }
        }
        Ok(system)
    }

    /// Runs one case on fresh instances of the loaded FMUs.
    pub fn run_case(
        &self,
        set: &[(VarRef, Value)],
    ) -> std::result::Result<RunResult, Box<CaseFailure>> {
        let setup = |error: Error| {
            Box::new(CaseFailure {
                stage: "setup",
                time: None,
                error,
            })
        };
        let system = self.case_system(set).map_err(setup)?;
        let mut next = 0;
        let sim = system
            .instantiate_with(|c| {
                let loaded = self.loaded.get(next).ok_or_else(|| Error::UnknownSlave {
                    name: c.name.clone(),
                    known: Vec::new(),
                })?;
                next += 1;
                loaded.instantiate_as(&c.name, c.interface)
            })
            .map_err(setup)?;
        let options = RunOptions {
            progress: Progress::Never,
            names: NameStyle::Qualified,
            ..RunOptions::default()
        };
        sim.run(&system.experiment, &options).map_err(|error| {
            Box::new(CaseFailure {
                stage: "run",
                time: failure_time(&error),
                error,
            })
        })
    }
}

/// The last successful time (else the call's time) of an FMU failure.
fn failure_time(error: &Error) -> Option<f64> {
    match error {
        Error::Fmu {
            time,
            last_successful_time,
            ..
        } => last_successful_time.or(*time),
        Error::ScenarioLine { source, .. } => failure_time(source),
        _ => None,
    }
}

/// `s` as a JSON string.
pub fn json_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A finite f64 as a JSON number (shortest round trip), else `null`.
fn json_number(x: Option<f64>) -> String {
    match x {
        Some(x) if x.is_finite() => format!("{x:e}"),
        _ => "null".to_owned(),
    }
}

/// What [`run_file`] did.
#[derive(Debug, Default, PartialEq, Eq)]
pub struct Summary {
    pub cases: usize,
    pub failed: usize,
}

/// `cosim batch`: runs every case of `cases` on `scenario`, writing `PREFIX.jsonl` and
/// `PREFIX.f64` (module docs) as the cases end. An error only when the batch as a whole
/// cannot run (files, FMUs that cannot be loaded, a bad record list or experiment).
pub fn run_file(scenario: &Path, cases: &Path, prefix: &Path) -> Result<Summary> {
    let system = System::load(scenario)?;
    let file = CasesFile::load(cases)?;
    let mut batch = Batch::new(system)?;
    batch.apply(&file)?;
    let with = |ext: &str| -> PathBuf {
        let mut name = prefix.as_os_str().to_owned();
        name.push(ext);
        PathBuf::from(name)
    };
    let (index_path, data_path) = (with(".jsonl"), with(".f64"));
    if let Some(parent) = index_path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .map_err(io_error(|| format!("cannot create {}", parent.display())))?;
    }
    let create = |p: &Path| {
        std::fs::File::create(p)
            .map(std::io::BufWriter::new)
            .map_err(io_error(|| format!("cannot create {}", p.display())))
    };
    let (mut index, mut data) = (create(&index_path)?, create(&data_path)?);
    let write_err = |p: &Path| {
        let p = p.to_path_buf();
        move |e| Error::Io {
            context: format!("cannot write {}", p.display()),
            source: e,
        }
    };
    let mut columns = vec![json_string("time")];
    columns.extend(
        batch
            .system()
            .outputs
            .iter()
            .map(|o| json_string(&o.value.to_string())),
    );
    writeln!(
        index,
        "{{\"format\":{CASES_FORMAT},\"columns\":[{}],\"cases\":{}}}",
        columns.join(","),
        file.cases.len()
    )
    .and_then(|()| index.flush())
    .map_err(write_err(&index_path))?;
    let mut offset: u64 = 0;
    let mut summary = Summary {
        cases: file.cases.len(),
        failed: 0,
    };
    let mut bytes = Vec::new();
    for case in &file.cases {
        let began = Instant::now();
        let line = match batch.run_case(&case.set) {
            Ok(result) => {
                let table = &result.recording.table;
                let rows = table.columns.first().map_or(0, Vec::len);
                bytes.clear();
                for r in 0..rows {
                    for c in &table.columns {
                        bytes.extend_from_slice(
                            &c.get(r).copied().unwrap_or(f64::NAN).to_le_bytes(),
                        );
                    }
                }
                data.write_all(&bytes)
                    .and_then(|()| data.flush())
                    .map_err(write_err(&data_path))?;
                let line = format!(
                    "{{\"id\":{},\"ok\":true,\"rows\":{rows},\"offset\":{offset},\"wall\":{}}}",
                    case.id,
                    json_number(Some(began.elapsed().as_secs_f64()))
                );
                offset += (rows * table.columns.len()) as u64;
                line
            }
            Err(failure) => {
                summary.failed += 1;
                format!(
                    "{{\"id\":{},\"ok\":false,\"stage\":\"{}\",\"time\":{},\"wall\":{},\"error\":{}}}",
                    case.id,
                    failure.stage,
                    json_number(failure.time),
                    json_number(Some(began.elapsed().as_secs_f64())),
                    json_string(&failure.error.to_string())
                )
            }
        };
        writeln!(index, "{line}")
            .and_then(|()| index.flush())
            .map_err(write_err(&index_path))?;
    }
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_a_cases_file_in_order() {
        let text = r#"
format = 1
record = ["plant.x_p", "controller.e"]
experiment = { stop = 0.5 }
[[case]]
id = 3
set = { "plant.C_11" = 1e-12, "controller.reference" = "hold", "plant.n" = 2, "c.flag" = true }
[[case]]
id = 4
"#;
        let f = CasesFile::parse(text, Path::new("c.toml")).unwrap_or_default();
        assert_eq!(f.stop, Some(0.5));
        assert_eq!(f.record.as_ref().map(Vec::len), Some(2));
        assert_eq!(f.cases.len(), 2);
        let names: Vec<String> = f.cases[0].set.iter().map(|(r, _)| r.to_string()).collect();
        assert_eq!(
            names,
            ["plant.C_11", "controller.reference", "plant.n", "c.flag"]
        );
        assert_eq!(f.cases[0].set[0].1, Value::Real(1e-12));
        assert_eq!(f.cases[0].set[1].1, Value::Enum("hold".into()));
        assert_eq!(f.cases[0].set[2].1, Value::Integer(2));
        assert_eq!(f.cases[0].set[3].1, Value::Boolean(true));
        assert!(f.cases[1].set.is_empty());
    }

    #[test]
    fn refuses_bad_cases_files() {
        let bad = |text: &str| {
            CasesFile::parse(text, Path::new("c.toml"))
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default()
        };
        assert!(bad("format = 2").contains("unsupported cases format 2"));
        assert!(
            bad("format = 1\n[[case]]\nid = 0\nset = { \"plant\" = 1 }").contains("slave.variable")
        );
        assert!(bad("format = 1\n[[case]]\nid = 0\nset = { \"p.x\" = [1] }").contains("case 0"));
        assert!(bad("format = 1\nfoo = 1").contains("foo"));
    }

    #[test]
    fn json_strings_are_escaped() {
        assert_eq!(json_string("a\"b\\c\nd\u{1}"), "\"a\\\"b\\\\c\\nd\\u0001\"");
        assert_eq!(json_number(Some(0.25)), "2.5e-1");
        assert_eq!(json_number(Some(f64::NAN)), "null");
    }
}
