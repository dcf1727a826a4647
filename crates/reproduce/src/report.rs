//! The report: for each experiment a list of rows, each a quantity we measured beside the
//! paper's number and the experimental (human or animal) band, with a pass/fail against
//! the target band taken from the project spec.
//!
//! Later experiments (knee ergometer, walking) add their own [`Section`]s.

use std::fmt::Write as _;

use serde::Serialize;

/// A closed target interval `[lo, hi]` for a measured number.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Band {
    /// Lower bound (inclusive).
    pub lo: f64,
    /// Upper bound (inclusive).
    pub hi: f64,
}

impl std::fmt::Display for Band {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match (self.lo.is_finite(), self.hi.is_finite()) {
            (false, true) => write!(f, "<= {}", fmt_num(self.hi)),
            (true, false) => write!(f, ">= {}", fmt_num(self.lo)),
            _ => write!(f, "{} to {}", fmt_num(self.lo), fmt_num(self.hi)),
        }
    }
}

impl Band {
    /// `[lo, hi]`.
    pub fn new(lo: f64, hi: f64) -> Self {
        Band { lo, hi }
    }

    /// `[centre − tol, centre + tol]`.
    pub fn around(centre: f64, tol: f64) -> Self {
        Band {
            lo: centre - tol,
            hi: centre + tol,
        }
    }

    /// Whether `x` lies in the band (NaN never does).
    pub fn contains(&self, x: f64) -> bool {
        x >= self.lo && x <= self.hi
    }
}

/// One measured quantity.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// The experiment and muscle, e.g. "Fig. 1 soleus".
    pub experiment: String,
    /// What was measured, e.g. "peak initial efficiency, S = 1.0".
    pub quantity: String,
    /// The paper's (model's) value, as the paper states it.
    pub paper: String,
    /// The experimental or literature band the paper compares with ("—" if none).
    pub experimental: String,
    /// Our number.
    pub ours: f64,
    /// Its unit ("" if dimensionless).
    pub unit: String,
    /// The acceptance band, if this row is a target.
    pub target: Option<Band>,
    /// Whether `ours` lies in `target` (`None` for informational rows).
    pub pass: Option<bool>,
}

impl Row {
    /// An informational row (no target).
    pub fn info(
        experiment: impl Into<String>,
        quantity: impl Into<String>,
        paper: impl Into<String>,
        experimental: impl Into<String>,
        ours: f64,
        unit: impl Into<String>,
    ) -> Self {
        Row {
            experiment: experiment.into(),
            quantity: quantity.into(),
            paper: paper.into(),
            experimental: experimental.into(),
            ours,
            unit: unit.into(),
            target: None,
            pass: None,
        }
    }

    /// The same row made a target with acceptance band `band`.
    #[must_use]
    pub fn target(mut self, band: Band) -> Self {
        self.pass = Some(band.contains(self.ours));
        self.target = Some(band);
        self
    }
}

/// The rows of one experiment, with its protocol in words.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Section {
    /// Short id, e.g. "fig1".
    pub id: String,
    /// Title, e.g. "Fig. 1: isovelocity shortening from a tetanus, SEE removed".
    pub title: String,
    /// The protocol as run, in one paragraph.
    pub protocol: String,
    /// The measured quantities.
    pub rows: Vec<Row>,
    /// Remarks computed from the results, e.g. why a paper number cannot follow from
    /// the paper's own constants (with the arithmetic). Empty for most sections.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// All sections of a reproduction run.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Report {
    /// One section per experiment, in order.
    pub sections: Vec<Section>,
}

impl Report {
    /// Every row of every section.
    pub fn rows(&self) -> impl Iterator<Item = &Row> {
        self.sections.iter().flat_map(|s| s.rows.iter())
    }

    /// The target rows that missed their band.
    pub fn missed(&self) -> Vec<&Row> {
        self.rows().filter(|r| r.pass == Some(false)).collect()
    }

    /// Number of target rows.
    pub fn targets(&self) -> usize {
        self.rows().filter(|r| r.pass.is_some()).count()
    }

    /// The report as a plain-text table, one block per section.
    pub fn table(&self) -> String {
        let header = [
            "experiment",
            "quantity",
            "paper",
            "experiment/human",
            "ours",
            "target",
            "result",
        ];
        let cells: Vec<Vec<[String; 7]>> = self
            .sections
            .iter()
            .map(|s| s.rows.iter().map(row_cells).collect())
            .collect();
        let mut widths = header.map(|h| h.chars().count());
        for row in cells.iter().flatten() {
            for (w, c) in widths.iter_mut().zip(row.iter()) {
                *w = (*w).max(c.chars().count());
            }
        }
        let line = |out: &mut String, row: &[String]| {
            let mut l = String::new();
            for (i, (c, w)) in row.iter().zip(widths.iter()).enumerate() {
                let pad = w - c.chars().count();
                if i == 4 {
                    let _ = write!(l, "{}{}  ", " ".repeat(pad), c);
                } else {
                    let _ = write!(l, "{}{}  ", c, " ".repeat(pad));
                }
            }
            let _ = writeln!(out, "{}", l.trim_end());
        };
        let mut out = String::new();
        let total: usize = widths.iter().sum::<usize>() + 2 * (widths.len() - 1);
        for (s, rows) in self.sections.iter().zip(cells.iter()) {
            let _ = writeln!(out, "{}", s.title);
            let _ = writeln!(out, "  protocol: {}", s.protocol);
            for n in &s.notes {
                let _ = writeln!(out, "  note: {n}");
            }
            line(&mut out, &header.map(String::from));
            let _ = writeln!(out, "{}", "-".repeat(total));
            for r in rows {
                line(&mut out, r);
            }
            out.push('\n');
        }
        let missed = self.missed();
        let _ = writeln!(
            out,
            "{} of {} targets met{}",
            self.targets() - missed.len(),
            self.targets(),
            if missed.is_empty() { "." } else { "; missed:" }
        );
        for (r, t) in missed.iter().filter_map(|r| r.target.map(|t| (r, t))) {
            let _ = writeln!(
                out,
                "  {} {}: {} {} (target {})",
                r.experiment,
                r.quantity,
                fmt_num(r.ours),
                r.unit,
                t
            );
        }
        out
    }
}

fn row_cells(r: &Row) -> [String; 7] {
    let ours = if r.unit.is_empty() {
        fmt_num(r.ours)
    } else {
        format!("{} {}", fmt_num(r.ours), r.unit)
    };
    let target = r
        .target
        .map(|b| b.to_string())
        .unwrap_or_else(|| "-".into());
    let result = match r.pass {
        Some(true) => "pass",
        Some(false) => "MISS",
        None => "info",
    };
    [
        r.experiment.clone(),
        r.quantity.clone(),
        r.paper.clone(),
        r.experimental.clone(),
        ours,
        target,
        result.into(),
    ]
}

/// A number for the table: no decimals from 100, one from 10, else three.
pub fn fmt_num(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if a >= 100.0 {
        format!("{x:.0}")
    } else if a >= 10.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.3}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_pass_and_miss_and_the_table_says_which() {
        let r = Report {
            sections: vec![Section {
                id: "x".into(),
                title: "X".into(),
                protocol: "p".into(),
                rows: vec![
                    Row::info("E", "q1", "0.5", "-", 0.52, "").target(Band::around(0.5, 0.05)),
                    Row::info("E", "q2", "0.5", "-", 0.70, "").target(Band::around(0.5, 0.05)),
                    Row::info("E", "q3", "4", "-", 3.0, "W/kg"),
                ],
                notes: vec!["why".into()],
            }],
        };
        assert_eq!(r.targets(), 2);
        assert_eq!(r.missed().len(), 1);
        let t = r.table();
        assert!(t.contains("note: why"), "{t}");
        assert!(t.contains("pass") && t.contains("MISS") && t.contains("info"));
        assert!(t.contains("1 of 2 targets met; missed:"));
        assert!(t.contains("3.000 W/kg"));
        assert!(!Band::new(0.0, 1.0).contains(f64::NAN));
    }
}
