//! compare's answer in one screen: for each question this run measured, the best entry and its
//! score at equal shadow-map memory. An entry competes if it holds no more memory than most
//! entries of its light do (the budget), so that a 16 MB map does not win against 4 MB ones by
//! its size alone; where an entry over the budget scores better, the line says so beside it.
//! The same lines open report.md and grid.png.

use crate::techniques::LightKind;

use super::{megabytes, Measured, Row};

/// One question's answer.
pub(super) struct Answer {
    pub question: &'static str,
    /// The best entry within the budget: its name, score and memory.
    pub best: (&'static str, f64, u64),
    /// The best at any memory, where that is another entry.
    pub over_budget: Option<(&'static str, f64, u64)>,
    /// How the score reads: "{} % wrong" etc.
    pub unit: fn(f64) -> String,
}

impl Answer {
    pub fn line(&self) -> String {
        let (name, score, bytes) = self.best;
        let mut line = format!("{}: {name}, {} ({})", self.question, (self.unit)(score), megabytes(bytes));
        if let Some((name, score, bytes)) = self.over_budget {
            line += &format!("; with more memory {name}, {} ({})", (self.unit)(score), megabytes(bytes));
        }
        line
    }
}

/// The memory most successful entries of `kind` hold (the smaller on a tie): the budget.
pub(super) fn budget(rows: &[Row], kind: LightKind) -> Option<u64> {
    let bytes: Vec<u64> =
        rows.iter().filter(|r| r.light == kind).filter_map(|r| Some(r.result.as_ref().ok()?.bytes)).collect();
    let count = |b: u64| bytes.iter().filter(|&&x| x == b).count();
    bytes.iter().copied().max_by(|&a, &b| count(a).cmp(&count(b)).then(b.cmp(&a)))
}

fn percent(v: f64) -> String {
    format!("{v:.3} % of receivers")
}

fn mae(v: f64) -> String {
    format!("MAE {v:.4}")
}

fn milliseconds(v: f64) -> String {
    format!("{v:.2} ms a frame")
}

/// The best (lowest `score`) of the rows `kinds` holds, within its light's budget and at any
/// memory.
fn best(
    rows: &[Row],
    question: &'static str,
    kinds: &[LightKind],
    score: impl Fn(&Measured) -> Option<f64>,
    unit: fn(f64) -> String,
) -> Option<Answer> {
    let scored: Vec<(&Row, f64, u64, bool)> = rows
        .iter()
        .filter(|r| kinds.contains(&r.light))
        .filter_map(|r| {
            let m = r.result.as_ref().ok()?;
            let within = budget(rows, r.light).is_some_and(|b| m.bytes <= b);
            Some((r, score(m)?, m.bytes, within))
        })
        .collect();
    let lowest = |it: &mut dyn Iterator<Item = &(&Row, f64, u64, bool)>| {
        it.min_by(|a, b| a.1.total_cmp(&b.1)).map(|&(r, s, b, _)| (r.name, s, b))
    };
    let best = lowest(&mut scored.iter().filter(|s| s.3))?;
    let any = lowest(&mut scored.iter())?;
    let over_budget = (any.0 != best.0 && any.1 < best.1).then_some(any);
    Some(Answer { question, best, over_budget, unit })
}

/// The answers, in the order a reader asks them; a question this run did not measure (no
/// entry of that light, no soft section) is left out.
pub(super) fn answers(rows: &[Row]) -> Vec<Answer> {
    use LightKind::{Ambient, Directional, Point};
    let shadows = [Point, Directional];
    [
        best(rows, "hard edges, point light", &[Point], |m| Some(m.metrics.mismatch_pct), percent),
        best(rows, "hard edges, directional light", &[Directional], |m| Some(m.metrics.mismatch_pct), percent),
        best(rows, "soft edges (against the cone)", &[Directional], |m| Some(m.soft.as_ref()?.metrics.mae), mae),
        best(
            rows,
            "least false shadow (acne, over-darkening)",
            &shadows,
            |m| Some(m.metrics.false_shadow_pct),
            percent,
        ),
        best(
            rows,
            "least missing shadow (light bleeding, gaps at contact)",
            &shadows,
            |m| Some(m.metrics.missing_shadow_pct),
            percent,
        ),
        best(rows, "cheapest shadowed frame", &shadows, |m| Some(m.frame_ms), milliseconds),
        best(rows, "ambient occlusion", &[Ambient], |m| Some(m.ao?.mae), mae),
    ]
    .into_iter()
    .flatten()
    .collect()
}

/// The summary as report.md's section.
pub(super) fn markdown(rows: &[Row]) -> String {
    let answers = answers(rows);
    if answers.is_empty() {
        return String::new();
    }
    let budgets: Vec<String> = [LightKind::Point, LightKind::Directional]
        .into_iter()
        .filter_map(|k| Some(format!("{k:?} {}", megabytes(budget(rows, k)?))))
        .collect();
    let mut md = format!(
        "\n## Summary\n\nThe best entry for each question, at equal shadow-map memory: among the entries that hold no more than most entries of their light do ({}). Acne, bleeding and contact are staged where they show by `compare --scenario acne`, `bleeding` and `contact`; here they are this view's false and missing shadow.\n\n",
        budgets.join(", ")
    );
    for a in &answers {
        md += &format!("- {}\n", a.line());
    }
    md
}
