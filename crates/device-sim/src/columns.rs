//! The column dictionary: every column of every CSV the project writes, with its unit and
//! meaning. Its one source is the page `docs/csv-columns.md`, read here at compile time: a
//! section per layout (`## ` and the files in backticks), a table row per column in file order,
//! `| `name` | unit | meaning |`, with the meaning of a map's axis starting `axis:`.
//! `wtdr scene --help` prints the scenes' sections; tests check that the columns the code writes
//! are the ones listed, so the page cannot fall behind the files.

/// The page the dictionary is read from.
pub const PAGE: &str = include_str!("../../../docs/csv-columns.md");

/// One column of a CSV file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ColumnDoc {
    /// The header's name of the column.
    pub name: &'static str,
    /// Its unit (`1` for a pure number, `text`, `bool`).
    pub unit: &'static str,
    /// What it holds.
    pub meaning: &'static str,
}

impl ColumnDoc {
    /// A swept parameter of a map: the file has two of these, at their place.
    pub fn is_axis(&self) -> bool {
        self.meaning.starts_with("axis:")
    }
}

/// The files of one layout and their columns, in file order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CsvDoc {
    /// The section's heading: the files of this layout, each in backticks.
    pub heading: &'static str,
    /// The columns, in file order (the axes of a map, if any, where they stand).
    pub columns: Vec<ColumnDoc>,
}

impl CsvDoc {
    /// The column called `name`, if the layout has one.
    pub fn column(&self, name: &str) -> Option<&ColumnDoc> {
        self.columns.iter().find(|c| c.name == name)
    }

    /// Whether `header` (the names of a file's first line) is this layout: the columns that are
    /// not axes in order, and in place of the axes (if the layout has any) as many distinct axis
    /// names as the header has left.
    pub fn matches<S: AsRef<str>>(&self, header: &[S]) -> bool {
        let names: Vec<&str> = header.iter().map(AsRef::as_ref).collect();
        let fixed: Vec<&str> = self
            .columns
            .iter()
            .filter(|c| !c.is_axis())
            .map(|c| c.name)
            .collect();
        let axis_at = self.columns.iter().position(ColumnDoc::is_axis);
        let Some(n_axes) = names.len().checked_sub(fixed.len()) else {
            return false;
        };
        if axis_at.is_none() && n_axes > 0 {
            return false;
        }
        let at = axis_at.unwrap_or(fixed.len());
        let (head, rest) = names.split_at(at);
        let (axes, tail) = rest.split_at(n_axes);
        let axes_ok = axes
            .iter()
            .enumerate()
            .all(|(i, a)| self.column(a).is_some_and(ColumnDoc::is_axis) && !axes[..i].contains(a));
        head == &fixed[..at] && tail == &fixed[at..] && axes_ok
    }

    /// The columns as plain text, one per line: `name (unit)  meaning`.
    pub fn text(&self) -> String {
        let head = |c: &ColumnDoc| format!("{} ({})", c.name, c.unit);
        let width = self
            .columns
            .iter()
            .map(|c| head(c).chars().count())
            .max()
            .unwrap_or(0);
        let mut s = String::new();
        for c in &self.columns {
            let h = head(c);
            let pad = " ".repeat(width - h.chars().count());
            s.push_str(&format!("  {h}{pad}  {}\n", c.meaning));
        }
        s
    }

    /// Whether the heading names `what` in backticks.
    fn names(&self, what: &str) -> bool {
        self.heading.contains(&format!("`{what}`"))
    }
}

/// Every layout of the page, in its order.
pub fn all() -> Vec<CsvDoc> {
    let mut docs: Vec<CsvDoc> = Vec::new();
    for line in PAGE.lines() {
        if let Some(h) = line.strip_prefix("## ") {
            docs.push(CsvDoc {
                heading: h,
                columns: Vec::new(),
            });
        } else if let (Some(doc), Some(row)) = (docs.last_mut(), line.strip_prefix("| `")) {
            let cells: Vec<&'static str> = row.split(" | ").collect();
            if let [name, unit, meaning] = cells[..] {
                docs_row(doc, name, unit, meaning);
            }
        }
    }
    docs
}

/// Adds the row of a table (its cells without the leading `| `` and trailing ` |`) to `doc`.
fn docs_row(doc: &mut CsvDoc, name: &'static str, unit: &'static str, meaning: &'static str) {
    doc.columns.push(ColumnDoc {
        name: name.trim_end_matches('`'),
        unit,
        meaning: meaning.trim_end_matches(" |").trim_end_matches('|').trim(),
    });
}

/// The layout of the CSV file called `file` (a file of `wtdr reproduce`; a map's by `map_*.csv`).
pub fn for_file(file: &str) -> Option<CsvDoc> {
    let key = if file.starts_with("map_") {
        "map_*.csv"
    } else {
        file
    };
    all().into_iter().find(|d| d.names(key))
}

/// The layout of `wtdr scene NAME`'s CSV.
pub fn for_scene(name: &str) -> Option<CsvDoc> {
    all()
        .into_iter()
        .find(|d| d.names(&format!("wtdr scene {name}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(doc: &CsvDoc) -> Vec<&'static str> {
        doc.columns.iter().map(|c| c.name).collect()
    }

    fn with_t(c: &[&'static str]) -> Vec<&'static str> {
        std::iter::once("t").chain(c.iter().copied()).collect()
    }

    /// The scenes' sections are their tables: `t`, then the scene's columns in order; the
    /// anchoring file is `run` and the same.
    #[test]
    fn scene_sections_are_the_scene_columns_in_order() {
        let wall1d = for_scene("wall1d").unwrap();
        assert_eq!(names(&wall1d), with_t(&crate::wall1d::COLUMNS));
        assert_eq!(for_file("fig9b.csv"), Some(wall1d));
        let wall_follow = for_scene("wall_follow").unwrap();
        let wf = with_t(crate::wall_follow::COLUMNS);
        assert_eq!(names(&wall_follow), wf);
        assert_eq!(for_file("fig12.csv"), Some(wall_follow));
        let anchor: Vec<&str> = std::iter::once("run").chain(wf).collect();
        assert_eq!(names(&for_file("fig14_anchor.csv").unwrap()), anchor);
    }

    /// The map's axes are the swept parameters, by their CSV names, and nothing else.
    #[test]
    fn the_map_axes_are_the_sweep_parameters() {
        use crate::stability::SweepParam;
        let map = for_file("map_wtdr_mass.csv").unwrap();
        let axes: Vec<&str> = map
            .columns
            .iter()
            .filter(|c| c.is_axis())
            .map(|c| c.name)
            .collect();
        let params: Vec<&str> = SweepParam::ALL.iter().map(|p| p.name()).collect();
        assert_eq!(axes, params);
    }

    /// A map header matches with two distinct axes after the cell index, and not otherwise; a
    /// layout without axes takes its columns exactly.
    #[test]
    fn a_map_header_has_two_axes_after_the_cell_index() {
        let map = for_file("map_x.csv").unwrap();
        let rest: Vec<&str> = names(&map)
            .into_iter()
            .filter(|n| map.column(n).is_some_and(|c| !c.is_axis()))
            .collect();
        let mut h = vec![rest[0], "ratio", "mass"];
        h.extend(&rest[1..]);
        assert!(map.matches(&h));
        h[2] = "ratio";
        assert!(!map.matches(&h));
        h[2] = "t";
        assert!(!map.matches(&h));
        let fig8 = for_file("fig8.csv").unwrap();
        assert!(fig8.matches(&["point", "omega", "b", "q"]));
        assert!(!fig8.matches(&["point", "omega", "b"]));
        assert!(!fig8.matches(&["point", "omega", "b", "q", "extra"]));
    }

    /// The page parses into its ten layouts; no column is listed twice in one, and each has a
    /// unit and a meaning.
    #[test]
    fn every_section_parses_with_unique_described_columns() {
        let docs = all();
        assert_eq!(docs.len(), 10);
        for doc in &docs {
            assert!(!doc.columns.is_empty(), "{}", doc.heading);
            for (i, c) in doc.columns.iter().enumerate() {
                assert!(!c.unit.is_empty() && !c.meaning.is_empty(), "{}", c.name);
                assert!(!c.meaning.contains('|'), "{}", c.name);
                let twice = doc.columns[..i].iter().any(|d| d.name == c.name);
                assert!(!twice, "{} twice in {}", c.name, doc.heading);
            }
        }
    }
}
