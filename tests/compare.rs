//! The comparison program end to end, through its binary: the default scene and a real OBJ
//! model, every output written, every registered technique in the report.

mod common;

use std::path::{Path, PathBuf};

use shadowlab::techniques::REGISTRY;

fn real_model(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models").join(name)
}

fn compare(scene: &str, tag: &str) -> serde_json::Value {
    let out = std::env::temp_dir().join(format!("shadowlab-compare-{tag}-{}", std::process::id()));
    let (code, log) = common::run_example(
        "compare",
        &["--scene", scene, "--size", "320x180", "--frames", "2", "--out", out.to_str().unwrap()],
    );
    assert_eq!(code, 0, "{log}");
    for f in ["grid.png", "soft_grid.png", "report.md", "report.json", "pareto.png"] {
        let p = out.join(f);
        assert!(p.metadata().map(|m| m.len() > 0).unwrap_or(false), "{f} missing for {scene}");
    }
    let grid = image::open(out.join("grid.png")).unwrap();
    assert!(grid.width() >= 320 * 3, "grid.png is {}x{}", grid.width(), grid.height());
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    for e in REGISTRY {
        assert!(md.contains(e.name), "report.md lacks {}", e.name);
        let t = report["techniques"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["name"] == e.name)
            .unwrap_or_else(|| panic!("report.json lacks {}", e.name));
        assert!(t.get("error").is_none(), "{} failed: {}", e.name, t["error"]);
        assert!(t["reference"]["mismatch_pct"].as_f64().is_some());
        assert_eq!(t["gl_errors"].as_array().map(Vec::len), Some(0), "{}: GL errors", e.name);
        // The soft section scores exactly its entries against the soft reference.
        let soft = shadowlab::app::compare::SOFT_ENTRIES.contains(&e.name);
        assert_eq!(t["soft_reference"]["mae"].as_f64().is_some(), soft, "{}: soft reference", e.name);
    }
    let soft_table = md.split("## Soft shadows").nth(1).expect("report.md has a soft-shadow section");
    for name in shadowlab::app::compare::SOFT_ENTRIES {
        assert!(soft_table.contains(&format!("| {name} |")), "the soft section lacks {name}");
    }
    assert_eq!(report["soft_reference_model"]["radius"].as_f64(), Some(2.0));
    // Every shadow table says what its percentages are of.
    for table in md.split("\n## ").skip(1).filter(|t| !t.starts_with("Ambient") && !t.starts_with("Summary")) {
        assert!(table.contains("Each percentage is of the receivers scored ("), "undefined percentages in ## {table}");
    }
    summary_follows_from_the_tables(&md, &report);
    // A result that looks backwards is explained, exactly when it is backwards.
    let mismatch = |name: &str| {
        let t = report["techniques"].as_array().unwrap().iter().find(|t| t["name"] == name).unwrap();
        t["reference"]["mismatch_pct"].as_f64().unwrap()
    };
    for (entry, against, note) in [
        (
            "directional_shadows:snap",
            "directional_shadows:visible",
            "*directional_shadows:snap is more wrong than :visible",
        ),
        ("vsm:bleed-reduction", "vsm", "*vsm:bleed-reduction has more pixels wrong than vsm"),
    ] {
        let backwards = mismatch(entry) > mismatch(against);
        assert_eq!(md.contains(note), backwards, "{entry} against {against}: note shown = {}", !backwards);
    }
    let _ = std::fs::remove_dir_all(out);
    report
}

/// report.md opens with the best entry per question at equal memory, and its shadow answers
/// follow from report.json: the lowest figure among the entries of the question's lights that
/// hold no more shadow-map memory than most entries of their light do (the smaller on a tie),
/// and, where an entry holding more scores lower still, that entry named after it.
fn summary_follows_from_the_tables(md: &str, report: &serde_json::Value) {
    let summary =
        md.split("\n## ").nth(1).filter(|s| s.starts_with("Summary")).expect("report.md opens with a summary");
    let rows: Vec<&serde_json::Value> =
        report["techniques"].as_array().unwrap().iter().filter(|t| t.get("error").is_none()).collect();
    let light = |t: &serde_json::Value| t["light"].as_str().unwrap().to_string();
    let bytes = |t: &serde_json::Value| t["bytes"].as_u64().unwrap();
    let budget = |kind: &str| {
        let of: Vec<u64> = rows.iter().filter(|t| light(t) == kind).map(|t| bytes(t)).collect();
        let count = |b: u64| of.iter().filter(|&&x| x == b).count();
        of.iter().copied().max_by(|&a, &b| count(a).cmp(&count(b)).then(b.cmp(&a))).unwrap()
    };
    let questions: [(&str, &[&str], &str); 4] = [
        ("hard edges, point light", &["point"], "mismatch_pct"),
        ("hard edges, directional light", &["directional"], "mismatch_pct"),
        ("least false shadow (acne, over-darkening)", &["point", "directional"], "false_shadow_pct"),
        ("least missing shadow (light bleeding, gaps at contact)", &["point", "directional"], "missing_shadow_pct"),
    ];
    for (question, lights, figure) in questions {
        let score = |t: &&&serde_json::Value| t["reference"][figure].as_f64().unwrap();
        let asked: Vec<&&serde_json::Value> = rows.iter().filter(|t| lights.contains(&light(t).as_str())).collect();
        let lowest = |v: &mut dyn Iterator<Item = &&&serde_json::Value>| {
            v.min_by(|a, b| score(a).total_cmp(&score(b))).map(|t| (t["name"].as_str().unwrap().to_string(), score(t)))
        };
        let (best, at) = lowest(&mut asked.iter().filter(|t| bytes(t) <= budget(&light(t)))).unwrap();
        let (any, lower) = lowest(&mut asked.iter()).unwrap();
        let line = summary.lines().find(|l| l.starts_with(&format!("- {question}: "))).expect(question);
        assert!(line.starts_with(&format!("- {question}: {best}, ")), "expected {best}: {line}");
        let more = format!("with more memory {any},");
        assert_eq!(
            line.contains(&more),
            any != best && lower < at,
            "{question}: {any} at {lower} against {at}: {line}"
        );
    }
}

#[test]
fn compare_runs_on_the_default_scene() {
    let _lock = common::gl_lock();
    let r = compare("default", "default");
    assert_eq!(r["scene"]["name"], "default");
}

#[test]
fn compare_runs_on_a_real_obj_model() {
    let _lock = common::gl_lock();
    let model = real_model("stanford-bunny-5k.obj");
    let r = compare(model.to_str().unwrap(), "bunny");
    assert_eq!(r["scene"]["name"], "stanford-bunny-5k.obj");
}

#[test]
fn compare_rejects_an_unknown_technique() {
    let (code, log) = common::run_example("compare", &["--techniques", "raytraced_magic", "--size", "64x64"]);
    assert_ne!(code, 0);
    assert!(log.starts_with("error: unknown technique 'raytraced_magic'"), "{log}");
}

/// `compare --tune` with `args`, its report.json and report.md.
fn tune(tag: &str, args: &[&str]) -> (serde_json::Value, String) {
    let out = std::env::temp_dir().join(format!("shadowlab-tune-{tag}-{}", std::process::id()));
    let mut all = vec!["--tune", "--frames", "1", "--out", out.to_str().unwrap()];
    all.extend_from_slice(args);
    let (code, log) = common::run_example("compare", &all);
    assert_eq!(code, 0, "{log}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let _ = std::fs::remove_dir_all(out);
    (report, md)
}

/// Every search starts from the entry's defaults, and no tuned row stands below its default
/// row, for the hard, soft and AO goals. psm:uniform is in the list because its half-size best
/// scores worse than its defaults at full size (measured at 320x180: 0.0271 % against
/// 0.0237 %): the full-size check must keep the defaults there.
#[test]
fn a_tuned_row_is_never_worse_than_its_default_row() {
    let _lock = common::gl_lock();
    let list = "psm:uniform,vsm:bleed-reduction,esm:mipmaps,pcf:grid,gtao";
    let (report, md) = tune("never-worse", &["--techniques", list, "--size", "320x180", "--tune-budget", "40"]);
    let mut searched = 0;
    let mut gained = 0;
    for t in report["techniques"].as_array().unwrap() {
        for goal in ["tuned", "soft_tuned"] {
            let tuned = &t[goal];
            if tuned.is_null() {
                continue;
            }
            searched += 1;
            let (default, score) =
                (tuned["default_score"]["value"].as_f64().unwrap(), tuned["score"]["value"].as_f64().unwrap());
            assert!(score <= default, "{} {goal}: tuned {score} worse than the defaults' {default}", t["name"]);
            if score < default {
                gained += 1;
            }
            let search = &tuned["search"];
            assert_eq!(search["trials"][0]["values"], search["defaults"], "{}: the search starts elsewhere", t["name"]);
            assert!(search["trials"].as_array().unwrap().len() > 1, "{}: only the defaults were tried", t["name"]);
            assert_eq!(search["gl_errors"].as_array().map(Vec::len), Some(0), "{}: GL errors in the search", t["name"]);
            let frame = &tuned["full_size_frame"];
            if !frame.is_null() {
                assert_eq!(frame["gl_errors"].as_array().map(Vec::len), Some(0), "{}: GL errors", t["name"]);
            }
            // The row's score is its full-size frame's, or the defaults' where they stayed.
            match tuned["kept_defaults"].as_str() {
                Some(_) => assert_eq!(score, default),
                None => assert_eq!(tuned["full_size_frame"]["score"]["value"].as_f64(), Some(score)),
            }
        }
    }
    // Five entries for their own goal, pcf:grid for the soft one too.
    assert_eq!(searched, 6, "{report}");
    assert!(gained >= 1, "tuning improved nothing: {report}");
    assert!(md.contains("### Tuned (--tune)") && md.contains("↳ "), "{md}");
    assert!(report["tune"]["seconds"].as_f64().is_some());
}

/// A light 80° above the default stage grazes its walls and box sides, where bias:constant's
/// 16384 units (acne-free from 5° to 45°, B6) leave acne: measured at 320x180, 80°: 2.79 %
/// wrong at the defaults, 0.099 % tuned (262144 units; at 75°: 2.13 % and 0.085 %, 65536).
/// Tuning must find a larger constant and cut the error to under a quarter.
#[test]
fn tuning_finds_a_better_bias_under_a_light_grazing_the_walls() {
    let _lock = common::gl_lock();
    let args = [
        "--techniques",
        "bias:constant",
        "--size",
        "320x180",
        "--no-soft",
        "--tune-budget",
        "15",
        "--light-dir=-0.1370,-0.9848,-0.1066",
    ];
    let (report, _) = tune("grazing", &args);
    let tuned = &report["techniques"][0]["tuned"];
    let (default, score) =
        (tuned["default_score"]["value"].as_f64().unwrap(), tuned["score"]["value"].as_f64().unwrap());
    assert!(default > 1.0, "the defaults are not wrong here ({default} % mismatch): the test lost its scene");
    assert!(score < default / 4.0, "tuned {score} % against the defaults' {default} %: {tuned}");
    let flags: Vec<&str> = tuned["flags"].as_array().unwrap().iter().filter_map(|f| f.as_str()).collect();
    let units: f64 = flags[1].parse().unwrap();
    assert!(flags[0] == "--bias-constant" && units > 16384.0, "{flags:?}");
}
