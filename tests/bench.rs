//! `bench --quick` (tiny sizes, 2 frames) runs and writes valid CSV and JSON with every
//! registered technique in them. No timing is asserted.

mod common;

use shadowlab::techniques::REGISTRY;

#[test]
fn quick_bench_writes_every_technique() {
    let _lock = common::gl_lock();
    let out = std::env::temp_dir().join(format!("shadowlab-bench-{}", std::process::id()));
    let (code, log) = common::run_example("bench", &["--quick", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{log}");
    let csv = std::fs::read_to_string(out.join("bench.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 13);
    for line in lines.clone() {
        assert_eq!(line.split(',').count(), header.len(), "ragged row: {line}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("bench.json")).unwrap()).unwrap();
    assert_eq!(json["failures"].as_array().map(Vec::len), Some(0), "{}", json["failures"]);
    let rows = json["rows"].as_array().unwrap();
    for e in REGISTRY {
        assert!(
            rows.iter().any(|r| r["entry"] == e.name && r["pass"] == "frame"),
            "{} missing from bench.json",
            e.name
        );
        assert!(csv.contains(&format!(",{},", e.name)), "{} missing from bench.csv", e.name);
    }
    // The shadow passes carry their ratio to the depth-only floor.
    assert!(rows.iter().any(|r| r["pass"] == "shadow" && r["floor_ratio"].as_f64().is_some()));
    for f in ["shadow_size.png", "filter_size.png", "pareto.png"] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let _ = std::fs::remove_dir_all(out);
}

/// `bench --peer --quick`: every like-for-like configuration and shadowlab's own rows run
/// (their flags parse and build), bench.csv stays rectangular (a label with a comma in it
/// splits its row) and peer.md has one row per configuration.
#[test]
fn quick_peer_bench_runs_every_configuration() {
    let _lock = common::gl_lock();
    let out = std::env::temp_dir().join(format!("shadowlab-peer-{}", std::process::id()));
    let (code, log) = common::run_example("bench", &["--peer", "--quick", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{log}");
    let csv = std::fs::read_to_string(out.join("bench.csv")).unwrap();
    for line in csv.lines() {
        assert_eq!(line.split(',').count(), 13, "ragged row: {line}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("bench.json")).unwrap()).unwrap();
    assert_eq!(json["failures"].as_array().map(Vec::len), Some(0), "{}", json["failures"]);
    let peer = std::fs::read_to_string(out.join("peer.md")).unwrap();
    for (label, ..) in shadowlab::app::bench::PEER_CONFIGURATIONS {
        let row = peer
            .lines()
            .find(|l| l.starts_with(&format!("| {label} |")))
            .unwrap_or_else(|| panic!("{label} missing from peer.md"));
        let frame = row.split('|').nth(3).unwrap_or_default().trim();
        assert!(frame.parse::<f64>().is_ok(), "{label} has no frame time: {row}");
        let whole = row.split('|').nth(4).unwrap_or_default().trim();
        assert!(whole.parse::<f64>().is_ok(), "{label} has no frame timed whole: {row}");
    }
    let _ = std::fs::remove_dir_all(out);
}

/// `--timing frame` times the frame whole, one glFinish at its end: report.json's timing_ms
/// has the frame and none of its passes (the analysis pass and the floor, outside the frame,
/// keep theirs); `--timing passes`, the default, has each pass.
#[test]
fn timing_frame_times_the_frame_whole() {
    let _lock = common::gl_lock();
    for (timing, passes) in [("frame", false), ("passes", true)] {
        let out = std::env::temp_dir().join(format!("shadowlab-timing-{timing}-{}", std::process::id()));
        let args = ["--size", "64x36", "--frames", "3", "--timing", timing, "--out", out.to_str().unwrap()];
        let (code, log) = common::run_example("pcf", &args);
        assert_eq!(code, 0, "{log}");
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
        let t = &report["timing_ms"];
        assert_eq!(t["frame"]["samples"], 3, "{timing}: {t}");
        assert_eq!(t["shadow"].is_object(), passes, "{timing}: {t}");
        assert_eq!(t["main"].is_object(), passes, "{timing}: {t}");
        assert_eq!(report["timing"], timing);
        let _ = std::fs::remove_dir_all(out);
    }
}
