//! The scoreboard (issue 40): every registry entry's score on the default stage and on every
//! `compare --scenario` stage, checked in as `tests/scoreboard.csv`. The goldens guard the
//! default stage pixel by pixel; this guards every stage's score, so a change that makes any
//! technique worse anywhere (a speed-up that costs precision on the kilometre street) fails
//! here, with the whole table of what changed.
//!
//! Each row: the stage, the entry, and over the stage's region the MAE and the % of receivers
//! on the wrong side of 0.5 (the receivers whose shading depends on visibility; for AO
//! entries the AO error over every receiver), and the whole view's score (mismatch % for a
//! shadow, AO MAE for AO). A shadow entry is scored against the stage's truth (hard, or the
//! soft scenario's 2° sun; hard on the AO stage), an AO entry against ray-traced AO at its
//! radius. An entry a stage refuses keeps its sentence in the row.
//!
//! Rewriting the table needs `UPDATE_SCOREBOARD=1`, refused under `CI=true`, and prints old
//! against new.

mod common;

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::rc::Rc;

use shadowlab::app::scenarios::{Scenario, SCENARIOS};
use shadowlab::techniques::{LightKind, REGISTRY};

/// The scenarios' size in tests/scenarios.rs, where their margins were measured. At 320x180
/// the street's SDSM line (a cascade's first row of pixels lit through the trees' shadows)
/// still shows, but covers a handful of pixels.
const SIZE: (u32, u32) = (640, 360);

/// Every stage's scores are the same from run to run and on EGL and OSMesa (measured on
/// 12-22: 0 of the 320 rows differ in any digit, two runs on EGL and one on OSMesa). A score
/// is one pixel's worth coarse: one more pixel on the wrong side of 0.5 moves the region's %
/// by 100 / N and its MAE by up to 1 / N, N the region's receivers. A row fails when it is
/// worse by more than half of that (the CSV's six decimals round far below it).
const PIXELS_OF_MARGIN: f64 = 0.5;

#[derive(Clone, Debug, PartialEq)]
enum Score {
    Scored { mae: f64, pct: f64, whole: f64, pixels: usize },
    Refused(String),
}

fn path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/scoreboard.csv")
}

fn stages() -> Vec<Scenario> {
    let mut v = vec![Scenario::default_stage().expect("the default stage loads")];
    v.extend(SCENARIOS.iter().map(|s| Scenario { ..*s }));
    v
}

fn measure(backend_gpu: &Rc<shadowlab::gl::Gpu>) -> BTreeMap<(String, String), Score> {
    let mut table = BTreeMap::new();
    for stage in stages() {
        let scene = stage.scene().unwrap_or_else(|e| panic!("{}: {e}", stage.name));
        let start = std::time::Instant::now();
        for e in REGISTRY {
            let score = match stage.score(backend_gpu, &scene, SIZE, 1, e.name, &[]) {
                Ok((_, _, s)) => {
                    assert_eq!(s.gl_errors, 0, "{} / {}: GL errors", stage.name, e.name);
                    Score::Scored { mae: s.mae, pct: s.mismatch_pct, whole: s.whole_view, pixels: s.region_pixels }
                }
                Err(err) => Score::Refused(format!("{err:#}").replace([',', '\n'], ";")),
            };
            table.insert((stage.name.to_string(), e.name.to_string()), score);
        }
        eprintln!("scoreboard: {} scored in {:.1} s", stage.name, start.elapsed().as_secs_f64());
    }
    table
}

fn row(score: &Score) -> String {
    match score {
        Score::Scored { mae, pct, whole, pixels } => format!("{mae:.6},{pct:.6},{whole:.6},{pixels},"),
        Score::Refused(why) => format!(",,,,{why}"),
    }
}

fn write(table: &BTreeMap<(String, String), Score>) {
    let mut csv = String::from("stage,entry,region_mae,region_pct_wrong,whole_view,region_pixels,refused\n");
    for ((stage, entry), score) in table {
        csv += &format!("{stage},{entry},{}\n", row(score));
    }
    std::fs::write(path(), csv).unwrap();
}

fn read() -> BTreeMap<(String, String), Score> {
    let text = std::fs::read_to_string(path())
        .unwrap_or_else(|e| panic!("{} unreadable ({e}); run with UPDATE_SCOREBOARD=1 to write it", path().display()));
    text.lines()
        .skip(1)
        .map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            assert_eq!(f.len(), 7, "scoreboard.csv: a row of 7 fields, not {line}");
            let score = if f[6].is_empty() {
                let num = |i: usize| f[i].parse::<f64>().unwrap_or_else(|_| panic!("scoreboard.csv: {line}"));
                Score::Scored { mae: num(2), pct: num(3), whole: num(4), pixels: f[5].parse().unwrap() }
            } else {
                Score::Refused(f[6].to_string())
            };
            ((f[0].to_string(), f[1].to_string()), score)
        })
        .collect()
}

/// Why `new` is worse than `old`, if it is by more than the margin.
fn worse(old: &Score, new: &Score, ao: bool) -> Option<String> {
    match (old, new) {
        (Score::Scored { mae, pct, whole, pixels }, Score::Scored { mae: m, pct: p, whole: w, .. }) => {
            let n = (*pixels).max(1) as f64;
            let mut why = Vec::new();
            if m - mae > PIXELS_OF_MARGIN / n {
                why.push(format!("region MAE {mae:.6} -> {m:.6}"));
            }
            if p - pct > PIXELS_OF_MARGIN * 100.0 / n {
                why.push(format!("region % wrong {pct:.4} -> {p:.4}"));
            }
            // The whole view's % wrong (AO: MAE) counts at least the region's receivers, so the
            // region's pixel is the coarser unit.
            if w - whole > PIXELS_OF_MARGIN * if ao { 1.0 } else { 100.0 } / n {
                why.push(format!("whole view {whole:.4} -> {w:.4}"));
            }
            (!why.is_empty()).then(|| why.join(", "))
        }
        (Score::Scored { .. }, Score::Refused(why)) => Some(format!("now refused: {why}")),
        (Score::Refused(_), _) => None,
    }
}

#[test]
fn no_entry_gets_worse_on_any_stage() {
    let _lock = common::gl_lock();
    // SCOREBOARD_BACKEND=osmesa measures the same table on OSMesa (how the margin's noise was
    // measured); the default, and CI's, is EGL.
    let gpu = Rc::new(match std::env::var("SCOREBOARD_BACKEND").as_deref() {
        Ok("osmesa") => shadowlab::gl::Gpu::headless(shadowlab::context::Backend::Osmesa, None).expect("OSMesa"),
        _ => common::egl(),
    });
    let new = measure(&gpu);
    common::assert_no_gl_errors(&gpu);
    let update = std::env::var("UPDATE_SCOREBOARD").is_ok_and(|v| v == "1");
    if update {
        assert!(
            !std::env::var("CI").is_ok_and(|v| v == "true"),
            "UPDATE_SCOREBOARD=1 is refused under CI=true: the scoreboard is rewritten by hand, with the changes read"
        );
    }
    let old = if path().exists() || !update { read() } else { BTreeMap::new() };
    let mut changes = Vec::new();
    let mut failures = Vec::new();
    for (key, score) in &new {
        match old.get(key) {
            Some(o) if row(o) == row(score) => {}
            Some(o) => {
                let ao = REGISTRY.iter().any(|e| e.name == key.1 && e.light == LightKind::Ambient);
                let verdict = worse(o, score, ao);
                changes.push(format!(
                    "{:<10} {:<36} old {}  new {}{}",
                    key.0,
                    key.1,
                    row(o),
                    row(score),
                    verdict.as_ref().map_or(String::new(), |w| format!("  WORSE: {w}"))
                ));
                if let Some(w) = verdict {
                    failures.push(format!("{} / {}: {w}", key.0, key.1));
                }
            }
            None => {
                changes.push(format!("{:<10} {:<36} new row {}", key.0, key.1, row(score)));
                failures.push(format!("{} / {}: not in scoreboard.csv", key.0, key.1));
            }
        }
    }
    for key in old.keys().filter(|k| !new.contains_key(*k)) {
        changes.push(format!("{:<10} {:<36} gone", key.0, key.1));
        failures.push(format!("{} / {}: in scoreboard.csv, no longer measured", key.0, key.1));
    }
    eprintln!(
        "scoreboard: {} rows, {} changed (columns: region MAE, region % wrong, whole view, region pixels, refused)",
        new.len(),
        changes.len()
    );
    for c in &changes {
        eprintln!("  {c}");
    }
    if update {
        write(&new);
        eprintln!("scoreboard: wrote {} ({} rows)", path().display(), new.len());
        return;
    }
    assert!(failures.is_empty(), "{} rows worse than tests/scoreboard.csv:\n{}", failures.len(), failures.join("\n"));
}
