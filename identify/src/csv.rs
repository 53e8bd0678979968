//! Measurement files, read by the `csv` crate: one header line of named columns with units in
//! brackets (`t [s],p_in [bar],Q_in [l/min]`), comma separated, cells trimmed, `#` comment
//! lines and blank lines skipped, quoted cells (`"Q [m3/(s,Pa)]"`) and a UTF-8 byte-order mark
//! accepted. Numeric columns are converted to SI on request, checked finite.
//!
//! Rows are read as string records rather than deserialized with serde: columns are looked
//! up by name with aliases (`p_in` or `p_s`), carry their unit in the header and are converted
//! one at a time, and a column may hold words (`path`), so no fixed row type fits. Every error
//! names the file, the 1-based line and the column.

use std::path::Path;

use crate::error::{Error, Result};
use crate::units::Quantity;

/// One column: its name, its unit (text inside `[...]`, if any) and its raw cells.
#[derive(Clone, Debug)]
pub struct Column {
    pub name: String,
    pub unit: Option<String>,
    cells: Vec<String>,
}

/// A parsed CSV file. `lines[k]` is the 1-based file line of data row `k` (for messages);
/// `file` names the file in every error.
#[derive(Clone, Debug)]
pub struct Table {
    file: String,
    columns: Vec<Column>,
    lines: Vec<usize>,
}

/// Splits `name [unit]` into its name and unit.
fn split_header(cell: &str) -> (String, Option<String>) {
    let cell = cell.trim();
    match (cell.find('['), cell.rfind(']')) {
        (Some(a), Some(b)) if b > a => (
            cell[..a].trim().to_string(),
            Some(cell[a + 1..b].trim().to_string()),
        ),
        _ => (cell.to_string(), None),
    }
}

/// Line numbers for the `csv` crate's positions. The crate stamps a record with the position
/// where its reader stood, which is before any blank or comment lines it then skipped; the
/// line a person looks for is the one the record's text starts on.
struct Lines<'a> {
    bytes: &'a [u8],
    /// Byte offset of the start of each line.
    starts: Vec<usize>,
}

impl<'a> Lines<'a> {
    fn new(bytes: &'a [u8]) -> Lines<'a> {
        let starts = std::iter::once(0)
            .chain(
                bytes
                    .iter()
                    .enumerate()
                    .filter(|(_, b)| **b == b'\n')
                    .map(|(k, _)| k + 1),
            )
            .collect();
        Lines { bytes, starts }
    }

    /// The 1-based line of the first text at or after `pos` that is neither an empty line
    /// nor a `#` comment line (what the crate skips before a record).
    fn of(&self, pos: Option<&csv::Position>) -> usize {
        let mut at = pos.map_or(0, |p| p.byte() as usize).min(self.bytes.len());
        loop {
            let rest = &self.bytes[at..];
            let end = rest
                .iter()
                .position(|b| *b == b'\n')
                .map_or(rest.len(), |k| k + 1);
            let line = &rest[..end];
            let empty = line.iter().all(|b| *b == b'\r' || *b == b'\n');
            if end == 0 || !(line.first() == Some(&b'#') || empty) || at + end >= self.bytes.len() {
                break;
            }
            at += end;
        }
        self.starts.partition_point(|s| *s <= at)
    }
}

impl Table {
    /// Reads and parses the CSV file at `path`; errors name it as given.
    pub fn read(path: &Path) -> Result<Table> {
        let bytes = std::fs::read(path).map_err(|e| Error::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        Table::from_bytes(&bytes, &path.display().to_string())
    }

    /// Parses CSV text; `file` is the name its errors give.
    pub fn parse(text: &str, file: &str) -> Result<Table> {
        Table::from_bytes(text.as_bytes(), file)
    }

    /// Parses CSV bytes (UTF-8); `file` is the name its errors give.
    pub fn from_bytes(bytes: &[u8], file: &str) -> Result<Table> {
        let at = Lines::new(bytes);
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            // Ragged rows are reported here, naming the columns they lack.
            .flexible(true)
            .from_reader(bytes);
        let header = reader
            .headers()
            .map_err(|e| csv_error(e, file, &[], &at))?
            .clone();
        let header_line = at.of(header.position());
        if header.iter().all(str::is_empty) {
            return Err(Error::Csv {
                file: file.into(),
                line: header_line,
                column: None,
                reason: "no header line".into(),
            });
        }
        let mut columns: Vec<Column> = Vec::new();
        for (k, cell) in header.iter().enumerate() {
            let (name, unit) = split_header(cell);
            let reason = if name.is_empty() {
                format!("header cell {} has no column name", k + 1)
            } else if columns.iter().any(|c| c.name == name) {
                format!("column `{name}` appears twice")
            } else {
                columns.push(Column {
                    name,
                    unit,
                    cells: Vec::new(),
                });
                continue;
            };
            return Err(Error::Csv {
                file: file.into(),
                line: header_line,
                column: None,
                reason,
            });
        }
        let names: Vec<String> = columns.iter().map(|c| c.name.clone()).collect();
        let mut lines = Vec::new();
        let mut record = csv::StringRecord::new();
        while reader
            .read_record(&mut record)
            .map_err(|e| csv_error(e, file, &names, &at))?
        {
            // A line of blanks only is a blank line (the crate skips only truly empty ones).
            if record.len() == 1 && record[0].is_empty() {
                continue;
            }
            let line = at.of(record.position());
            if record.len() != columns.len() {
                let reason = if record.len() < columns.len() {
                    format!(
                        "{} cells, the header has {}: no value for {}",
                        record.len(),
                        columns.len(),
                        names[record.len()..]
                            .iter()
                            .map(|n| format!("`{n}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                } else {
                    format!(
                        "{} cells, the header has {} ({})",
                        record.len(),
                        columns.len(),
                        names.join(", ")
                    )
                };
                return Err(Error::Csv {
                    file: file.into(),
                    line,
                    column: None,
                    reason,
                });
            }
            for (c, cell) in columns.iter_mut().zip(record.iter()) {
                c.cells.push(cell.to_string());
            }
            lines.push(line);
        }
        Ok(Table {
            file: file.to_string(),
            columns,
            lines,
        })
    }

    /// The file name the errors give.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// Number of data rows.
    pub fn len(&self) -> usize {
        self.lines.len()
    }

    /// True without data rows.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// The header's column names.
    pub fn names(&self) -> Vec<String> {
        self.columns.iter().map(|c| c.name.clone()).collect()
    }

    /// The first column whose name is one of `names` (the first is the canonical name).
    pub fn column(&self, names: &[&str]) -> Result<&Column> {
        self.find(names).ok_or_else(|| Error::MissingColumn {
            file: self.file.clone(),
            name: names.first().map_or(String::new(), |n| n.to_string()),
            accepted: names.iter().map(|n| n.to_string()).collect(),
            available: self.names(),
        })
    }

    /// Like [`Table::column`], `None` when absent.
    pub fn find(&self, names: &[&str]) -> Option<&Column> {
        names
            .iter()
            .find_map(|n| self.columns.iter().find(|c| c.name == *n))
    }

    /// A numeric column in SI: unit required and accepted for `quantity`, every cell a finite
    /// number.
    pub fn numeric(&self, names: &[&str], quantity: Quantity) -> Result<Vec<f64>> {
        let col = self.column(names)?;
        self.convert(col, quantity)
    }

    /// Converts `col` to SI.
    pub fn convert(&self, col: &Column, quantity: Quantity) -> Result<Vec<f64>> {
        let unit = col.unit.as_deref().ok_or_else(|| Error::NoUnit {
            file: self.file.clone(),
            column: col.name.clone(),
            example: quantity.si().to_string(),
        })?;
        let factor = quantity.factor(unit).ok_or_else(|| Error::UnknownUnit {
            file: self.file.clone(),
            column: col.name.clone(),
            unit: unit.to_string(),
            accepted: quantity.accepted(),
        })?;
        col.cells
            .iter()
            .zip(&self.lines)
            .map(|(cell, &line)| {
                let v: f64 = cell.parse().map_err(|_| Error::NotANumber {
                    file: self.file.clone(),
                    column: col.name.clone(),
                    line,
                    text: cell.clone(),
                })?;
                if v.is_finite() {
                    Ok(v * factor)
                } else {
                    Err(Error::NotFinite {
                        file: self.file.clone(),
                        column: col.name.clone(),
                        line,
                    })
                }
            })
            .collect()
    }

    /// The raw text cells of a column with their lines.
    pub fn text(&self, col: &Column) -> Vec<(usize, String)> {
        self.lines
            .iter()
            .copied()
            .zip(col.cells.iter().cloned())
            .collect()
    }

    /// An error about the cell of `col` on `line` (for columns of words, e.g. the valve's path).
    pub fn cell_error(&self, col: &Column, line: usize, reason: impl Into<String>) -> Error {
        Error::BadCell {
            file: self.file.clone(),
            column: col.name.clone(),
            line,
            reason: reason.into(),
        }
    }

    /// The header of a column as written (`name [unit]`), for messages.
    pub fn label(col: &Column) -> String {
        match &col.unit {
            Some(u) => format!("{} [{u}]", col.name),
            None => col.name.clone(),
        }
    }
}

/// A `csv` crate error as ours: its line, and the column for a cell that is not UTF-8.
fn csv_error(e: csv::Error, file: &str, names: &[String], at: &Lines) -> Error {
    let line = at.of(e.position());
    match e.kind() {
        csv::ErrorKind::Io(io) => Error::Io {
            path: file.to_string(),
            reason: io.to_string(),
        },
        csv::ErrorKind::Utf8 { err, .. } => Error::Csv {
            file: file.to_string(),
            line,
            column: Some(
                names
                    .get(err.field())
                    .cloned()
                    .unwrap_or_else(|| format!("{}", err.field() + 1)),
            ),
            reason: "not valid UTF-8 text".into(),
        },
        _ => Error::Csv {
            file: file.to_string(),
            line,
            column: None,
            reason: e.to_string(),
        },
    }
}

/// Errors unless `x` varies: its spread must exceed `1e-9` of its magnitude (and be non-zero).
pub fn require_varying(x: &[f64], column: &str, parameter: &str) -> Result<()> {
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let scale = lo.abs().max(hi.abs());
    if x.is_empty() || hi - lo <= 1e-9 * scale || hi - lo == 0.0 {
        return Err(Error::ConstantColumn {
            column: column.to_string(),
            parameter: parameter.to_string(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_units_and_converts() {
        let t = Table::parse(
            "# comment\nt [s], p [bar]\n0, 1\n\n0.1, 2.5\n   \n",
            "m.csv",
        )
        .unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(
            t.numeric(&["p"], Quantity::Pressure).unwrap(),
            vec![1e5, 2.5e5]
        );
        // File lines, counting the comment and the blank line.
        assert_eq!(t.lines, vec![3, 5]);
        assert_eq!(t.names(), vec!["t", "p"]);
    }

    #[test]
    fn quotes_and_a_byte_order_mark_are_read() {
        let t = Table::parse("\u{feff}t [s],\"k [m3/(s,Pa)]\"\n0,\"1.5\"\n", "q.csv").unwrap();
        assert_eq!(t.names(), vec!["t", "k"]);
        assert_eq!(t.find(&["k"]).unwrap().unit.as_deref(), Some("m3/(s,Pa)"));
        assert_eq!(
            t.text(t.find(&["k"]).unwrap()),
            vec![(2, "1.5".to_string())]
        );
    }

    #[test]
    fn cell_errors_name_file_line_and_column() {
        let t = Table::parse(
            "t [s],p [bar],q\n# a comment\n0,nan,1\n1,x,2\n",
            "run 3.csv",
        )
        .unwrap();
        let e = t
            .numeric(&["p"], Quantity::Pressure)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "run 3.csv:3: column `p`: NaN or infinite value");
        let t = Table::parse("t [s],p [bar]\n0,1\n1,x\n", "m.csv").unwrap();
        let e = t
            .numeric(&["p"], Quantity::Pressure)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "m.csv:3: column `p`: `x` is not a number");
        let col = t.find(&["t"]).unwrap();
        assert_eq!(
            t.cell_error(col, 2, "bad").to_string(),
            "m.csv:2: column `t`: bad"
        );
    }

    #[test]
    fn header_errors_name_file_and_column() {
        let t = Table::parse("t [s],p [bar],q\n0,1,1\n", "m.csv").unwrap();
        let e = t.numeric(&["q"], Quantity::Flow).unwrap_err();
        assert_eq!(e.file(), Some("m.csv"));
        let e = e.to_string();
        assert!(
            e.starts_with("m.csv: column `q` states no unit") && e.contains("`q [m3/s]`"),
            "{e}"
        );
        let e = t
            .numeric(&["Q_in", "Q_s"], Quantity::Flow)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "m.csv: missing column `Q_in` (accepted names: Q_in, Q_s; the file has: t, p, q)"
        );
        let e = t.numeric(&["p"], Quantity::Flow).unwrap_err().to_string();
        assert!(
            e.starts_with("m.csv: column `p`: unknown unit `[bar]`") && e.contains("l/min"),
            "{e}"
        );
    }

    #[test]
    fn malformed_files_name_file_and_line() {
        let e = Table::parse("# c\na [s],b [s]\n1,2\n1,2,3\n", "m.csv")
            .unwrap_err()
            .to_string();
        assert_eq!(e, "m.csv:4: 3 cells, the header has 2 (a, b)");
        let e = Table::parse("a [s],b [s],c [s]\n1\n", "m.csv")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "m.csv:2: 1 cells, the header has 3: no value for `b`, `c`"
        );
        let e = Table::parse("a [s],a [ms]\n", "m.csv")
            .unwrap_err()
            .to_string();
        assert_eq!(e, "m.csv:1: column `a` appears twice");
        let e = Table::parse("\n# only a comment\n", "m.csv")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("m.csv:") && e.contains("no header line"),
            "{e}"
        );
        let e = Table::parse("a [s], [s]\n", "m.csv")
            .unwrap_err()
            .to_string();
        assert_eq!(e, "m.csv:1: header cell 2 has no column name");
        let bytes: &[u8] = b"a [s],b [s]\n1,2\n3,\xff\n";
        let e = Table::from_bytes(bytes, "m.csv").unwrap_err().to_string();
        assert_eq!(e, "m.csv:3: column `b`: not valid UTF-8 text");
        let e = Table::read(Path::new("/nonexistent/m.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("/nonexistent/m.csv: "), "{e}");
    }

    #[test]
    fn constant_columns_are_refused() {
        assert!(require_varying(&[2.0, 2.0, 2.0], "Q_in", "R")
            .unwrap_err()
            .to_string()
            .contains("constant"));
        assert!(require_varying(&[2.0, 2.1], "Q_in", "R").is_ok());
    }
}
