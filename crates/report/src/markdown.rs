//! `REPORT.md`: a Markdown report that sets each number of the paper beside the reproduced one,
//! with a verdict per row, followed by free sections of text and figures.

use crate::summary::write_atomic;
use std::fmt::Write as _;
use std::io;
use std::path::Path;

/// Verdict of one comparison row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// The reproduced number agrees with the paper within the stated tolerance.
    Matches,
    /// It does not; the row says why.
    Differs,
    /// The paper gives no number; the row reports ours.
    New,
}

impl Verdict {
    fn text(self) -> &'static str {
        match self {
            Verdict::Matches => "matches",
            Verdict::Differs => "differs",
            Verdict::New => "not in paper",
        }
    }
}

/// One row of the comparison table.
#[derive(Clone, Debug)]
pub struct Row {
    /// What is compared, with the paper's equation or figure.
    pub quantity: String,
    /// The paper's value as printed.
    pub paper: String,
    /// The reproduced value with units.
    pub reproduced: String,
    /// The verdict.
    pub verdict: Verdict,
    /// One line: why it matches or differs.
    pub why: String,
}

/// A Markdown report: a title, a comparison table, then free sections (text and images).
#[derive(Clone, Debug, Default)]
pub struct Report {
    title: String,
    intro: String,
    rows: Vec<Row>,
    sections: Vec<(String, String)>,
}

impl Report {
    /// A report with a title and an introductory paragraph.
    pub fn new(title: impl Into<String>, intro: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            intro: intro.into(),
            ..Self::default()
        }
    }

    /// Adds one comparison row.
    pub fn row(
        &mut self,
        quantity: impl Into<String>,
        paper: impl Into<String>,
        reproduced: impl Into<String>,
        verdict: Verdict,
        why: impl Into<String>,
    ) {
        self.rows.push(Row {
            quantity: quantity.into(),
            paper: paper.into(),
            reproduced: reproduced.into(),
            verdict,
            why: why.into(),
        });
    }

    /// Adds a section with a heading and Markdown body.
    pub fn section(&mut self, heading: impl Into<String>, body: impl Into<String>) {
        self.sections.push((heading.into(), body.into()));
    }

    /// The rows added so far.
    pub fn rows(&self) -> &[Row] {
        &self.rows
    }

    /// Renders the report as Markdown.
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# {}\n\n{}\n", self.title, self.intro);
        if !self.rows.is_empty() {
            s.push_str("## The paper's numbers beside the reproduced ones\n\n");
            s.push_str(
                "| quantity | paper | reproduced | verdict | why |\n|---|---|---|---|---|\n",
            );
            for r in &self.rows {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | **{}** | {} |",
                    cell(&r.quantity),
                    cell(&r.paper),
                    cell(&r.reproduced),
                    r.verdict.text(),
                    cell(&r.why)
                );
            }
            s.push('\n');
        }
        for (h, b) in &self.sections {
            let _ = writeln!(s, "## {h}\n\n{b}\n");
        }
        s
    }

    /// Writes the Markdown report to `path`.
    pub fn write(&self, path: &Path) -> io::Result<()> {
        write_atomic(path, self.to_markdown().as_bytes())
    }
}

fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}
