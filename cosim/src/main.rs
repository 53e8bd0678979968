//! The `cosim` command line: run a scenario to CSV, or check it against a reference CSV.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use cosim::check::{compare, validate_fmu, validate_model_descriptions, Tolerances};
use cosim::{CoSimulation, NameStyle, Progress, RunOptions, RunResult, Scenario, Table};
use model_description::validate::Severity;

const HELP: &str = "\
cosim — fixed-step co-simulation of FMI 2.0 and FMI 3.0 FMUs (HydraulicServo, JointSpaceController, ...)

USAGE:
    cosim run SCENARIO [--out FILE.csv] [--step S] [--tolerance R] [--progress]
                [--qualified-names]
    cosim check SCENARIO --reference REF.csv [--rtol R] [--atol A] [--atol-COLUMN A]...
                [--out FILE.csv] [--step S] [--tolerance R] [--progress] [--qualified-names]
    cosim validate FMU...
    cosim batch SCENARIO --cases CASES.toml --out PREFIX
    cosim export-ssp SCENARIO.toml --out FILE.ssp [--fmu-dir DIR]
    cosim linearize FMU [--at T] [--step S] [--set NAME=VALUE]... [--json FILE] [--bode FILE.png]
    cosim linearize SCENARIO [--at T] [--differences] [--json FILE]
    cosim --help

SCENARIO is a TOML scenario file (format: scenarios/README.md) or an SSP 1.0
archive FILE.ssp (SystemStructure.ssd and the FMUs inside; or a bare .ssd file).

COMMANDS:
    run     Run the FMUs of the scenario and write every recorded variable at every
            communication point as CSV to FILE (parent folders are created) or,
            without --out, to stdout.
    check   The CI co-simulation check: validate the FMUs' model descriptions, run the
            scenario and compare every column with the reference CSV. A value passes when
            |actual - reference| <= atol + rtol*|reference|; prints the worst mismatch per
            column. Exit code 1 on any mismatch or problem, including a model-description
            warning (the check is strict).
    validate
            The strict FMI 2.0 check of each FMU's model description (FMU: an .fmu
            archive or an unpacked FMU folder): prints every problem with the rule it
            breaks (FMI 2.0 §...) and its severity: `error` (run and check refuse to
            load such an FMU: names, value references or indices that are ambiguous or
            out of range) or `warning` (a breach the ecosystem tolerates: the FMU loads,
            and run and check print it on stderr when they load the FMU). Exit code 0
            when no FMU has a problem, 1 when any has one of either severity.
    batch   Run many cases of one scenario (design studies: python/study, studies/README.md).
            CASES.toml lists per-case parameter overrides (`[[case]]` id, set =
            { \"plant.C_11\" = 1e-12, ... }; optional record list and experiment). Each
            FMU is loaded once; every case runs on fresh instances exactly as `cosim run`
            runs the scenario with those values written into it (the same bits). Writes
            PREFIX.jsonl (a header line, then one JSON line per case as it ends: ok with
            rows and offset, or the error and its stage) and PREFIX.f64 (the trajectories,
            little-endian f64, row by row). A failed case is a line, not a stop; exit
            code 1 only when the batch as a whole cannot run. Format: cosim/src/batch.rs.
    export-ssp
            Write the system of a TOML scenario as an SSP 1.0 archive: its
            SystemStructure.ssd (components, connectors, parameters, connections, the
            default experiment; the step and the recorded variables in cosim's
            annotation, the step also in libcosim's) and the FMUs under resources/.
            The same inputs give the same bytes. `cosim run FILE.ssp` gives the same
            CSV as `cosim run SCENARIO.toml`.

    linearize
            The state-space model of one FMU from its directional derivatives
            (providesDirectionalDerivative): instantiated, the --set parameters applied,
            initialized at t = 0 from its start values, advanced to --at T (default 0)
            in steps of --step S (default 1e-3) with the inputs at their start values;
            then A = d der/dx, B = d der/du, C = dy/dx, D = dy/du over the states of
            its ModelStructure/Derivatives, its continuous Real inputs and its Real
            outputs. Prints the eigenvalues of A (frequency, damping) and the least
            damped oscillatory mode (omega_h, zeta_h) with the bound 2*zeta_h*omega_h of
            a valve-controlled servo's velocity gain. --json FILE writes states, inputs,
            outputs (names), time, x, u, A, B, C, D (row-major lists of rows) and
            eigenvalues (re, im, frequency_hz, damping), least_damped_shape (each state's
            share of the least damped mode, |v_k/nominal_k|^2 summing to 1, or null; the
            report names the states above 5 %). --bode FILE.png draws, per input, the
            magnitude (dB) and phase of the outputs that are states (all outputs if none
            is) from a tenth of the slowest mode to ten times the fastest oscillatory one.
            --set NAME=VALUE: a number, true
            or false, or an enumeration item.
            With a SCENARIO (every FMU interface = \"me\"): the closed loop's A at the
            communication point nearest --at T of its run (states instance.state, no
            inputs or outputs), by the chain rule over each FMU's directional
            derivatives (central differences for an FMU without them); --differences
            forms it by central differences of the coupled derivatives instead. Prints
            its eigenvalues and whether the loop is stable there.

OPTIONS:
    --out FILE.csv       Where to write the result (check: optional copy of the result)
    --progress           Progress lines on stderr every 10 % (default: only when the run
                         takes more than about 1 s)
    --qualified-names    Always name columns plant.x_p, controller.e, ... (default: the
                         plain variable name when no other recorded variable has it)
    --step S             The communication step (s) of an .ssp (SSP 1.0 has none; default:
                         the step of the file's cosim or libcosim annotation)
    --tolerance R        The relative tolerance of the Model Exchange integration
                         (FMUs with interface = \"me\"; default 1e-6; atol = R times each
                         state's nominal); co-simulation FMUs keep their own
    --fmu-dir DIR        export-ssp: take each FMU from DIR by its file name instead of
                         the scenario's path (e.g. another build's folder)
    --reference REF.csv  The stored reference result (check)
    --rtol R             Relative tolerance (default 1e-6)
    --atol A             Absolute tolerance of every column (default: rtol times the
                         column's largest |reference| value, at least 1e-9)
    --atol-COLUMN A      Absolute tolerance of one column, e.g. --atol-x_p 1e-9

CSV: header `time,<columns>`, SI values in Rust's shortest round-trip form ({:e}).
Exit codes: 0 success, 1 failed run, check or validation, 2 usage error.
";

struct Args {
    command: String,
    scenario: PathBuf,
    /// The FMUs of `validate`.
    fmus: Vec<PathBuf>,
    /// The cases file of `batch`.
    cases: Option<PathBuf>,
    out: Option<PathBuf>,
    reference: Option<PathBuf>,
    step: Option<f64>,
    /// `--tolerance` of run/check: the Model Exchange integration's relative tolerance.
    tolerance: Option<f64>,
    fmu_dir: Option<PathBuf>,
    progress: bool,
    names: NameStyle,
    tolerances: Tolerances,
    /// linearize: the operating point's time, the JSON file, the parameters.
    at: f64,
    /// `--differences` of linearize: central differences instead of the chain rule.
    differences: bool,
    json: Option<PathBuf>,
    /// `--bode FILE.png` of linearize (an FMU).
    bode: Option<PathBuf>,
    set: Vec<(String, cosim::Value)>,
}

/// `--set NAME=VALUE`: a number, a Boolean, or an enumeration item (or String).
fn parse_set(text: &str) -> Result<(String, cosim::Value), String> {
    let (name, value) = text
        .split_once('=')
        .filter(|(n, _)| !n.is_empty())
        .ok_or_else(|| format!("--set needs NAME=VALUE, got {text:?}"))?;
    let value = match value {
        "true" => cosim::Value::Boolean(true),
        "false" => cosim::Value::Boolean(false),
        v => match v.parse::<f64>() {
            Ok(x) if x.is_finite() => cosim::Value::Real(x),
            Ok(_) => return Err(format!("--set {name}: {v} is not finite")),
            Err(_) => cosim::Value::Enum(v.to_owned()),
        },
    };
    Ok((name.to_owned(), value))
}

fn parse_number(flag: &str, text: &str) -> Result<f64, String> {
    text.parse::<f64>()
        .ok()
        .filter(|x| x.is_finite() && *x >= 0.0)
        .ok_or_else(|| format!("{flag} needs a number ≥ 0, got {text:?}"))
}

fn parse_args(raw: Vec<String>) -> Result<Option<Args>, String> {
    if raw.is_empty() {
        return Err("missing command (run, check, validate or export-ssp)".into());
    }
    if raw.iter().any(|a| a == "--help" || a == "-h") || raw[0] == "help" {
        return Ok(None);
    }
    let command = raw[0].clone();
    if ![
        "run",
        "check",
        "validate",
        "batch",
        "export-ssp",
        "linearize",
    ]
    .contains(&command.as_str())
    {
        return Err(format!(
            "unknown command {command:?} (run, check, validate, batch, export-ssp or linearize)"
        ));
    }
    let mut scenario = None;
    let mut args = Args {
        command,
        scenario: PathBuf::new(),
        fmus: Vec::new(),
        cases: None,
        out: None,
        reference: None,
        step: None,
        tolerance: None,
        fmu_dir: None,
        progress: false,
        names: NameStyle::PlainWhenUnambiguous,
        tolerances: Tolerances::default(),
        at: 0.0,
        differences: false,
        json: None,
        bode: None,
        set: Vec::new(),
    };
    if args.command == "validate" {
        for arg in raw.into_iter().skip(1) {
            if arg.starts_with('-') {
                return Err(format!("unknown option {arg:?} for `cosim validate`"));
            }
            args.fmus.push(PathBuf::from(arg));
        }
        if args.fmus.is_empty() {
            return Err("validate needs at least one FMU (.fmu archive or unpacked folder)".into());
        }
        return Ok(Some(args));
    }
    let mut rest = raw.into_iter().skip(1);
    while let Some(arg) = rest.next() {
        let (flag, inline) = match arg.split_once('=') {
            Some((f, v)) if f.starts_with("--") => (f.to_owned(), Some(v.to_owned())),
            _ => (arg.clone(), None),
        };
        let mut value = |flag: &str| {
            inline
                .clone()
                .or_else(|| rest.next())
                .ok_or_else(|| format!("{flag} needs a value"))
        };
        match flag.as_str() {
            "--out" if args.command != "linearize" => {
                args.out = Some(PathBuf::from(value("--out")?))
            }
            "--json" if args.command == "linearize" => {
                args.json = Some(PathBuf::from(value("--json")?))
            }
            "--bode" if args.command == "linearize" => {
                args.bode = Some(PathBuf::from(value("--bode")?))
            }
            "--differences" if args.command == "linearize" => args.differences = true,
            "--at" if args.command == "linearize" => {
                args.at = parse_number("--at", &value("--at")?)?
            }
            "--set" if args.command == "linearize" => args.set.push(parse_set(&value("--set")?)?),
            "--cases" if args.command == "batch" => {
                args.cases = Some(PathBuf::from(value("--cases")?))
            }
            "--fmu-dir" if args.command == "export-ssp" => {
                args.fmu_dir = Some(PathBuf::from(value("--fmu-dir")?))
            }
            "--step" if !["export-ssp", "batch"].contains(&args.command.as_str()) => {
                let text = value("--step")?;
                let step = text
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite() && *x > 0.0);
                args.step =
                    Some(step.ok_or_else(|| format!("--step needs a number > 0, got {text:?}"))?);
            }
            "--tolerance" if ["run", "check"].contains(&args.command.as_str()) => {
                let text = value("--tolerance")?;
                let r = text
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite() && *x > 0.0 && *x < 1.0);
                args.tolerance = Some(r.ok_or_else(|| {
                    format!("--tolerance needs a number in (0, 1), got {text:?}")
                })?);
            }
            "--progress" if !["export-ssp", "batch"].contains(&args.command.as_str()) => {
                args.progress = true
            }
            "--qualified-names" if args.command != "export-ssp" => {
                args.names = NameStyle::Qualified
            }
            "--reference" if args.command == "check" => {
                args.reference = Some(PathBuf::from(value("--reference")?))
            }
            "--rtol" if args.command == "check" => {
                args.tolerances.rtol = parse_number("--rtol", &value("--rtol")?)?
            }
            "--atol" if args.command == "check" => {
                args.tolerances.atol = Some(parse_number("--atol", &value("--atol")?)?)
            }
            f if args.command == "check" && f.starts_with("--atol-") && f.len() > 7 => {
                let column = f["--atol-".len()..].to_owned();
                let a = parse_number(f, &value(f)?)?;
                args.tolerances.column_atol.push((column, a));
            }
            f if f.starts_with('-') => {
                return Err(format!("unknown option {f:?} for `cosim {}`", args.command))
            }
            _ if scenario.is_none() => scenario = Some(PathBuf::from(arg)),
            _ => return Err(format!("unexpected argument {arg:?}")),
        }
    }
    args.scenario = scenario.ok_or(if args.command == "linearize" {
        "missing the FMU"
    } else {
        "missing the SCENARIO file"
    })?;
    if args.command == "check" && args.reference.is_none() {
        return Err("check needs --reference REF.csv".into());
    }
    if args.command == "batch" && (args.cases.is_none() || args.out.is_none()) {
        return Err("batch needs --cases CASES.toml and --out PREFIX".into());
    }
    if args.command == "export-ssp" && args.out.is_none() {
        return Err("export-ssp needs --out FILE.ssp".into());
    }
    let fmu = args
        .scenario
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("fmu"));
    if args.bode.is_some() && !fmu {
        return Err(
            "--bode draws an FMU's input-output response (a scenario's closed loop has no inputs)"
                .into(),
        );
    }
    if args.step.is_some() && !cosim::ssp::is_ssp(&args.scenario) && args.command != "linearize" {
        return Err("--step is for .ssp files (a TOML scenario gives [experiment] step)".into());
    }
    Ok(Some(args))
}

fn summarize(result: &RunResult) {
    let mut err = std::io::stderr();
    const SHOWN: usize = 20;
    for entry in result.log.iter().take(SHOWN) {
        let _ = writeln!(err, "cosim: FMU log: {entry}");
    }
    if result.log.len() > SHOWN {
        let _ = writeln!(
            err,
            "cosim: ... and {} more FMU messages",
            result.log.len() - SHOWN
        );
    }
    let s = &result.stats;
    let time = result.recording.time();
    let span = match (time.first(), time.last()) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    };
    let wall = s.simulation.as_secs_f64();
    let _ = writeln!(
        err,
        "cosim: {} communication points, {span} s simulated in {wall:.3} s wall ({:.3} s wall per simulated s)",
        time.len(),
        if span > 0.0 { wall / span } else { 0.0 }
    );
    if let Some(me) = &s.model_exchange {
        let i = me.integrator;
        let _ = writeln!(
            err,
            "cosim: Model Exchange: {} steps ({} rejected), {} derivative evaluations, {} Jacobians; events: {} state, {} time, {} step",
            i.steps, i.rejected, i.rhs_evals, i.jacobians, me.state_events, me.time_events, me.step_events
        );
        if let Some(t) = me.terminated {
            let _ = writeln!(
                err,
                "cosim: an FMU ended the simulation at t = {t} s (terminateSimulation)"
            );
        }
    }
}

/// The warnings the importer kept when it loaded the scenario's FMUs (breaches of FMI 2.0
/// rules that do not make running unsafe), once per FMU file, on stderr.
fn print_load_warnings(sim: &CoSimulation) {
    let mut err = std::io::stderr();
    let mut seen: Vec<&std::path::Path> = Vec::new();
    for slave in sim.slaves() {
        if seen.contains(&slave.archive()) {
            continue;
        }
        seen.push(slave.archive());
        for problem in slave.fmu().warnings() {
            let _ = writeln!(
                err,
                "cosim: warning: {}: {problem}",
                slave.archive().display()
            );
        }
    }
}

/// `cosim validate`: every problem of every FMU on stdout; whether there were none.
fn validate(fmus: &[PathBuf]) -> bool {
    let mut clean = true;
    for fmu in fmus {
        let shown = fmu.display();
        match validate_fmu(fmu) {
            Ok(problems) if problems.is_empty() => println!("{shown}: no problems"),
            Ok(problems) => {
                clean = false;
                for p in &problems {
                    println!("{shown}: {}: {p}", p.severity);
                }
                let errors = problems
                    .iter()
                    .filter(|p| p.severity == Severity::Refuse)
                    .count();
                let warnings = problems.len() - errors;
                let verdict = if errors > 0 {
                    "cosim refuses to load it"
                } else {
                    "cosim loads it with these warnings"
                };
                println!("{shown}: errors: {errors}, warnings: {warnings} ({verdict})");
            }
            Err(e) => {
                clean = false;
                println!("{shown}: error: {e}");
            }
        }
    }
    clean
}

fn run(args: &Args) -> Result<bool, String> {
    if args.command == "validate" {
        return Ok(validate(&args.fmus));
    }
    if let ("batch", Some(cases), Some(out)) = (args.command.as_str(), &args.cases, &args.out) {
        let summary =
            cosim::batch::run_file(&args.scenario, cases, out).map_err(|e| e.to_string())?;
        eprintln!(
            "cosim: batch of {} cases ({} failed): wrote {}.jsonl and {}.f64",
            summary.cases,
            summary.failed,
            out.display(),
            out.display()
        );
        return Ok(true);
    }
    if args.command == "export-ssp" {
        return export_ssp(args).map(|()| true);
    }
    if args.command == "linearize" {
        return linearize(args).map(|()| true);
    }
    let scenario = load_scenario(args)?;
    let options = RunOptions {
        progress: if args.progress {
            Progress::Always
        } else {
            Progress::Auto
        },
        names: args.names,
        tolerance: args.tolerance,
        ..RunOptions::default()
    };
    let sim = scenario.instantiate().map_err(|e| e.to_string())?;
    print_load_warnings(&sim);
    let problems = if args.command == "check" {
        validate_model_descriptions(&sim)
    } else {
        Vec::new()
    };
    let result = sim
        .run(&scenario.experiment, &options)
        .map_err(|e| e.to_string())?;
    summarize(&result);
    let table = &result.recording.table;
    match &args.out {
        Some(path) => {
            table.save_csv(path).map_err(|e| e.to_string())?;
            eprintln!("cosim: wrote {}", path.display());
        }
        None if args.command == "run" => {
            let stdout = std::io::stdout();
            let mut lock = std::io::BufWriter::new(stdout.lock());
            table
                .write_csv(&mut lock)
                .map_err(|e| format!("cannot write to stdout: {e}"))?;
        }
        None => {}
    }
    let Some(reference_path) = &args.reference else {
        return Ok(true);
    };
    let reference = Table::load_csv(reference_path).map_err(|e| e.to_string())?;
    let mut report = compare(table, &reference, &args.tolerances);
    report.problems.splice(0..0, problems);
    println!(
        "cosim check {} against {} (rtol {})",
        args.scenario.display(),
        reference_path.display(),
        args.tolerances.rtol
    );
    println!("{report}");
    Ok(report.passed())
}

/// `cosim linearize`: the report on stdout, the JSON to `--json`.
/// The scenario file or SSP archive of `args` (an archive's step from `--step` or its
/// annotation).
fn load_scenario(args: &Args) -> Result<Scenario, String> {
    if cosim::ssp::is_ssp(&args.scenario) {
        cosim::ssp::load(&args.scenario, &cosim::ssp::Options { step: args.step })
    } else {
        Scenario::load(&args.scenario)
    }
    .map_err(|e| e.to_string())
}

fn linearize(args: &Args) -> Result<(), String> {
    let is_fmu = args
        .scenario
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("fmu"));
    let s = if is_fmu {
        let step = args.step.unwrap_or(1e-3);
        cosim::linearize::linearize_fmu(&args.scenario, &args.set, args.at, step)
    } else {
        let scenario = load_scenario(args)?;
        let options = RunOptions {
            progress: Progress::Never,
            linearize_at: Some(args.at),
            linearize_by_differences: args.differences,
            ..RunOptions::default()
        };
        scenario
            .run(&options)
            .map(|r| r.linearization)
            .and_then(|l| {
                l.ok_or_else(|| cosim::Error::Experiment {
                    message: "the run ended before the linearisation".into(),
                })
            })
    }
    .map_err(|e| e.to_string())?;
    print!("{}", cosim::linearize::report(&args.scenario, &s));
    if let Some(path) = &args.bode {
        cosim::linearize::bode(&s, path).map_err(|e| e.to_string())?;
        eprintln!("cosim: wrote {}", path.display());
    }
    if let Some(path) = &args.json {
        std::fs::write(path, s.to_json())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        eprintln!("cosim: wrote {}", path.display());
    }
    Ok(())
}

/// `cosim export-ssp`: the TOML scenario's system as an SSP archive named after the output
/// file (`Fig8.ssp`: system `Fig8`).
fn export_ssp(args: &Args) -> Result<(), String> {
    if cosim::ssp::is_ssp(&args.scenario) {
        return Err(format!(
            "{}: export-ssp reads a TOML scenario",
            args.scenario.display()
        ));
    }
    let scenario = Scenario::load(&args.scenario).map_err(|e| e.to_string())?;
    let out = args
        .out
        .as_deref()
        .ok_or("export-ssp needs --out FILE.ssp")?;
    let name = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "system".into());
    cosim::ssp::export(&scenario, &name, out, args.fmu_dir.as_deref())
        .map_err(|e| e.to_string())?;
    eprintln!("cosim: wrote {}", out.display());
    Ok(())
}

fn main() -> ExitCode {
    let args = match parse_args(std::env::args().skip(1).collect()) {
        Ok(Some(args)) => args,
        Ok(None) => {
            print!("{HELP}");
            return ExitCode::SUCCESS;
        }
        Err(message) => {
            eprintln!("cosim: {message}\nusage: cosim run SCENARIO [--out FILE.csv] | cosim check SCENARIO --reference REF.csv | cosim validate FMU... | cosim batch SCENARIO --cases CASES.toml --out PREFIX | cosim export-ssp SCENARIO.toml --out FILE.ssp (see cosim --help)");
            return ExitCode::from(2);
        }
    };
    match run(&args) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(message) => {
            eprintln!("cosim: error: {message}");
            ExitCode::from(1)
        }
    }
}
