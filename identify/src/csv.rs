//! A small CSV reader for measurement files: one header line of named columns with units in
//! brackets (`t [s],p_in [bar],Q_in [l/min]`), comma separated, `#` comment lines and blank
//! lines skipped. Numeric columns are converted to SI on request, checked finite.

use crate::error::{Error, Result};
use crate::units::Quantity;

/// One column: its name, its unit (text inside `[...]`, if any) and its raw cells.
#[derive(Clone, Debug)]
pub struct Column {
    pub name: String,
    pub unit: Option<String>,
    cells: Vec<String>,
}

/// A parsed CSV file. `lines[k]` is the 1-based file line of data row `k` (for messages).
#[derive(Clone, Debug)]
pub struct Table {
    columns: Vec<Column>,
    lines: Vec<usize>,
}

/// Splits `name [unit]` into its name and unit.
fn split_header(cell: &str) -> (String, Option<String>) {
    let cell = cell.trim();
    match (cell.find('['), cell.rfind(']')) {
        (Some(a), Some(b)) if b > a => {
            (cell[..a].trim().to_string(), Some(cell[a + 1..b].trim().to_string()))
        }
        _ => (cell.to_string(), None),
    }
}

impl Table {
    /// Parses CSV text.
    pub fn parse(text: &str) -> Result<Table> {
        let mut rows = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let Some((header_line, header)) = rows.next() else {
            return Err(Error::Csv { line: 1, reason: "no header line".into() });
        };
        let mut columns: Vec<Column> = Vec::new();
        for cell in header.split(',') {
            let (name, unit) = split_header(cell);
            if name.is_empty() {
                return Err(Error::Csv { line: header_line, reason: "empty column name".into() });
            }
            if columns.iter().any(|c| c.name == name) {
                return Err(Error::Csv {
                    line: header_line,
                    reason: format!("column `{name}` appears twice"),
                });
            }
            columns.push(Column { name, unit, cells: Vec::new() });
        }
        let mut lines = Vec::new();
        for (line, row) in rows {
            let cells: Vec<&str> = row.split(',').collect();
            if cells.len() != columns.len() {
                return Err(Error::Csv {
                    line,
                    reason: format!("{} cells, the header has {}", cells.len(), columns.len()),
                });
            }
            for (c, cell) in columns.iter_mut().zip(cells) {
                c.cells.push(cell.trim().to_string());
            }
            lines.push(line);
        }
        Ok(Table { columns, lines })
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
            name: names.first().map_or(String::new(), |n| n.to_string()),
            accepted: names.iter().map(|n| n.to_string()).collect(),
            available: self.names(),
        })
    }

    /// Like [`Table::column`], `None` when absent.
    pub fn find(&self, names: &[&str]) -> Option<&Column> {
        names.iter().find_map(|n| self.columns.iter().find(|c| c.name == *n))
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
            column: col.name.clone(),
            example: quantity.si().to_string(),
        })?;
        let factor = quantity.factor(&col.name, unit)?;
        col.cells
            .iter()
            .zip(&self.lines)
            .map(|(cell, &line)| {
                let v: f64 = cell.parse().map_err(|_| Error::NotANumber {
                    column: col.name.clone(),
                    line,
                    text: cell.clone(),
                })?;
                if v.is_finite() {
                    Ok(v * factor)
                } else {
                    Err(Error::NotFinite { column: col.name.clone(), line })
                }
            })
            .collect()
    }

    /// The raw text cells of a column.
    pub fn text(&self, col: &Column) -> Vec<(usize, String)> {
        self.lines.iter().copied().zip(col.cells.iter().cloned()).collect()
    }

    /// The header of a column as written (`name [unit]`), for messages.
    pub fn label(col: &Column) -> String {
        match &col.unit {
            Some(u) => format!("{} [{u}]", col.name),
            None => col.name.clone(),
        }
    }
}

/// Errors unless `x` varies: its spread must exceed `1e-9` of its magnitude (and be non-zero).
pub fn require_varying(x: &[f64], column: &str, parameter: &str) -> Result<()> {
    let (lo, hi) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let scale = lo.abs().max(hi.abs());
    if x.is_empty() || hi - lo <= 1e-9 * scale || hi - lo == 0.0 {
        return Err(Error::ConstantColumn { column: column.to_string(), parameter: parameter.to_string() });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_units_and_converts() {
        let t = Table::parse("# comment\nt [s], p [bar]\n0, 1\n\n0.1, 2.5\n").unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t.numeric(&["p"], Quantity::Pressure).unwrap(), vec![1e5, 2.5e5]);
        assert_eq!(t.lines, vec![3, 5]);
    }

    #[test]
    fn errors_name_the_cause() {
        let t = Table::parse("t [s],p [bar],q\n0,nan,1\n1,x,2\n").unwrap();
        let e = t.numeric(&["p"], Quantity::Pressure).unwrap_err().to_string();
        assert!(e.contains("`p`") && e.contains("line 2") && e.contains("NaN"), "{e}");
        let e = t.numeric(&["q"], Quantity::Flow).unwrap_err().to_string();
        assert!(e.contains("`q`") && e.contains("no unit"), "{e}");
        let e = t.numeric(&["Q_in", "Q_s"], Quantity::Flow).unwrap_err().to_string();
        assert!(e.contains("missing column `Q_in`") && e.contains("t, p, q"), "{e}");
        let e = Table::parse("a [s],b [s]\n1,2,3\n").unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("3 cells"), "{e}");
        assert!(require_varying(&[2.0, 2.0, 2.0], "Q_in", "R").unwrap_err().to_string().contains("constant"));
        assert!(require_varying(&[2.0, 2.1], "Q_in", "R").is_ok());
    }
}
