//! `compare --tune`: is technique X worse than Y, or just badly tuned? Each entry's principal
//! parameters ([`knobs`]) are searched against the ray-traced truth at half the view's size,
//! within a share of `--tune-budget`, and the best setting is rendered again at full size. The
//! search starts from the entry's defaults and keeps a change only when it scores strictly
//! better, so the defaults are always among the settings tried; the full-size result is kept
//! only when it beats the defaults' full-size score too (a setting that wins on the smaller
//! view may lose on the full one), so a tuned row is never worse than its default row.
//!
//! The search is coordinate descent: each knob in turn, its listed values tried with the other
//! knobs at their best so far, two rounds while time is left. The score is the one the table
//! sorts by: mismatch % (then MAE) against the hard truth, MAE against the soft truth in the
//! soft section, AO MAE for ambient occlusion.
//!
//! Here too what compare does with a search: [`tune_rows`] runs one per entry and goal and
//! renders its best at full size ([`Tuned`]); [`tuning_table`] is each table's summary.

use std::collections::BTreeMap;
use std::rc::Rc;
use std::time::{Duration, Instant};

use serde::Serialize;
use serde_json::json;

use crate::gl::Gpu;
use crate::reference::LightModel;
use crate::scene::{Light, Scene};
use crate::techniques::{Entry, LightKind};

use super::super::cli::light_for;
use super::super::renderer::Renderer;
use super::super::CommonArgs;
use super::knob::{at_range_end, entry_range, search_knob, KnobEnd, Tried};
use super::{measure, Measured, Row};

/// One parameter the search varies: its flag and the values it tries (the entry's default is
/// the starting point whether or not it is listed). `scene_scaled` values are fractions of the
/// scene's bounding-box diagonal (a length that depends on the scene's units).
#[derive(Clone, Copy)]
pub struct Knob {
    pub flag: &'static str,
    pub values: &'static [f32],
    pub scene_scaled: bool,
}

const fn knob(flag: &'static str, values: &'static [f32]) -> Knob {
    Knob { flag, values, scene_scaled: false }
}

/// glPolygonOffset's pair (P4), the hard maps' bias.
const BIAS_PAIR: [Knob; 2] = [
    knob("bias-slope", &[0.0, 0.5, 1.0, 2.0, 4.0, 8.0]),
    knob("bias-constant", &[0.0, 4.0, 16.0, 64.0, 256.0, 1024.0]),
];
const BLUR: Knob = knob("blur", &[0.0, 1.0, 2.0, 4.0]);
const VSM: [Knob; 3] =
    [knob("bleed-reduction", &[0.0, 0.1, 0.2, 0.3, 0.5]), knob("min-variance", &[1e-7, 1e-6, 1e-5, 1e-4]), BLUR];

/// The parameters searched for an entry, the most telling first; none for baked AO (its bake
/// is ray-traced AO itself, and its radius is the one the reference fixes). The AO techniques'
/// radius is never searched either: the reference is traced at the technique's radius, so
/// changing it would change the question, not the answer.
pub fn knobs(entry: &Entry) -> Vec<Knob> {
    match entry.name {
        "bias:constant" => vec![knob("bias-constant", &[1024.0, 4096.0, 16384.0, 65536.0, 262144.0])],
        "bias:slope" => BIAS_PAIR.to_vec(),
        "bias:normal-offset" => vec![knob("normal-offset", &[0.25, 0.5, 1.0, 2.0, 4.0])],
        "bias:receiver-plane" | "bias:adaptive" => vec![knob("epsilon", &[1.0, 4.0, 16.0, 64.0, 256.0, 1024.0])],
        "pcf:grid" => vec![knob("kernel", &[3.0, 5.0, 7.0, 9.0]), BIAS_PAIR[0], BIAS_PAIR[1]],
        "psm:psm" => vec![
            Knob { flag: "pullback", values: &[0.01, 0.02, 0.05, 0.1, 0.2], scene_scaled: true },
            BIAS_PAIR[0],
            BIAS_PAIR[1],
        ],
        "cascaded_shadows:vsm" => {
            vec![knob("lambda", &[0.5, 0.7, 0.8, 0.9, 0.95, 0.99]), VSM[0], VSM[1], VSM[2]]
        }
        _ => match entry.info.name {
            "point_shadows" | "directional_shadows" | "pcf" | "pcss" | "psm" => BIAS_PAIR.to_vec(),
            // exp(C·z) overflows float32 above C = 88.7 (E4) unless the map keeps C·z itself.
            "esm" if entry.args.contains(&"--log-space") => {
                vec![knob("c", &[20.0, 40.0, 80.0, 160.0, 320.0, 640.0]), BLUR]
            }
            "esm" => vec![knob("c", &[10.0, 20.0, 40.0, 60.0, 80.0]), BLUR],
            "vsm" => VSM.to_vec(),
            "evsm" => {
                vec![knob("c-pos", &[5.0, 10.0, 20.0, 40.0]), knob("c-neg", &[1.0, 2.0, 5.0, 10.0, 20.0]), VSM[0], BLUR]
            }
            "msm" => vec![knob("alpha", &[1e-5, 3e-5, 1e-4, 3e-4, 1e-3]), BLUR],
            "convolution_shadows" => vec![
                knob("offset", &[0.0005, 0.001, 0.002, 0.005, 0.01, 0.02]),
                knob("scale", &[1.0, 2.0, 3.0, 4.0, 6.0]),
                BLUR,
            ],
            "cascaded_shadows" => vec![
                knob("lambda", &[0.5, 0.7, 0.8, 0.9, 0.95, 0.99]),
                knob("blend-band", &[0.0, 0.05, 0.1, 0.2]),
                BIAS_PAIR[0],
                BIAS_PAIR[1],
            ],
            "ssao" => vec![knob("bias", &[0.005, 0.01, 0.02, 0.05, 0.1]), knob("samples", &[8.0, 16.0, 32.0, 64.0])],
            "gtao" => vec![knob("slices", &[1.0, 2.0, 4.0, 8.0]), knob("steps", &[2.0, 4.0, 8.0, 16.0])],
            _ => vec![],
        },
    }
}

/// What a search minimises.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Goal {
    /// Mismatch % against the hard truth, then its MAE.
    Hard,
    /// MAE against the soft truth (the soft section's order).
    Soft,
    /// AO MAE against ray-traced AO.
    Ao,
}

impl Goal {
    /// What breaks a tie of the score.
    pub fn tie_break(self) -> &'static str {
        match self {
            Goal::Hard => "MAE",
            Goal::Soft => "mismatch %",
            Goal::Ao => "correlation",
        }
    }

    /// The score's name, as the tables head it.
    pub fn unit(self) -> &'static str {
        match self {
            Goal::Hard => "mismatch %",
            Goal::Soft => "soft MAE",
            Goal::Ao => "AO MAE",
        }
    }
}

/// A score: the goal's figure, then a tie-break (MAE for the hard goal).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Score {
    pub value: f64,
    pub tie_break: f64,
}

impl Score {
    /// Strictly better: lower, or equal and lower in its tie-break.
    pub fn beats(&self, other: &Score) -> bool {
        self.value < other.value || (self.value == other.value && self.tie_break < other.tie_break)
    }
}

/// One setting tried: the knobs' values as flags (the defaults' own values where a knob was
/// left alone) and its score on the search's view.
#[derive(Clone, Debug, Serialize)]
pub struct Trial {
    pub values: BTreeMap<&'static str, Option<f32>>,
    pub score: Option<Score>,
    /// Why the setting could not be scored (a value the technique refuses here, say).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// The search of one entry for one goal: every setting tried, in order, the first being the
/// defaults.
#[derive(Clone, Debug, Serialize)]
pub struct Search {
    pub goal: Goal,
    pub size: [u32; 2],
    /// The entry's own value of each knob (None: the technique derives it, e.g. PSM's
    /// pull-back from the shadow distance).
    pub defaults: BTreeMap<&'static str, Option<f32>>,
    pub trials: Vec<Trial>,
    /// Index of the best trial.
    pub best: usize,
    pub seconds: f64,
    /// The share of the budget ran out before every knob's values were tried.
    pub cut_short: bool,
    /// The knobs whose best value sits at an end of their declared range: the score was still
    /// improving there, and the range stopped the search.
    pub at_range_end: Vec<&'static str>,
    /// GL errors reported while the search rendered (KHR_debug).
    pub gl_errors: Vec<String>,
}

impl Search {
    /// The best setting's flags: only the knobs it moved from their defaults.
    pub fn best_flags(&self) -> Vec<String> {
        moved_flags(&self.trials[self.best].values, &self.defaults)
    }

    /// The best setting, changed knobs only, as `--flag default → value` text.
    pub fn changes(&self) -> String {
        let best = &self.trials[self.best].values;
        let moved: Vec<String> = best
            .iter()
            .filter(|(flag, v)| self.defaults.get(*flag) != Some(*v))
            .map(|(flag, v)| {
                let was = self.defaults.get(flag).copied().flatten().map_or("auto".to_string(), number);
                format!("--{flag} {was} → {}", v.map_or("auto".to_string(), number))
            })
            .collect();
        if moved.is_empty() {
            "defaults".to_string()
        } else {
            moved.join(", ")
        }
    }
}

/// The flags of the knobs `values` moves from `defaults`, as the technique's command line takes
/// them.
fn moved_flags(
    values: &BTreeMap<&'static str, Option<f32>>,
    defaults: &BTreeMap<&'static str, Option<f32>>,
) -> Vec<String> {
    values
        .iter()
        .filter(|(flag, v)| defaults.get(*flag) != Some(*v))
        .filter_map(|(flag, v)| v.map(|v| [format!("--{flag}"), number(v)]))
        .flatten()
        .collect()
}

/// A value as its flag takes it: an integer without a point, small numbers in exponent form.
fn number(v: f32) -> String {
    if v.fract() == 0.0 && v.abs() < 1e7 {
        format!("{}", v as i64)
    } else if v.abs() < 1e-3 {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// `v` rounded to `digits` significant digits (a length scaled to the scene, written short).
fn significant(v: f32, digits: i32) -> f32 {
    if v == 0.0 {
        return 0.0;
    }
    let scale = 10f32.powi(digits - 1 - v.abs().log10().floor() as i32);
    (v * scale).round() / scale
}

/// The score of the renderer's last frame for `goal`.
pub fn score(r: &Renderer, goal: Goal, model: LightModel, soft: LightModel) -> anyhow::Result<Score> {
    Ok(match goal {
        Goal::Hard => {
            let m = r.reference(model)?.metrics;
            Score { value: m.mismatch_pct, tie_break: m.mae }
        }
        Goal::Soft => {
            let m = r.reference(soft)?.metrics;
            Score { value: m.mae, tie_break: m.mismatch_pct }
        }
        Goal::Ao => {
            let ao = r.reference(model)?.ao.ok_or_else(|| anyhow::anyhow!("no AO reference for an AO goal"))?;
            Score { value: ao.mae, tie_break: -ao.correlation }
        }
    })
}

/// The view size the search renders at: half the view's, at least 64×36.
pub fn search_size((w, h): (u32, u32)) -> (u32, u32) {
    ((w / 2).max(64.min(w)), (h / 2).max(36.min(h)))
}

/// What one search needs besides the entry: the scene, its light, the flags every setting
/// carries (`--shadow-size`, PCSS's light) and the two light models.
pub struct Setup<'a> {
    pub gpu: &'a Rc<Gpu>,
    pub scene: &'a Scene,
    pub light: Option<Light>,
    pub base_flags: &'a [String],
    pub model: LightModel,
    pub soft: LightModel,
    pub size: (u32, u32),
}

/// Searches `entry`'s knobs for `goal` within `budget`: the defaults first, then each knob's
/// values in turn. One renderer for the search (the view, its targets and the scene uploaded
/// once), the technique rebuilt for each setting.
pub fn search(setup: &Setup, entry: &Entry, goal: Goal, budget: Duration) -> anyhow::Result<Search> {
    let start = Instant::now();
    let errors_before = setup.gpu.errors().len();
    let knobs = knobs(entry);
    let build = |gpu: &Gpu, scene: &Scene, flags: &[String]| {
        let mut all = setup.base_flags.to_vec();
        all.extend_from_slice(flags);
        entry.build(gpu, scene, setup.light, &all)
    };
    let mut r = Renderer::new(setup.gpu.clone(), setup.scene.clone(), setup.size, |g, s| build(g, s, &[]))?;
    let params = r.technique.report()["params"].clone();
    let defaults: BTreeMap<&'static str, Option<f32>> =
        knobs.iter().map(|k| (k.flag, params[k.flag.replace('-', "_")].as_f64().map(|v| v as f32))).collect();
    r.render_untimed();
    let first = score(&r, goal, setup.model, setup.soft)?;
    let mut trials = vec![Trial { values: defaults.clone(), score: Some(first), error: None }];
    let (mut best, mut best_score) = (0, first);
    let diagonal = setup.scene.bounds.size().length();
    let mut cut_short = false;
    'rounds: for _round in 0..2 {
        let before = best;
        for k in &knobs {
            let listed: Vec<f32> =
                k.values.iter().map(|&v| if k.scene_scaled { significant(v * diagonal, 3) } else { v }).collect();
            let range = entry_range(entry, k.flag);
            let end = search_knob(&listed, range.as_ref(), trials[best].values[k.flag], |v| {
                let mut values = trials[best].values.clone();
                values.insert(k.flag, Some(v));
                if trials.iter().any(|t| t.values == values) {
                    return Tried::Before;
                }
                if start.elapsed() > budget {
                    return Tried::OutOfTime;
                }
                let flags = moved_flags(&values, &defaults);
                let scored = build(&r.gpu, &r.scene, &flags).and_then(|t| {
                    r.technique = t;
                    r.render_untimed();
                    score(&r, goal, setup.model, setup.soft)
                });
                let trial = match scored {
                    Ok(s) => Trial { values, score: Some(s), error: None },
                    Err(e) => Trial { values, score: None, error: Some(super::super::cli::sentence(&e)) },
                };
                let improved = trial.score.filter(|s| s.beats(&best_score));
                if let Some(s) = improved {
                    (best, best_score) = (trials.len(), s);
                }
                trials.push(trial);
                if improved.is_some() {
                    Tried::Better
                } else {
                    Tried::NotBetter
                }
            });
            if end == KnobEnd::OutOfTime {
                cut_short = true;
                break 'rounds;
            }
        }
        if best == before {
            break;
        }
    }
    let at_range_end = knobs
        .iter()
        .map(|k| k.flag)
        .filter(|f| at_range_end(entry_range(entry, f).as_ref(), trials[best].values[f]))
        .collect();
    Ok(Search {
        goal,
        size: [setup.size.0, setup.size.1],
        defaults,
        trials,
        best,
        seconds: start.elapsed().as_secs_f64(),
        cut_short,
        at_range_end,
        gl_errors: setup.gpu.errors().iter().skip(errors_before).map(|e| e.message.clone()).collect(),
    })
}

/// An entry at its best for one goal: the search, and the full-size frame of its best setting
/// when that beat the defaults' full-size frame (otherwise the defaults stay, and say why).
pub(super) struct Tuned {
    search: Search,
    default_score: Score,
    /// The full-size frame of the search's best setting and its score; None when the search's
    /// best was the defaults.
    frame: Option<(Measured, Score)>,
    /// Why the defaults stayed, if they did.
    kept: Option<String>,
}

impl Tuned {
    /// The score the tuned row stands at: the tuned frame's, or the defaults' where they stayed.
    fn score(&self) -> Score {
        match (&self.frame, &self.kept) {
            (Some((_, s)), None) => *s,
            _ => self.default_score,
        }
    }

    /// The tuned frame, when it is the row's.
    pub(super) fn measured(&self) -> Option<&Measured> {
        self.frame.as_ref().filter(|_| self.kept.is_none()).map(|(m, _)| m)
    }

    /// report.json's record: the scores, the setting, why the defaults stayed (if they did),
    /// the tuned frame's figures and the whole search (every setting tried and its score).
    pub(super) fn to_json(&self) -> serde_json::Value {
        let frame = self.frame.as_ref().map(|(m, s)| {
            json!({ "score": s, "timing_ms": m.timing, "reference": m.metrics, "ao_reference": m.ao,
                    "soft_reference": m.soft.as_ref().map(|s| s.metrics), "gl_errors": m.gl_errors })
        });
        json!({
            "goal": self.search.goal,
            "default_score": self.default_score,
            "score": self.score(),
            "gain": self.default_score.value - self.score().value,
            "flags": if self.kept.is_some() { Vec::new() } else { self.search.best_flags() },
            "setting": self.changes(),
            "kept_defaults": self.kept,
            "full_size_frame": frame,
            "search": self.search,
        })
    }

    /// The setting the tuned row stands at, as `--flag default → value` text.
    pub(super) fn changes(&self) -> String {
        if self.kept.is_some() {
            "defaults".to_string()
        } else {
            self.search.changes()
        }
    }
}

/// A frame's full-size score for `goal`, as the search scores (None when the frame has no such
/// score: an entry outside the soft section has no soft one).
fn full_score(m: &Measured, goal: Goal) -> Option<Score> {
    match goal {
        Goal::Hard => Some(Score { value: m.metrics.mismatch_pct, tie_break: m.metrics.mae }),
        Goal::Soft => m.soft.as_ref().map(|s| Score { value: s.metrics.mae, tie_break: s.metrics.mismatch_pct }),
        Goal::Ao => m.ao.map(|a| Score { value: a.mae, tie_break: -a.correlation }),
    }
}

/// `--tune`: every entry with knobs searched for its goal (hard or AO; and soft, for the soft
/// section's entries) within an even share of what is left of `budget` seconds, its best
/// setting rendered at full size. Returns the tuning's summary for report.json.
#[allow(clippy::too_many_arguments)]
pub(super) fn tune_rows(
    gpu: &Rc<Gpu>,
    scene: &Scene,
    common: &CommonArgs,
    frames: u32,
    model: LightModel,
    soft_model: LightModel,
    budget: f32,
    rows: &mut [Row],
) -> anyhow::Result<serde_json::Value> {
    let start = std::time::Instant::now();
    let budget = std::time::Duration::from_secs_f32(budget);
    let mut searches = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        let Ok(m) = &r.result else { continue };
        let Some(entry) = crate::techniques::entry(r.name) else { continue };
        if knobs(entry).is_empty() {
            continue;
        }
        searches.push((i, if r.light == LightKind::Ambient { Goal::Ao } else { Goal::Hard }));
        if m.soft.is_some() {
            searches.push((i, Goal::Soft));
        }
    }
    let size = search_size(common.size);
    let bar = crate::report::progress(searches.len() as u64, "tune", "tune [{bar:30}] {pos}/{len} {msg}");
    for (k, &(i, goal)) in searches.iter().enumerate() {
        let row = &rows[i];
        let entry = crate::techniques::entry(row.name).expect("the row's entry");
        bar.set_message(format!("{} ({})", row.name, goal.unit()));
        let light = light_for(entry.light, common);
        let setup = Setup { gpu, scene, light, base_flags: &row.flags, model, soft: soft_model, size };
        let share = budget.saturating_sub(start.elapsed()) / (searches.len() - k) as u32;
        // The searches are only of rows that have this goal's score.
        let Some(default_score) = row.result.as_ref().ok().and_then(|m| full_score(m, goal)) else { continue };
        let search = search(&setup, entry, goal, share)?;
        let best = search.best_flags();
        let (frame, kept) = if best.is_empty() {
            (None, Some(format!("no setting tried beat the defaults on the {}x{} view", size.0, size.1)))
        } else {
            let mut flags = row.flags.clone();
            flags.extend(best);
            let soft = (goal == Goal::Soft).then_some(soft_model);
            let m =
                measure(gpu, scene, common, frames, model, soft, |gpu, scene| entry.build(gpu, scene, light, &flags))?;
            let s = full_score(&m, goal).expect("the tuned frame is scored for its goal");
            let kept = (!s.beats(&default_score)).then(|| {
                format!(
                    "the {}x{} view's best scored {:.4} at full size, the defaults {:.4}",
                    size.0, size.1, s.value, default_score.value
                )
            });
            (Some((m, s)), kept)
        };
        let tuned = Tuned { search, default_score, frame, kept };
        if goal == Goal::Soft {
            rows[i].soft_tuned = Some(tuned);
        } else {
            rows[i].tuned = Some(tuned);
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(json!({
        "budget_s": budget.as_secs_f64(),
        "seconds": start.elapsed().as_secs_f64(),
        "search_size": [size.0, size.1],
        "searches": searches.len(),
    }))
}

/// `--tune`'s summary of one table (`rows` in the table's order): each entry's default and
/// tuned score, the gain, the setting chosen, the settings tried and its rank before and after
/// (an entry with nothing to search says so); empty without `tuning`.
pub(super) fn tuning_table(tuning: bool, rows: &[&Row], tuned: impl Fn(&Row) -> Option<&Tuned>, goal: Goal) -> String {
    if !tuning {
        return String::new();
    }
    let unit = goal.unit();
    let default_of = |r: &Row| {
        tuned(r)
            .map(|t| t.default_score.value)
            .or_else(|| r.result.as_ref().ok().and_then(|m| full_score(m, goal)).map(|s| s.value))
    };
    let tuned_of = |r: &Row| tuned(r).map(|t| t.score().value).or_else(|| default_of(r));
    let rank = |r: &Row, of: &dyn Fn(&Row) -> Option<f64>| {
        let mine = of(r)?;
        Some(1 + rows.iter().filter(|o| of(o).is_some_and(|v| v < mine)).count())
    };
    let mut md = format!("\n### Tuned (--tune)\n\nEach entry's principal parameters searched against the same truth at half the view's size, the best setting rendered again here; the defaults stay where no setting beat them at both sizes. Rank: by {unit} in this table, with every entry at its defaults and then at its tuned setting. A tuned row's frame time is its own frame loop's, timed later in the run: compare the times only where the setting changes the work (a blur, a kernel, samples), as runs here vary by tens of percent.\n\n| technique | default {unit} | tuned {unit} | gain | setting | settings tried | rank, default → tuned |\n|---|---|---|---|---|---|---|\n");
    for r in rows {
        let Some(t) = tuned(r) else {
            let nothing = crate::techniques::entry(r.name).is_some_and(|e| knobs(e).is_empty());
            if let (true, Some(d)) = (nothing, default_of(r)) {
                let ranks =
                    rank(r, &default_of).map_or("–".into(), |a| format!("{a} → {}", rank(r, &tuned_of).unwrap_or(a)));
                md += &format!("| {} | {d:.4} | {d:.4} | – | not searched: no parameter of its own to search (README) | 0 | {ranks} |\n", r.name);
            }
            continue;
        };
        let (d, v) = (t.default_score.value, t.score().value);
        let gain = if d == v && t.kept.is_none() {
            format!("0 (a tie, won on {})", goal.tie_break())
        } else if d > 0.0 {
            format!("{:.4} ({:.0} %)", d - v, 100.0 * (d - v) / d)
        } else {
            format!("{:.4}", d - v)
        };
        let setting = match &t.kept {
            Some(why) => format!("defaults ({why})"),
            None if !t.search.at_range_end.is_empty() => {
                let flags: Vec<String> = t.search.at_range_end.iter().map(|f| format!("--{f}")).collect();
                format!(
                    "{} (at the end of the declared range of {}: still improving there)",
                    t.changes(),
                    flags.join(", ")
                )
            }
            None => t.changes(),
        };
        let cut = if t.search.cut_short { ", budget spent" } else { "" };
        let ranks = match (rank(r, &default_of), rank(r, &tuned_of)) {
            (Some(a), Some(b)) => format!("{a} → {b}"),
            _ => "–".into(),
        };
        md += &format!(
            "| {} | {d:.4} | {v:.4} | {gain} | {setting} | {}{cut} | {ranks} |\n",
            r.name,
            t.search.trials.len()
        );
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_score_beats_only_when_strictly_better() {
        let s = |value, tie_break| Score { value, tie_break };
        assert!(s(1.0, 9.0).beats(&s(2.0, 0.0)));
        assert!(s(1.0, 0.1).beats(&s(1.0, 0.2)));
        assert!(!s(1.0, 0.2).beats(&s(1.0, 0.2)), "a tie keeps the defaults");
        assert!(!s(2.0, 0.0).beats(&s(1.0, 9.0)));
    }

    #[test]
    fn every_knob_is_a_flag_of_its_entry() {
        for e in crate::techniques::REGISTRY {
            let flags = e.flag_names();
            for k in knobs(e) {
                assert!(flags.iter().any(|f| f == k.flag), "{}: --{} is not one of its flags", e.name, k.flag);
            }
        }
    }

    #[test]
    fn values_are_written_as_their_flags_take_them() {
        assert_eq!(number(16384.0), "16384");
        assert_eq!(number(0.25), "0.25");
        assert_eq!(number(1e-5), "1e-5");
        assert_eq!(number(significant(2.019901, 3)), "2.02");
        assert_eq!(number(significant(0.0123456, 3)), "0.0123");
    }
}
