//! A table of named f64 columns and its CSV form.
//!
//! CSV written here: one header line (`time,x_p,...`), then one line per communication
//! point; values are SI, written with Rust's shortest round-trip exponent form (`{:e}`,
//! e.g. `1.2345e-3`, `0e0`), so reading a file back gives the very same f64 values.
//! Booleans are `1e0`/`0e0`. No quoting: headers must not contain `,`, `"` or newlines.

use std::io::{BufRead, BufReader, Write};
use std::path::Path;

use crate::error::{io_error, Error, Result};

/// Named columns of equal length.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    pub headers: Vec<String>,
    pub columns: Vec<Vec<f64>>,
}

impl Table {
    /// The column with this header.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let i = self.headers.iter().position(|h| h == name)?;
        self.columns.get(i).map(Vec::as_slice)
    }

    /// Number of rows (the length of the first column).
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// Writes the CSV form.
    pub fn write_csv(&self, out: &mut impl Write) -> std::io::Result<()> {
        for h in &self.headers {
            if h.contains([',', '"', '\n', '\r']) {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    format!("the column name {h:?} cannot be written to CSV"),
                ));
            }
        }
        writeln!(out, "{}", self.headers.join(","))?;
        let mut line = String::new();
        for row in 0..self.rows() {
            line.clear();
            for (i, c) in self.columns.iter().enumerate() {
                if i > 0 {
                    line.push(',');
                }
                let x = c.get(row).copied().unwrap_or(f64::NAN);
                line.push_str(&format!("{x:e}"));
            }
            line.push('\n');
            out.write_all(line.as_bytes())?;
        }
        out.flush()
    }

    /// Writes the CSV form to `path`, creating missing parent folders.
    pub fn save_csv(&self, path: &Path) -> Result<()> {
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(io_error(|| {
                format!("cannot create folder {}", parent.display())
            }))?;
        }
        let file = std::fs::File::create(path)
            .map_err(io_error(|| format!("cannot create {}", path.display())))?;
        let mut out = std::io::BufWriter::new(file);
        self.write_csv(&mut out)
            .map_err(io_error(|| format!("cannot write {}", path.display())))
    }

    /// Reads a CSV file of numbers with one header line (blank lines are ignored).
    pub fn load_csv(path: &Path) -> Result<Table> {
        let file = std::fs::File::open(path)
            .map_err(io_error(|| format!("cannot open {}", path.display())))?;
        Table::read_csv(BufReader::new(file), path)
    }

    /// [`Table::load_csv`] from any reader; `path` is for messages.
    pub fn read_csv(input: impl BufRead, path: &Path) -> Result<Table> {
        let bad = |line: usize, message: String| Error::Csv {
            path: path.to_path_buf(),
            line,
            message,
        };
        let mut table = Table::default();
        let mut have_header = false;
        for (i, line) in input.lines().enumerate() {
            let number = i + 1;
            let line = line.map_err(io_error(|| format!("cannot read {}", path.display())))?;
            let line = line.trim();
            if line.is_empty() {
                continue;
            }
            if !have_header {
                table.headers = line.split(',').map(|h| h.trim().to_owned()).collect();
                if let Some(h) = table.headers.iter().find(|h| h.is_empty()) {
                    return Err(bad(
                        number,
                        format!("empty column name {h:?} in the header"),
                    ));
                }
                for (k, h) in table.headers.iter().enumerate() {
                    if table.headers[..k].contains(h) {
                        return Err(bad(number, format!("column {h:?} appears twice")));
                    }
                }
                table.columns = vec![Vec::new(); table.headers.len()];
                have_header = true;
                continue;
            }
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != table.headers.len() {
                return Err(bad(
                    number,
                    format!(
                        "{} fields, the header has {} columns",
                        fields.len(),
                        table.headers.len()
                    ),
                ));
            }
            for (k, field) in fields.iter().enumerate() {
                let x: f64 = field.trim().parse().map_err(|_| {
                    bad(
                        number,
                        format!("column {:?}: {field:?} is not a number", table.headers[k]),
                    )
                })?;
                table.columns[k].push(x);
            }
        }
        if !have_header {
            return Err(bad(0, "the file is empty (no header line)".into()));
        }
        Ok(table)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trip_is_exact() {
        let values = [
            0.0,
            -0.0,
            0.1,
            1.0 / 3.0,
            4.32e6,
            -1.25e-13,
            f64::MAX,
            5e-324,
        ];
        let t = Table {
            headers: vec!["time".into(), "x".into()],
            columns: vec![
                (0..values.len()).map(|i| i as f64 * 1e-3).collect(),
                values.to_vec(),
            ],
        };
        let mut bytes = Vec::new();
        assert!(t.write_csv(&mut bytes).is_ok());
        let text = String::from_utf8(bytes.clone()).unwrap_or_default();
        assert!(text.starts_with("time,x\n0e0,0e0\n1e-3,-0e0\n"), "{text}");
        let back = Table::read_csv(&bytes[..], Path::new("mem.csv"));
        assert_eq!(back.ok(), Some(t));
    }

    #[test]
    fn malformed_csv_names_the_line() {
        let text = "time,x\n0,1\n\n1,zz\n";
        let e = Table::read_csv(text.as_bytes(), Path::new("r.csv"))
            .err()
            .map(|e| e.to_string());
        assert_eq!(
            e.as_deref(),
            Some("r.csv:4: column \"x\": \"zz\" is not a number")
        );
        let e = Table::read_csv("time,x\n0\n".as_bytes(), Path::new("r.csv"))
            .err()
            .map(|e| e.to_string());
        assert_eq!(
            e.as_deref(),
            Some("r.csv:2: 1 fields, the header has 2 columns")
        );
    }
}
