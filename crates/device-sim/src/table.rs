//! The run table every scene produces: named `f64` columns, time `t` first, and the one CSV
//! writer of the project (a plain header line that pandas, numpy and spreadsheets read as is).

use std::io::{self, Write};

/// A table of equally long `f64` columns; column 0 is always time `t` in seconds.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Table {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl Table {
    /// An empty table with columns `t` followed by `names` (the scene's own columns).
    pub fn new<S: AsRef<str>>(names: &[S]) -> Self {
        let mut all = vec!["t".to_string()];
        all.extend(names.iter().map(|s| s.as_ref().to_string()));
        let columns = vec![Vec::new(); all.len()];
        Self {
            names: all,
            columns,
        }
    }

    /// Appends one row: time `t` and one value per scene column, in the order given to [`Table::new`].
    ///
    /// Missing trailing values are stored as NaN and surplus values are ignored, so a row is
    /// never silently shifted into the wrong column.
    pub fn push(&mut self, t: f64, values: &[f64]) {
        self.columns[0].push(t);
        for (i, col) in self.columns.iter_mut().enumerate().skip(1) {
            col.push(values.get(i - 1).copied().unwrap_or(f64::NAN));
        }
    }

    /// Column names, `t` first.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns[0].len()
    }

    /// True when the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The column called `name`, if there is one.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
    }

    /// The time column.
    pub fn t(&self) -> &[f64] {
        &self.columns[0]
    }

    /// The last value of column `name` (NaN when the column is missing or empty).
    pub fn last(&self, name: &str) -> f64 {
        self.column(name)
            .and_then(|c| c.last().copied())
            .unwrap_or(f64::NAN)
    }

    /// Writes the table as CSV: one header line of column names, then one line per row.
    ///
    /// Values use Rust's shortest round-trip formatting, so reading the file back gives the
    /// very same `f64`s; non-finite values are written as `nan`, `inf`, `-inf`.
    pub fn write_csv<W: Write>(&self, mut w: W) -> io::Result<()> {
        writeln!(w, "{}", self.names.join(","))?;
        let mut line = String::new();
        for r in 0..self.len() {
            line.clear();
            for (i, col) in self.columns.iter().enumerate() {
                if i > 0 {
                    line.push(',');
                }
                push_number(&mut line, col[r]);
            }
            line.push('\n');
            w.write_all(line.as_bytes())?;
        }
        w.flush()
    }

    /// Writes the table as CSV to `path` (see [`Table::write_csv`]), atomically: through a
    /// temporary file renamed when complete ([`crate::atomic::write_with`]).
    pub fn write_csv_file(&self, path: &std::path::Path) -> io::Result<()> {
        crate::atomic::write_with(path, |w| self.write_csv(w))
    }
}

fn push_number(s: &mut String, x: f64) {
    use std::fmt::Write as _;
    if x.is_nan() {
        s.push_str("nan");
    } else if x.is_infinite() {
        s.push_str(if x > 0.0 { "inf" } else { "-inf" });
    } else {
        let _ = write!(s, "{x}");
    }
}
