//! Regression check of a run against a stored reference CSV.
//!
//! A value passes when `|actual − reference| ≤ atol_c + rtol·|reference|`. The absolute
//! tolerance of column `c` is, in this order: the one given for that column, the one given
//! for all columns, or `rtol · max(max|reference_c|, 1e-9)` (so a signal crossing zero is not
//! held to a relative tolerance at its zero, and a column that is zero up to round-off, as a
//! coordinate that symmetry keeps at zero, is held to 1e-9·rtol of its SI unit instead of to
//! its round-off). NaN matches only NaN. Columns are matched by header;
//! a column present on one side only, a different row count or a tolerance given for an
//! unknown column is a problem, and any problem or mismatch fails the check.

use std::fmt;

/// Smallest column scale of the default absolute tolerance (SI units): below it a column is
/// round-off around zero.
pub const SCALE_FLOOR: f64 = 1e-9;

use std::path::Path;

use fmi_import::ImportError;
use model_description::validate::{validate, Problem};

use crate::error::{Error, Result};
use crate::master::CoSimulation;
use crate::slave::TempDir;
use crate::table::Table;

/// Tolerances of a check.
#[derive(Clone, Debug, PartialEq)]
pub struct Tolerances {
    pub rtol: f64,
    /// Absolute tolerance for every column without its own.
    pub atol: Option<f64>,
    /// Per-column absolute tolerances, by header.
    pub column_atol: Vec<(String, f64)>,
}

impl Default for Tolerances {
    /// `rtol = 1e-6`, absolute tolerances from the reference's scale.
    fn default() -> Self {
        Tolerances {
            rtol: 1e-6,
            atol: None,
            column_atol: Vec::new(),
        }
    }
}

/// The largest mismatch of a column, relative to its tolerance.
#[derive(Clone, Debug, PartialEq)]
pub struct Worst {
    pub row: usize,
    pub time: f64,
    pub reference: f64,
    pub actual: f64,
    /// `|actual − reference|` (infinite when exactly one is NaN).
    pub difference: f64,
    /// The tolerance at this value.
    pub allowed: f64,
}

/// The comparison of one column.
#[derive(Clone, Debug, PartialEq)]
pub struct ColumnReport {
    pub column: String,
    pub atol: f64,
    /// The row with the largest `difference / allowed` (`None`: no rows).
    pub worst: Option<Worst>,
    /// Rows out of tolerance.
    pub failures: usize,
}

impl ColumnReport {
    pub fn passed(&self) -> bool {
        self.failures == 0
    }
}

/// The outcome of [`compare`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CheckReport {
    pub columns: Vec<ColumnReport>,
    /// Structural problems (missing columns, row counts, bad tolerances, invalid model
    /// descriptions...).
    pub problems: Vec<String>,
}

impl CheckReport {
    /// No problem and every column within tolerance.
    pub fn passed(&self) -> bool {
        self.problems.is_empty() && self.columns.iter().all(ColumnReport::passed)
    }
}

impl fmt::Display for CheckReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for p in &self.problems {
            writeln!(f, "PROBLEM {p}")?;
        }
        for c in &self.columns {
            let verdict = if c.passed() { "PASS" } else { "FAIL" };
            write!(f, "{verdict} {:<12}", c.column)?;
            match &c.worst {
                None => writeln!(f, " (no rows)")?,
                Some(w) if w.difference == 0.0 && c.failures == 0 => {
                    writeln!(f, " identical to the reference (atol {:.3e})", c.atol)?
                }
                Some(w) => {
                    let ratio = if w.allowed > 0.0 {
                        format!("{:.3}", w.difference / w.allowed)
                    } else if w.difference == 0.0 {
                        "0".to_owned()
                    } else {
                        "inf".to_owned()
                    };
                    write!(
                        f,
                        " worst |diff| = {:.3e} at t = {} s (reference {:e}, actual {:e}, allowed {:.3e}, {ratio} of the tolerance)",
                        w.difference, w.time, w.reference, w.actual, w.allowed
                    )?;
                    if c.failures > 0 {
                        write!(f, "; {} rows out of tolerance", c.failures)?;
                    }
                    writeln!(f)?;
                }
            }
        }
        let failed = self.columns.iter().filter(|c| !c.passed()).count();
        write!(
            f,
            "{}: {} columns compared, {failed} failed, {} problems",
            if self.passed() { "PASSED" } else { "FAILED" },
            self.columns.len(),
            self.problems.len()
        )
    }
}

/// Compares every column of `actual` with the same-named column of `reference`.
pub fn compare(actual: &Table, reference: &Table, tolerances: &Tolerances) -> CheckReport {
    let mut report = CheckReport::default();
    let rtol = tolerances.rtol;
    if !(rtol.is_finite() && rtol >= 0.0) {
        report
            .problems
            .push(format!("rtol = {rtol} must be a finite number ≥ 0"));
    }
    if let Some(a) = tolerances.atol.filter(|a| !(a.is_finite() && *a >= 0.0)) {
        report
            .problems
            .push(format!("atol = {a} must be a finite number ≥ 0"));
    }
    for (name, a) in &tolerances.column_atol {
        if reference.column(name).is_none() {
            report.problems.push(format!(
                "a tolerance is given for column {name:?}, which the reference does not have"
            ));
        }
        if !(a.is_finite() && *a >= 0.0) {
            report.problems.push(format!(
                "atol for {name:?} = {a} must be a finite number ≥ 0"
            ));
        }
    }
    for h in &reference.headers {
        if actual.column(h).is_none() {
            report.problems.push(format!(
                "column {h:?} of the reference is not in the result"
            ));
        }
    }
    for h in &actual.headers {
        if reference.column(h).is_none() {
            report.problems.push(format!(
                "column {h:?} of the result is not in the reference"
            ));
        }
    }
    if actual.rows() != reference.rows() {
        report.problems.push(format!(
            "the result has {} rows, the reference {}",
            actual.rows(),
            reference.rows()
        ));
    }
    let time = reference.column("time").unwrap_or(&[]);
    for (h, r) in reference.headers.iter().zip(&reference.columns) {
        let Some(a) = actual.column(h) else { continue };
        let scale = r
            .iter()
            .filter(|x| x.is_finite())
            .fold(0.0_f64, |m, x| m.max(x.abs()));
        let atol = tolerances
            .column_atol
            .iter()
            .find(|(name, _)| name == h)
            .map(|&(_, a)| a)
            .or(tolerances.atol)
            .unwrap_or(rtol * scale.max(SCALE_FLOOR));
        let mut column = ColumnReport {
            column: h.clone(),
            atol,
            worst: None,
            failures: 0,
        };
        let mut worst_ratio = -1.0_f64;
        for (row, (&x, &y)) in a.iter().zip(r).enumerate() {
            let allowed = atol + rtol * y.abs();
            let difference = match (x.is_nan(), y.is_nan()) {
                (true, true) => 0.0,
                (false, false) if x == y => 0.0,
                (false, false) => (x - y).abs(),
                _ => f64::INFINITY,
            };
            let ok = difference <= allowed;
            if !ok {
                column.failures += 1;
            }
            let ratio = if allowed > 0.0 {
                difference / allowed
            } else if difference == 0.0 {
                0.0
            } else {
                f64::INFINITY
            };
            if ratio > worst_ratio || column.worst.is_none() {
                worst_ratio = ratio;
                column.worst = Some(Worst {
                    row,
                    time: time.get(row).copied().unwrap_or(f64::NAN),
                    reference: y,
                    actual: x,
                    difference,
                    allowed,
                });
            }
        }
        report.columns.push(column);
    }
    report
}

/// `validate` on every slave's model description: one line per problem of either severity,
/// naming the FMU (strict: the CI check fails on warnings too).
pub fn validate_model_descriptions(sim: &CoSimulation) -> Vec<String> {
    sim.slaves()
        .iter()
        .flat_map(|s| {
            validate(s.model_description())
                .into_iter()
                .map(move |p| format!("FMU {}: model description: {p}", s.label()))
        })
        .collect()
}

/// Every problem of the model description of `fmu` (an `.fmu` archive, unpacked safely into
/// a temporary folder, or an unpacked FMU folder), of either severity: the strict check of
/// `cosim validate`. Only `modelDescription.xml` is read; an unreadable archive or an XML
/// file the reader refuses is an error.
pub fn validate_fmu(fmu: &Path) -> Result<Vec<Problem>> {
    let label = fmu.display().to_string();
    let unpacked;
    let dir = if fmu.is_dir() {
        fmu
    } else {
        unpacked = TempDir::new("validate")?;
        fmi_import::unpack(fmu, unpacked.path()).map_err(|source| Error::Import {
            fmu: label.clone(),
            context: "cannot unpack the archive".into(),
            source: Box::new(source),
        })?;
        unpacked.path()
    };
    let md_path = dir.join("modelDescription.xml");
    let xml = std::fs::read_to_string(&md_path).map_err(|source| Error::Io {
        context: format!("FMU {label}: cannot read its modelDescription.xml"),
        source,
    })?;
    if model_description::read::declared_version(&xml).is_some_and(|v| v.starts_with('3')) {
        let md = model_description::fmi3::read::from_xml(&xml).map_err(|e| Error::Import {
            fmu: label.clone(),
            context: "cannot read the FMI 3.0 model description".into(),
            source: Box::new(ImportError::ModelDescription {
                path: Path::new(&label).join("modelDescription.xml"),
                message: e.to_string(),
            }),
        })?;
        return Ok(model_description::fmi3::validate::validate(&md));
    }
    let md = model_description::read::from_xml(&xml).map_err(|e| Error::Import {
        fmu: label.clone(),
        context: "cannot read the model description".into(),
        source: Box::new(ImportError::ModelDescription {
            path: Path::new(&label).join("modelDescription.xml"),
            message: e.to_string(),
        }),
    })?;
    Ok(validate(&md))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(x: &[f64]) -> Table {
        Table {
            headers: vec!["time".into(), "x".into()],
            columns: vec![(0..x.len()).map(|i| i as f64).collect(), x.to_vec()],
        }
    }

    #[test]
    fn tolerances_apply() {
        let r = table(&[0.0, 1.0, -2.0]);
        let tol = Tolerances::default();
        assert!(compare(&r, &r, &tol).passed());
        // atol from the scale: 1e-6·2 at a zero reference, plus 1e-6·|r| elsewhere.
        assert!(compare(&table(&[1.9e-6, 1.0, -2.0]), &r, &tol).passed());
        let report = compare(&table(&[2.1e-6, 1.0, -2.0]), &r, &tol);
        assert!(!report.passed());
        let x = &report.columns[1];
        assert_eq!((x.column.as_str(), x.failures), ("x", 1));
        assert_eq!(x.worst.as_ref().map(|w| w.row), Some(0));
        assert!(report.to_string().contains("FAIL x"), "{report}");
        let loose = Tolerances {
            column_atol: vec![("x".into(), 1e-5)],
            ..Tolerances::default()
        };
        assert!(compare(&table(&[2.1e-6, 1.0, -2.0]), &r, &loose).passed());
        assert!(!compare(&table(&[0.0, 1.0, f64::NAN]), &r, &tol).passed());
        let typo = Tolerances {
            column_atol: vec![("y".into(), 1.0)],
            ..Tolerances::default()
        };
        assert!(!compare(&r, &r, &typo).passed());
        // A column of round-off around zero is held to 1e-9·rtol, not to its own size.
        let zero = table(&[1e-17, -2e-17, 0.0]);
        assert!(compare(&table(&[1e-16, 5e-16, -9e-16]), &zero, &tol).passed());
        assert!(!compare(&table(&[1e-16, 5e-16, 1.1e-15]), &zero, &tol).passed());
        assert!(!compare(&table(&[0.0, 1.0]), &r, &tol).passed());
    }
}
