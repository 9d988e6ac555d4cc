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
    /// Every verdict, in the order the tally lists them.
    pub const ALL: [Verdict; 3] = [Verdict::Matches, Verdict::Differs, Verdict::New];

    /// The word the report uses.
    pub fn text(self) -> &'static str {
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

    /// How many rows carry `verdict`.
    pub fn count(&self, verdict: Verdict) -> usize {
        self.rows.iter().filter(|r| r.verdict == verdict).count()
    }

    /// Renders the report as Markdown: the title, the provenance line, the introduction, the
    /// tally of verdicts with the rows that differ, the table, then the sections.
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "# {}\n\n{}\n\n{}\n",
            self.title,
            provenance_line(),
            self.intro
        );
        if !self.rows.is_empty() {
            let _ =
                writeln!(
                s,
                "**At a glance:** of {} rows, {} {} the paper, {} {} from it, and {} {} not in \
                 the paper. A row *matches* when the reproduced number agrees with the printed \
                 one within the tolerance its line states, *differs* when it does not, and is \
                 *not in the paper* when the paper gives no number to compare with.\n",
                self.rows.len(),
                self.count(Verdict::Matches),
                if self.count(Verdict::Matches) == 1 { "matches" } else { "match" },
                self.count(Verdict::Differs),
                if self.count(Verdict::Differs) == 1 { "differs" } else { "differ" },
                self.count(Verdict::New),
                if self.count(Verdict::New) == 1 { "is" } else { "are" },
            );
            let differing: Vec<&Row> = self
                .rows
                .iter()
                .filter(|r| r.verdict == Verdict::Differs)
                .collect();
            if !differing.is_empty() {
                s.push_str("Where the reproduction differs from the paper:\n\n");
                for r in differing {
                    let _ = writeln!(
                        s,
                        "- **{}**: paper {}, reproduced {}. {}",
                        r.quantity, r.paper, r.reproduced, r.why
                    );
                }
                s.push('\n');
            }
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

/// The version and commit this report was built from (the commit by `git describe` at build
/// time, `-modified` when the checkout had uncommitted changes).
pub fn provenance() -> (&'static str, &'static str) {
    (env!("CARGO_PKG_VERSION"), env!("WTDR_COMMIT"))
}

fn provenance_line() -> String {
    let (version, commit) = provenance();
    format!("*Produced by `wtdr reproduce`, wtdr {version}, commit {commit}.*")
}

fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}
