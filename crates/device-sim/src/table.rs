//! The run table every scene produces: named columns, time `t` first, and the one CSV writer of
//! the project (a plain header line that pandas, numpy and spreadsheets read as is). Besides the
//! `f64` columns of a run, a table built column by column ([`Table::from_columns`]) can hold
//! text and boolean columns, so that a sweep's labels and verdicts go through the same writer.

use std::io::{self, Write};

/// One column's values, typed.
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    /// Numbers, written with Rust's shortest round-trip formatting.
    Number(Vec<f64>),
    /// Text, written as is (it must not hold a comma or a line break).
    Text(Vec<String>),
    /// Booleans, written `true` / `false`.
    Bool(Vec<bool>),
}

impl Column {
    fn len(&self) -> usize {
        match self {
            Column::Number(v) => v.len(),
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
                Column::Number(v) => v.push(value(i)),
                Column::Text(v) => v.push(String::new()),
                Column::Bool(v) => v.push(false),
            }
        }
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
            Column::Number(v) => Some(v.as_slice()),
            _ => None,
        }
    }

    /// The first column: time in a scene's table (empty when the first column is not numbers).
    pub fn t(&self) -> &[f64] {
        match self.columns.first() {
            Some(Column::Number(v)) => v,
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
                match col {
                    Column::Number(v) => push_number(&mut line, v[r]),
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
