//! The run table every scene produces: named columns, time `t` first, and the one CSV writer of
//! the project (a plain header line that pandas, numpy and spreadsheets read as is). Besides the
//! `f64` columns of a run, a table built column by column ([`Table::from_columns`]) can hold
//! text and boolean columns, so that a sweep's labels and verdicts go through the same writer.
//!
//! Numbers are written as the shortest decimal that reads back as the same value at the value's
//! own precision: an `f64` column with Rust's shortest round-trip `{}`, a column of the
//! controller's `f32` values ([`Column::Single`]) as the shortest decimal that reads back as the
//! same `f32` (an `f32` period of 1 ms is `0.001`, not its `f64` expansion
//! `0.0010000000474974513`). [`CsvRows`] writes rows as they are produced, with no table kept.

use std::io::{self, Write};

/// One column's values, typed.
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    /// Numbers, written with Rust's shortest round-trip formatting.
    Number(Vec<f64>),
    /// The controller's `f32` values, held as (exact) `f64`s: written as the shortest decimal
    /// that reads back as the same `f32`. A value that is not an `f32` is written as `f64`.
    Single(Vec<f64>),
    /// Text, written as is (it must not hold a comma or a line break).
    Text(Vec<String>),
    /// Booleans, written `true` / `false`.
    Bool(Vec<bool>),
}

impl Column {
    fn len(&self) -> usize {
        match self {
            Column::Number(v) | Column::Single(v) => v.len(),
            Column::Text(v) => v.len(),
            Column::Bool(v) => v.len(),
        }
    }
}

/// Why [`Table::from_columns`] refused its columns.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum TableError {
    /// No column was given.
    NoColumns,
    /// The named column is not as long as the first one.
    Length {
        /// The column's name.
        column: String,
    },
    /// The named text column holds a comma or a line break, which would shift the CSV's cells.
    Separator {
        /// The column's name.
        column: String,
    },
}

impl std::fmt::Display for TableError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TableError::NoColumns => write!(f, "a table needs at least one column"),
            TableError::Length { column } => {
                write!(f, "column {column:?} is not as long as the first column")
            }
            TableError::Separator { column } => {
                write!(f, "text column {column:?} holds a comma or a line break")
            }
        }
    }
}

impl std::error::Error for TableError {}

/// A table of equally long named columns. A scene's table ([`Table::new`]) holds `f64` columns
/// only, with time `t` in seconds first.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Table {
    names: Vec<String>,
    columns: Vec<Column>,
}

impl Table {
    /// An empty table with columns `t` followed by `names` (the scene's own columns).
    pub fn new<S: AsRef<str>>(names: &[S]) -> Self {
        let mut all = vec!["t".to_string()];
        all.extend(names.iter().map(|s| s.as_ref().to_string()));
        let columns = vec![Column::Number(Vec::new()); all.len()];
        Self {
            names: all,
            columns,
        }
    }

    /// Appends one row: time `t` and one value per scene column, in the order given to [`Table::new`].
    ///
    /// Missing trailing values are stored as NaN and surplus values are ignored, so a row is
    /// never silently shifted into the wrong column.
    ///
    /// On a table built by [`Table::from_columns`], the row goes into its columns in order, as if
    /// `t` were a value: text columns get an empty cell and boolean ones `false`.
    pub fn push(&mut self, t: f64, values: &[f64]) {
        let value = |i: usize| {
            if i == 0 {
                t
            } else {
                values.get(i - 1).copied().unwrap_or(f64::NAN)
            }
        };
        for (i, col) in self.columns.iter_mut().enumerate() {
            match col {
                Column::Number(v) | Column::Single(v) => v.push(value(i)),
                Column::Text(v) => v.push(String::new()),
                Column::Bool(v) => v.push(false),
            }
        }
    }

    /// The same table with the number columns called `names` holding the controller's `f32`
    /// values ([`Column::Single`]); names it does not have are ignored.
    pub fn with_f32_columns(mut self, names: &[&str]) -> Self {
        for (name, col) in self.names.iter().zip(self.columns.iter_mut()) {
            if let Column::Number(v) = col {
                if names.contains(&name.as_str()) {
                    *col = Column::Single(std::mem::take(v));
                }
            }
        }
        self
    }

    /// A table of the given named columns, in order (the first need not be time).
    pub fn from_columns<S: Into<String>>(
        columns: impl IntoIterator<Item = (S, Column)>,
    ) -> Result<Self, TableError> {
        let (names, columns): (Vec<String>, Vec<Column>) =
            columns.into_iter().map(|(n, c)| (n.into(), c)).unzip();
        let rows = columns.first().ok_or(TableError::NoColumns)?.len();
        for (name, col) in names.iter().zip(&columns) {
            if col.len() != rows {
                return Err(TableError::Length {
                    column: name.clone(),
                });
            }
            if let Column::Text(v) = col {
                if v.iter().any(|s| s.contains([',', '\n', '\r'])) {
                    return Err(TableError::Separator {
                        column: name.clone(),
                    });
                }
            }
        }
        Ok(Self { names, columns })
    }

    /// Column names, in order (`t` first in a scene's table).
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Column::len)
    }

    /// True when the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The number column called `name`, if there is one.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let i = self.names.iter().position(|n| n == name)?;
        match &self.columns[i] {
            Column::Number(v) | Column::Single(v) => Some(v.as_slice()),
            _ => None,
        }
    }

    /// The first column: time in a scene's table (empty when the first column is not numbers).
    pub fn t(&self) -> &[f64] {
        match self.columns.first() {
            Some(Column::Number(v) | Column::Single(v)) => v,
            _ => &[],
        }
    }

    /// The last value of column `name` (NaN when the column is missing or empty).
    pub fn last(&self, name: &str) -> f64 {
        self.column(name)
            .and_then(|c| c.last().copied())
            .unwrap_or(f64::NAN)
    }

    /// Writes the table as CSV: one header line of column names, then one line per row.
    ///
    /// Values use the shortest round-trip formatting at their own precision (see the module
    /// doc), so reading the file back gives the very same `f64`s (and, for the controller's
    /// columns, the very same `f32`s); non-finite values are written as `nan`, `inf`, `-inf`.
    pub fn write_csv<W: Write>(&self, mut w: W) -> io::Result<()> {
        writeln!(w, "{}", self.names.join(","))?;
        let mut line = String::new();
        for r in 0..self.len() {
            line.clear();
            for (i, col) in self.columns.iter().enumerate() {
                if i > 0 {
                    line.push(',');
                }
                match col {
                    Column::Number(v) => push_number(&mut line, v[r]),
                    Column::Single(v) => push_single(&mut line, v[r]),
                    Column::Text(v) => line.push_str(&v[r]),
                    Column::Bool(v) => line.push_str(if v[r] { "true" } else { "false" }),
                }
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

/// A CSV written row by row as it is produced, with no rows kept, exactly as [`Table::write_csv`]
/// would write the table of the same rows: the header and the columns' kinds come from a table
/// (usually empty) that gives the shape.
pub struct CsvRows<W: Write> {
    w: W,
    columns: Vec<Kind>,
    line: String,
    rows: usize,
}

/// How [`CsvRows`] writes one column.
#[derive(Clone, Copy)]
enum Kind {
    Number,
    Single,
    Text,
    Bool,
}

impl<W: Write> CsvRows<W> {
    /// Writes the header of `shape` (its names) to `w`; its rows, if any, are not written.
    pub fn new(mut w: W, shape: &Table) -> io::Result<Self> {
        writeln!(w, "{}", shape.names.join(","))?;
        let columns = shape
            .columns
            .iter()
            .map(|c| match c {
                Column::Number(_) => Kind::Number,
                Column::Single(_) => Kind::Single,
                Column::Text(_) => Kind::Text,
                Column::Bool(_) => Kind::Bool,
            })
            .collect();
        Ok(Self {
            w,
            columns,
            line: String::new(),
            rows: 0,
        })
    }

    /// Writes one row as [`Table::push`] would store it: time `t`, then `values` (missing ones
    /// NaN, surplus ones ignored; text cells empty, boolean ones `false`).
    pub fn push(&mut self, t: f64, values: &[f64]) -> io::Result<()> {
        self.line.clear();
        for (i, kind) in self.columns.iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            let x = if i == 0 {
                t
            } else {
                values.get(i - 1).copied().unwrap_or(f64::NAN)
            };
            match kind {
                Kind::Number => push_number(&mut self.line, x),
                Kind::Single => push_single(&mut self.line, x),
                Kind::Text => {}
                Kind::Bool => self.line.push_str("false"),
            }
        }
        self.line.push('\n');
        self.rows += 1;
        self.w.write_all(self.line.as_bytes())
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Flushes and returns the writer.
    pub fn finish(mut self) -> io::Result<W> {
        self.w.flush()?;
        Ok(self.w)
    }
}

/// `x` (an `f64`) as the shortest decimal that reads back as `x`; `nan`, `inf`, `-inf`.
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

/// `x`, an `f32` held as an `f64`, as the shortest decimal that reads back as the same `f32`
/// (Rust's `{}` of `f32`); a value that is not an `f32` as [`push_number`] writes it.
fn push_single(s: &mut String, x: f64) {
    use std::fmt::Write as _;
    let y = x as f32;
    if x.is_finite() && f64::from(y) == x {
        let _ = write!(s, "{y}");
    } else {
        push_number(s, x);
    }
}

/// The `f64` of the shortest decimal that reads back as `x` at `f32` precision: the value an
/// `f32` parameter stands for (an `f32` period of 1 ms gives 0.001, not
/// 0.0010000000474974513). Times of a run are `n·T` with this `T`, so that they read as the
/// period was given.
pub fn f32_decimal(x: f32) -> f64 {
    // The shortest decimal of an f32 always parses; the fallback is the f32 itself.
    x.to_string().parse().unwrap_or(f64::from(x))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn csv(t: &Table) -> String {
        let mut out = Vec::new();
        t.write_csv(&mut out).unwrap();
        String::from_utf8(out).unwrap()
    }

    /// An `f32` column writes the shortest decimal that reads back as the same `f32` (Rust's
    /// `{}` of `f32`), an `f64` column the shortest that reads back as the same `f64`: the f32
    /// of 1 ms is `0.001` in the first and `0.0010000000474974513` (its exact value, also to
    /// f64 precision) in the second.
    #[test]
    fn numbers_are_shortest_at_their_own_precision() {
        let ms = f64::from(1e-3f32);
        let mut t = Table::new(&["single", "double"]).with_f32_columns(&["single"]);
        t.push(0.0, &[ms, ms]);
        // A value that is not an f32 in an f32 column is written as the f64 it is.
        t.push(1.0, &[0.1, 0.1]);
        t.push(2.0, &[f64::NAN, f64::NEG_INFINITY]);
        assert_eq!(
            csv(&t),
            "t,single,double\n0,0.001,0.0010000000474974513\n1,0.1,0.1\n2,nan,-inf\n"
        );
        assert_eq!(
            t.column("single").map(|c| c[..2].to_vec()),
            Some(vec![ms, 0.1])
        );
        // Every f32 cell reads back as its f32, bit for bit, over a spread of bit patterns.
        let mut t = Table::new(&["x"]).with_f32_columns(&["x"]);
        let xs: Vec<f32> = (0..2000u32)
            .map(|i| f32::from_bits(i.wrapping_mul(2_654_435_761)))
            .filter(|x| x.is_finite())
            .collect();
        for &x in &xs {
            t.push(0.0, &[f64::from(x)]);
        }
        let text = csv(&t);
        for (line, &x) in text.lines().skip(1).zip(&xs) {
            let cell = line.split(',').nth(1).unwrap();
            assert_eq!(
                cell.parse::<f32>().unwrap().to_bits(),
                x.to_bits(),
                "{cell}"
            );
            assert_eq!(cell, x.to_string());
        }
    }

    /// Rows streamed through [`CsvRows`] are the bytes [`Table::write_csv`] writes for the same
    /// rows, short and missing values included.
    #[test]
    fn streamed_rows_are_the_tables_bytes() {
        let shape = Table::new(&["a", "b", "c"]).with_f32_columns(&["b"]);
        let mut kept = shape.clone();
        let mut streamed = CsvRows::new(Vec::new(), &shape).unwrap();
        for (t, row) in [
            (0.0, &[1.0, f64::from(0.3f32), 2.5][..]),
            (0.001, &[f64::INFINITY, 0.3, -0.0]),
            (0.002, &[7.0]),
        ] {
            kept.push(t, row);
            streamed.push(t, row).unwrap();
        }
        assert_eq!(streamed.rows(), 3);
        let bytes = streamed.finish().unwrap();
        assert_eq!(String::from_utf8(bytes).unwrap(), csv(&kept));
    }

    /// `f32_decimal` gives the decimal an `f32` stands for: 1 ms, not its binary expansion.
    #[test]
    fn f32_decimal_is_the_decimal_given() {
        assert_eq!(f32_decimal(1e-3), 1e-3);
        assert_eq!(f32_decimal(2.5e-4), 2.5e-4);
        assert_ne!(f64::from(1e-3f32), 1e-3);
        assert_eq!(f32_decimal(3.0) * 7.0, 21.0);
    }
}
