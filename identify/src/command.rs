//! The `identify` command: argument parsing, reading the CSV, running an identification,
//! printing the table and writing `<kind>.toml`, `<kind>.json` and `<kind>.png`.

use std::path::PathBuf;

use crate::csv::{Column, Table};
use crate::diff::SavGol;
use crate::error::{Error, Result};
use crate::friction::{self, FrictionData, FrictionOptions};
use crate::hose::{self, HoseData, HoseOptions};
use crate::output::{number, ParamSet};
use crate::plot::{self, axis_label, Panel, Series, Style};
use crate::units::Quantity;
use crate::valve::{self, Path as ValvePath, ValveData, ValveOptions};

/// The `--help` text.
pub const HELP: &str = "\
identify: the plant's parameters from measurements (paper section IV.B)

usage:
  identify hose FILE.csv [--out DIR] [--line 11|12] [--window N] [--order N] [--groups N] [--robust N]
  identify valve FILE.csv [--out DIR] [--i_N A] [--dp_N Pa] [--dp_reg Pa]
  identify friction FILE.csv [--out DIR] [--v_th m/s] [--b_pin N.m.s]
  identify --help

FILE.csv: comma separated, one header line `name [unit],...`, '#' comment lines and quoted
cells allowed; errors name FILE:LINE and the column.
Units: SI or bar, kPa, MPa, psi, l/min, l/s, mA, mm/s, ms, mm, kN (converted to SI).

hose: columns t [s], p_in, p_m, p_out (pressures), Q_in, Q_out (flows) of eq. (7):
  p_in - p_m = R*Q_in,  p_m - p_out = I*dQ_out/dt,  Q_in - Q_out = C*dp_m/dt.
  The supply hose: p_in = p_s, p_m = p_C11, p_out = p_P, Q_in = Q_s, Q_out = Q_11 (these FMU
  names are accepted too). The return hose (--line 12): p_in = p_T, p_m = p_C12, p_out = p_R,
  Q_in = -Q_T, Q_out = -Q_12. Uniform sampling required.
  --window N, --order N  Savitzky-Golay smoother (default 41 samples, order 3)
  --groups N             groups of the paper's procedure (default 4)
  --robust N             Huber reweighting passes (default 10; 0 = plain least squares)
  Writes R_11, I_11, C_11 (or R_12, I_12, C_12).
valve: columns i (current), Q (flow), dp (pressure drop), path (main | leakage) of eq. (5):
  main: Q = (K_1*|i| + K_0)*s(dp), leakage: Q = K_0*s(dp), s(dp) = dp/(dp^2 + dp_reg^2)^(1/4).
  Writes K_0 and Q_N = K_1*i_N*sqrt(dp_N) (i_N, dp_N: the plant defaults 0.015 A, 35e5 Pa
  unless given; given ones are written too). Also valve_fig4.csv (the fitted Fig. 4 curves).
friction: columns v (velocity), F (friction force), optional x_p (position, for the pin term):
  F = [F_c + (F_s - F_c)*exp(-(v/v_s)^2)]*tanh(v/v_th) + sigma*v + b_pin*phi'^2*v.
  v_th and b_pin are known (plant defaults 1e-3 m/s, 1.44e-7 N.m.s, unless given).
  Writes F_c, F_s, v_s, sigma.

Output (in DIR, default .): KIND.toml (the plant's [[fmu]] entry of a scenario file), KIND.json (fmpy
start_values), KIND.png (the fit against the data); a table on standard output.
Bad data (missing column, unknown unit, NaN, constant column, too few samples,
ill-conditioned problem) is an error naming the cause; exit code 1 (2 for usage errors).
";

/// A parsed command line.
#[derive(Debug)]
pub struct Args {
    pub kind: String,
    pub file: PathBuf,
    pub out: PathBuf,
    pub options: Vec<(String, String)>,
}

/// Parses the arguments after the program name. `Ok(None)` is a request for help.
pub fn parse_args(args: &[String]) -> Result<Option<Args>> {
    if args.is_empty()
        || args
            .iter()
            .any(|a| a == "--help" || a == "-h" || a == "help")
    {
        return Ok(None);
    }
    let kind = args[0].clone();
    if !["hose", "valve", "friction"].contains(&kind.as_str()) {
        return Err(Error::Invalid(format!(
            "unknown kind `{kind}`: expected hose, valve or friction (see --help)"
        )));
    }
    let mut file = None;
    let mut out = PathBuf::from(".");
    let mut options = Vec::new();
    let mut it = args[1..].iter();
    while let Some(a) = it.next() {
        if let Some(name) = a.strip_prefix("--") {
            let value = it
                .next()
                .ok_or_else(|| Error::Invalid(format!("option --{name} needs a value")))?;
            if name == "out" {
                out = PathBuf::from(value);
            } else {
                options.push((name.to_string(), value.clone()));
            }
        } else if file.is_none() {
            file = Some(PathBuf::from(a));
        } else {
            return Err(Error::Invalid(format!("unexpected argument `{a}`")));
        }
    }
    let file = file.ok_or_else(|| Error::Invalid(format!("identify {kind}: no CSV file given")))?;
    Ok(Some(Args {
        kind,
        file,
        out,
        options,
    }))
}

/// Option values, each taken once; unknown options are errors.
struct Options<'a> {
    given: &'a [(String, String)],
    known: &'static [&'static str],
}

impl Options<'_> {
    fn check(&self) -> Result<()> {
        for (name, _) in self.given {
            if !self.known.contains(&name.as_str()) {
                return Err(Error::Invalid(format!(
                    "unknown option --{name} (accepted: --out, {})",
                    self.known
                        .iter()
                        .map(|k| format!("--{k}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        }
        Ok(())
    }

    fn number(&self, name: &str) -> Result<Option<f64>> {
        match self.given.iter().rev().find(|(n, _)| n == name) {
            None => Ok(None),
            Some((_, v)) => v
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .map(Some)
                .ok_or_else(|| Error::Invalid(format!("--{name} {v}: not a number"))),
        }
    }

    fn count(&self, name: &str) -> Result<Option<usize>> {
        match self.given.iter().rev().find(|(n, _)| n == name) {
            None => Ok(None),
            Some((_, v)) => v
                .parse::<usize>()
                .map(Some)
                .map_err(|_| Error::Invalid(format!("--{name} {v}: not a whole number"))),
        }
    }
}

/// What a run produced: the printed report and the files written.
pub struct Outcome {
    pub report: String,
    pub files: Vec<PathBuf>,
}

/// Runs a parsed command.
pub fn run(args: &Args) -> Result<Outcome> {
    let table = Table::read(&args.file)?;
    let source = args.file.display().to_string();
    let (report, params, panels, extra) = match args.kind.as_str() {
        "hose" => run_hose(&table, &args.options, &source)?,
        "valve" => run_valve(&table, &args.options, &source)?,
        _ => run_friction(&table, &args.options, &source)?,
    };
    std::fs::create_dir_all(&args.out).map_err(|e| Error::Io {
        path: args.out.display().to_string(),
        reason: e.to_string(),
    })?;
    let write = |name: &str, body: &str| -> Result<PathBuf> {
        let path = args.out.join(name);
        std::fs::write(&path, body).map_err(|e| Error::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        Ok(path)
    };
    let mut files = vec![
        write(&format!("{}.toml", args.kind), &params.to_toml())?,
        write(&format!("{}.json", args.kind), &params.to_json())?,
    ];
    let png = args.out.join(format!("{}.png", args.kind));
    plot::draw(&panels, 900, 300, &png)?;
    files.push(png);
    for (name, body) in extra {
        files.push(write(&name, &body)?);
    }
    let mut report = report;
    report.push_str(&format!("\nscenario entry:\n{}", params.to_toml()));
    for f in &files {
        report.push_str(&format!("wrote {}\n", f.display()));
    }
    Ok(Outcome { report, files })
}

type Produced = (String, ParamSet, Vec<Panel>, Vec<(String, String)>);

fn numeric(table: &Table, names: &[&str], q: Quantity) -> Result<Vec<f64>> {
    table.numeric(names, q)
}

fn row(name: &str, e: &hose::Estimate, unit: &str, extra: &str) -> String {
    format!(
        "  {name:<7} {:>13} ± {:<10} ({:.2} %) {unit:<14}{extra}\n",
        number_short(e.value),
        number_short(e.std_err),
        100.0 * e.std_err / e.value.abs(),
    )
}

fn number_short(v: f64) -> String {
    format!("{v:.5e}")
}

/// At most `n` evenly spaced samples of `x` (for plotting long records).
fn decimate(x: &[f64], n: usize) -> Vec<f64> {
    let step = x.len().div_ceil(n.max(1)).max(1);
    x.iter().step_by(step).copied().collect()
}

fn run_hose(table: &Table, given: &[(String, String)], source: &str) -> Result<Produced> {
    let o = Options {
        given,
        known: &["line", "window", "order", "groups", "robust"],
    };
    o.check()?;
    let mut opts = HoseOptions::default();
    if let Some(w) = o.count("window")? {
        opts.sg.window = w;
    }
    if let Some(k) = o.count("order")? {
        opts.sg.order = k;
    }
    if let Some(g) = o.count("groups")? {
        opts.groups = g;
    }
    if let Some(r) = o.count("robust")? {
        opts.robust_iterations = r;
    }
    let line = o.count("line")?.unwrap_or(11);
    if line != 11 && line != 12 {
        return Err(Error::Invalid(format!(
            "--line {line}: 11 (supply) or 12 (return)"
        )));
    }
    let data = HoseData {
        t: numeric(table, &["t", "time"], Quantity::Time)?,
        p_in: numeric(table, &["p_in", "p_s", "p_T"], Quantity::Pressure)?,
        p_m: numeric(table, &["p_m", "p_C11", "p_C12"], Quantity::Pressure)?,
        p_out: numeric(table, &["p_out", "p_P", "p_R"], Quantity::Pressure)?,
        q_in: numeric(table, &["Q_in", "Q_s"], Quantity::Flow)?,
        q_out: numeric(table, &["Q_out", "Q_11"], Quantity::Flow)?,
    };
    let fit = hose::identify(&data, &opts)?;
    let SavGol { window, order } = opts.sg;
    let (r, i, c) = (
        format!("R_{line}"),
        format!("I_{line}"),
        format!("C_{line}"),
    );
    let mut rep = format!("hose {line} from {source}: {} samples used, Savitzky-Golay window {window} / order {order}, {} Huber passes\n", fit.samples, opts.robust_iterations);
    rep.push_str(&format!(
        "  {:<7} {:>13}   {:<10} {:9} {:<14}paper procedure ({} groups)\n",
        "param", "estimate", "std err", "", "unit", opts.groups
    ));
    rep.push_str(&row(&r, &fit.r, "N.s/m5", &number_short(fit.paper[0])));
    rep.push_str(&row(&i, &fit.i, "kg/m4", &number_short(fit.paper[1])));
    rep.push_str(&row(&c, &fit.c, "m5/N", &number_short(fit.paper[2])));
    rep.push_str(&format!(
        "  residual RMS: {:.3e} Pa (7a, R), {:.3e} Pa (7a, I), {:.3e} m3/s (7b); relative {:.3}, {:.3}, {:.3}\n",
        fit.residual_rms[0], fit.residual_rms[1], fit.residual_rms[2], fit.residual_rel[0], fit.residual_rel[1], fit.residual_rel[2]
    ));
    rep.push_str(&format!(
        "  condition number {:.3e}; errors-in-variables correction factors {:.4}, {:.4}, {:.4}\n",
        fit.condition,
        1.0 / fit.attenuation[0],
        1.0 / fit.attenuation[1],
        1.0 / fit.attenuation[2]
    ));
    for (g, m) in fit.paper_groups.iter().enumerate() {
        rep.push_str(&format!(
            "  paper group {}: R {} I {} C {}\n",
            g + 1,
            number_short(m[0]),
            number_short(m[1]),
            number_short(m[2])
        ));
    }
    let mut p = ParamSet::default();
    p.comments.push(format!(
        "identify hose {source}: eq. (7), least squares over {} samples",
        fit.samples
    ));
    p.comments.push(format!(
        "residual RMS {:.3e} Pa, {:.3e} Pa, {:.3e} m3/s; condition number {:.3e}",
        fit.residual_rms[0], fit.residual_rms[1], fit.residual_rms[2], fit.condition
    ));
    p.push(
        &r,
        fit.r.value,
        format!("± {:.3e} N.s/m5 (standard error)", fit.r.std_err),
    );
    p.push(&i, fit.i.value, format!("± {:.3e} kg/m4", fit.i.std_err));
    p.push(&c, fit.c.value, format!("± {:.3e} m5/N", fit.c.std_err));
    let s = &fit.series;
    let t = decimate(&s.t, 3000);
    let panel = |title: &str, y: String, k: usize, scale: f64, fit_label: &str| Panel {
        title: title.into(),
        x_label: axis_label("t", "s"),
        y_label: y,
        series: vec![
            Series {
                label: "measured".into(),
                x: t.clone(),
                y: decimate(&s.measured[k], 3000)
                    .iter()
                    .map(|v| v * scale)
                    .collect(),
                color: plot::BLUE,
                style: Style::Line,
            },
            Series {
                label: fit_label.into(),
                x: t.clone(),
                y: decimate(&s.fitted[k], 3000)
                    .iter()
                    .map(|v| v * scale)
                    .collect(),
                color: plot::ORANGE,
                style: Style::Line,
            },
        ],
    };
    let panels = vec![
        panel(
            &format!("Eq. (7a) resistance: p_in − p_m = R·Q_in, {r}"),
            axis_label("p_in − p_m", "bar"),
            0,
            1e-5,
            "R·Q_in (fit)",
        ),
        panel(
            &format!("Eq. (7a) inertance: p_m − p_out = I·dQ_out/dt, {i}"),
            axis_label("p_m − p_out", "bar"),
            1,
            1e-5,
            "I·dQ_out/dt (fit)",
        ),
        panel(
            &format!("Eq. (7b) capacitance: Q_in − Q_out = C·dp_m/dt, {c}"),
            axis_label("Q_in − Q_out", "l/min"),
            2,
            6e4,
            "C·dp_m/dt (fit)",
        ),
    ];
    Ok((rep, p, panels, Vec::new()))
}

fn paths(table: &Table, col: &Column) -> Result<Vec<ValvePath>> {
    table
        .text(col)
        .into_iter()
        .map(|(line, cell)| match cell.to_ascii_lowercase().as_str() {
            "main" | "m" | "1" => Ok(ValvePath::Main),
            "leakage" | "leak" | "l" | "0" => Ok(ValvePath::Leakage),
            _ => Err(table.cell_error(
                col,
                line,
                format!("`{cell}` is neither `main` nor `leakage`"),
            )),
        })
        .collect()
}

fn run_valve(table: &Table, given: &[(String, String)], source: &str) -> Result<Produced> {
    let o = Options {
        given,
        known: &["i_N", "dp_N", "dp_reg"],
    };
    o.check()?;
    let mut opts = ValveOptions::default();
    let (i_n, dp_n, dp_reg) = (o.number("i_N")?, o.number("dp_N")?, o.number("dp_reg")?);
    if let Some(v) = i_n {
        opts.i_n = v;
    }
    if let Some(v) = dp_n {
        opts.dp_n = v;
    }
    if let Some(v) = dp_reg {
        opts.dp_reg = v;
    }
    let path_col = table.column(&["path"])?;
    let data = ValveData {
        i: numeric(table, &["i", "i_v"], Quantity::Current)?,
        q: numeric(table, &["Q"], Quantity::Flow)?,
        dp: numeric(table, &["dp"], Quantity::Pressure)?,
        path: paths(table, path_col)?,
    };
    let fit = valve::identify(&data, &opts)?;
    let mut rep = format!(
        "valve from {source}: {} main-path and {} leakage samples, dp_reg = {} Pa\n",
        fit.samples.0,
        fit.samples.1,
        number(opts.dp_reg)
    );
    rep.push_str(&row("K_1", &fit.k_1, "m3/(s.A.Pa0.5)", ""));
    rep.push_str(&row("K_0", &fit.k_0, "m3/(s.Pa0.5)", ""));
    rep.push_str(&format!("  Q_N = K_1 i_N sqrt(dp_N) = {:.5e} m3/s = {:.3} l/min with i_N = {} A, dp_N = {} Pa ({})\n", fit.q_n, fit.q_n * 6e4, number(opts.i_n), number(opts.dp_n), if i_n.is_some() || dp_n.is_some() { "given" } else { "plant defaults" }));
    rep.push_str(&format!(
        "  residual RMS {:.3e} m3/s (relative {:.4}); condition number {:.3e}\n",
        fit.residual_rms, fit.residual_rel, fit.condition
    ));
    let mut p = ParamSet::default();
    p.comments.push(format!(
        "identify valve {source}: eq. (5), K_1 = {:.6e} ± {:.3e} m3/(s.A.Pa0.5)",
        fit.k_1.value, fit.k_1.std_err
    ));
    p.comments.push(format!(
        "Q_N = K_1*i_N*sqrt(dp_N) with i_N = {} A, dp_N = {} Pa ({})",
        number(opts.i_n),
        number(opts.dp_n),
        if i_n.is_some() || dp_n.is_some() {
            "given, written below"
        } else {
            "the plant defaults"
        }
    ));
    let mut k_0 = fit.k_0.value;
    if k_0 < 0.0 {
        p.comments.push(format!(
            "K_0 estimate {k_0:.3e} < 0 (no measurable leakage) written as 0"
        ));
        rep.push_str("  warning: K_0 < 0, written as 0\n");
        k_0 = 0.0;
    }
    p.push("Q_N", fit.q_n, format!("m3/s = {:.3} l/min", fit.q_n * 6e4));
    p.push(
        "K_0",
        k_0,
        format!("± {:.3e} m3/(s.Pa0.5)", fit.k_0.std_err),
    );
    if let Some(v) = i_n {
        p.push("i_N", v, "A");
    }
    if let Some(v) = dp_n {
        p.push("dp_N", v, "Pa");
    }
    if let Some(v) = dp_reg {
        p.push("dp_reg", v, "Pa");
    }
    // Fig. 4(a): orifice function vs current; Fig. 4(b): flow vs pressure drop.
    let i_max = data.i.iter().fold(opts.i_n, |a, v| a.max(v.abs()));
    let grid: Vec<f64> = (0..=50).map(|k| i_max * k as f64 / 50.0).collect();
    let (main_pts, leak_pts): (Vec<&(f64, f64, ValvePath)>, Vec<_>) =
        fit.points.iter().partition(|p| p.2 == ValvePath::Main);
    let fig_a = Panel {
        title: "Fig. 4(a) orifice functions: main path K₁·|i| + K₀, leakage K₀".into(),
        x_label: axis_label("|i|", "mA"),
        y_label: axis_label("Q/s(Δp)", "m³/(s·√Pa)"),
        series: vec![
            Series {
                label: "main (data)".into(),
                x: main_pts.iter().map(|p| p.0 * 1e3).collect(),
                y: main_pts.iter().map(|p| p.1).collect(),
                color: plot::BLUE,
                style: Style::Markers,
            },
            Series {
                label: "leakage (data)".into(),
                x: leak_pts.iter().map(|p| p.0 * 1e3).collect(),
                y: leak_pts.iter().map(|p| p.1).collect(),
                color: plot::GREEN,
                style: Style::Markers,
            },
            Series {
                label: "K₁·|i| + K₀ (fit)".into(),
                x: grid.iter().map(|i| i * 1e3).collect(),
                y: grid.iter().map(|i| fit.orifice_function(*i).0).collect(),
                color: plot::ORANGE,
                style: Style::Line,
            },
            Series {
                label: "K₀ (fit)".into(),
                x: grid.iter().map(|i| i * 1e3).collect(),
                y: grid.iter().map(|i| fit.orifice_function(*i).1).collect(),
                color: plot::RED,
                style: Style::Line,
            },
        ],
    };
    let dp_max = data.dp.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    let dps: Vec<f64> = (0..=60).map(|k| dp_max * k as f64 / 60.0).collect();
    let colours = [plot::BLUE, plot::GREEN, plot::ORANGE];
    let mut fig_b = Panel {
        title: "Fig. 4(b) main-path flow at 30, 60, 100 % of the rated current i_N".into(),
        x_label: axis_label("Δp", "bar"),
        y_label: axis_label("Q", "l/min"),
        series: Vec::new(),
    };
    let mut csv = String::from("i [A],k_main [m3/(s.Pa0.5)],k_leakage [m3/(s.Pa0.5)]\n");
    for i in &grid {
        let (a, b) = fit.orifice_function(*i);
        csv.push_str(&format!("{},{},{}\n", number(*i), number(a), number(b)));
    }
    csv.push_str("\ndp [Pa],Q_30% [m3/s],Q_60% [m3/s],Q_100% [m3/s],Q_leakage [m3/s]\n");
    for (n, frac) in [0.3, 0.6, 1.0].iter().enumerate() {
        fig_b.series.push(Series {
            label: format!("i = {:.0} % of i_N", frac * 100.0),
            x: dps.iter().map(|d| d * 1e-5).collect(),
            y: dps
                .iter()
                .map(|d| fit.flow(*frac, opts.i_n, *d, opts.dp_reg).0 * 6e4)
                .collect(),
            color: colours[n],
            style: Style::Line,
        });
    }
    for d in &dps {
        let q: Vec<String> = [0.3, 0.6, 1.0]
            .iter()
            .map(|f| number(fit.flow(*f, opts.i_n, *d, opts.dp_reg).0))
            .collect();
        csv.push_str(&format!(
            "{},{},{}\n",
            number(*d),
            q.join(","),
            number(fit.flow(0.0, opts.i_n, *d, opts.dp_reg).1)
        ));
    }
    Ok((
        rep,
        p,
        vec![fig_a, fig_b],
        vec![("valve_fig4.csv".into(), csv)],
    ))
}

fn run_friction(table: &Table, given: &[(String, String)], source: &str) -> Result<Produced> {
    let o = Options {
        given,
        known: &["v_th", "b_pin"],
    };
    o.check()?;
    let mut opts = FrictionOptions::default();
    let (v_th, b_pin) = (o.number("v_th")?, o.number("b_pin")?);
    if let Some(v) = v_th {
        opts.v_th = v;
    }
    if let Some(v) = b_pin {
        opts.b_pin = v;
    }
    let x_p = match table.find(&["x_p"]) {
        Some(col) => Some(table.convert(col, Quantity::Length)?),
        None => None,
    };
    let data = FrictionData {
        v: numeric(table, &["v", "v_p"], Quantity::Velocity)?,
        f: numeric(table, &["F", "F_fr"], Quantity::Force)?,
        x_p,
    };
    let fit = friction::identify(&data, &opts)?;
    let mut rep = format!("friction from {source}: {} samples, v_th = {} m/s, b_pin = {} N.m.s (known), {} LM iterations\n", data.v.len(), number(opts.v_th), number(opts.b_pin), fit.iterations);
    rep.push_str(&row(
        "F_c",
        &fit.f_c,
        "N",
        &format!("start {:.4e}", fit.start.f_c),
    ));
    rep.push_str(&row(
        "F_s",
        &fit.f_s,
        "N",
        &format!("start {:.4e}", fit.start.f_s),
    ));
    rep.push_str(&row(
        "v_s",
        &fit.v_s,
        "m/s",
        &format!("start {:.4e}", fit.start.v_s),
    ));
    rep.push_str(&row(
        "sigma",
        &fit.sigma,
        "N.s/m",
        &format!("start {:.4e}", fit.start.sigma),
    ));
    rep.push_str(&format!(
        "  residual RMS {:.3e} N (relative {:.4}); condition number {:.3e}\n",
        fit.residual_rms, fit.residual_rel, fit.condition
    ));
    let mut p = ParamSet::default();
    p.comments.push(format!(
        "identify friction {source}: plant.md F_fr, Levenberg-Marquardt, residual RMS {:.3e} N",
        fit.residual_rms
    ));
    p.comments.push(format!(
        "known: v_th = {} m/s, b_pin = {} N.m.s",
        number(opts.v_th),
        number(opts.b_pin)
    ));
    let clamp = |name: &str, v: f64, rep: &mut String| {
        if v < 0.0 {
            rep.push_str(&format!("  warning: {name} < 0, written as 0\n"));
            0.0
        } else {
            v
        }
    };
    let f_c = clamp("F_c", fit.f_c.value, &mut rep);
    let f_s = clamp("F_s", fit.f_s.value, &mut rep);
    let sigma = clamp("sigma", fit.sigma.value, &mut rep);
    p.push("F_c", f_c, format!("± {:.3e} N", fit.f_c.std_err));
    p.push("F_s", f_s, format!("± {:.3e} N", fit.f_s.std_err));
    p.push(
        "v_s",
        fit.v_s.value,
        format!("± {:.3e} m/s", fit.v_s.std_err),
    );
    p.push("sigma", sigma, format!("± {:.3e} N.s/m", fit.sigma.std_err));
    if let Some(v) = v_th {
        p.push("v_th", v, "m/s");
    }
    if let Some(v) = b_pin {
        p.push("b_pin", v, "N.m.s");
    }
    let (lo, hi) = data
        .v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    let grid: Vec<f64> = (0..=400)
        .map(|k| lo + (hi - lo) * k as f64 / 400.0)
        .collect();
    let params = fit.params();
    let plant = servo_physics::PlantParams::default();
    let dphi = servo_physics::mechanism::beam::Beam::new(&plant.beam, plant.actuator.stroke)
        .kinematics(friction::DEFAULT_X_P)
        .dphi;
    let panel = Panel {
        title: "Fig. 5 friction force against piston velocity".into(),
        x_label: axis_label("v_p", "mm/s"),
        y_label: axis_label("F_fr", "N"),
        series: vec![
            Series {
                label: "data".into(),
                x: data.v.iter().map(|v| v * 1e3).collect(),
                y: data.f.clone(),
                color: plot::BLUE,
                style: Style::Markers,
            },
            Series {
                label: "fit".into(),
                x: grid.iter().map(|v| v * 1e3).collect(),
                y: grid
                    .iter()
                    .map(|v| friction::model(&params, &opts, *v, dphi))
                    .collect(),
                color: plot::ORANGE,
                style: Style::Line,
            },
        ],
    };
    Ok((rep, p, vec![panel], Vec::new()))
}
