//! The comparison program end to end, through its binary: the default scene and a real OBJ
//! model, every output written, every registered technique in the report.

mod common;

use std::path::{Path, PathBuf};

use shadowlab::techniques::REGISTRY;

fn real_model(name: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let shared = root.join("../shared/assets/real").join(name);
    // The same bytes ship in assets/models for checkouts without the course's shared folder.
    if shared.exists() {
        shared
    } else {
        root.join("assets/models").join(name)
    }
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
    for table in md.split("\n## ").skip(1).filter(|t| !t.starts_with("Ambient")) {
        assert!(table.contains("Each percentage is of the receivers scored ("), "undefined percentages in ## {table}");
    }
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
