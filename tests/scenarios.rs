//! `compare --scenario` (issue 18): every scenario shows a difference where it looks — the
//! spread of region MAE between its best and worst tile exceeds the scenario's stated margin
//! (measured at 640x360, recorded beside it) — its crop lies inside the image and holds
//! receivers, there are no GL errors, and the binary writes every scenario on both backends.

mod common;

use std::rc::Rc;

use shadowlab::app::scenarios::SCENARIOS;

#[test]
fn every_scenario_shows_a_difference_in_its_region() {
    let _lock = common::gl_lock();
    let gpu = Rc::new(common::egl());
    let (w, h) = (640, 360);
    let mut failures = Vec::new();
    for s in SCENARIOS {
        let r = s.run(&gpu, (w, h), 1, 2, shadowlab::report::INSET_ZOOM).unwrap_or_else(|e| panic!("{}: {e}", s.name));
        let [x, y, cw, ch] = r.crop;
        assert!(x + cw <= w && y + ch <= h && cw >= 8 && ch >= 8, "{}: crop {:?} outside {w}x{h}", s.name, r.crop);
        assert!(r.region_pixels > 500, "{}: only {} receivers in the region", s.name, r.region_pixels);
        let maes: Vec<f64> = r.rows.iter().map(|row| row.region_mae).collect();
        let spread =
            maes.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - maes.iter().cloned().fold(f64::INFINITY, f64::min);
        eprintln!(
            "{:<9} region {:>6} px, MAE {:?}, spread {spread:.4} (margin {})",
            s.name, r.region_pixels, maes, s.margin
        );
        if spread <= s.margin {
            failures
                .push(format!("{}: the tiles differ by {spread:.4} on the region, not more than {}", s.name, s.margin));
        }
        for row in &r.rows {
            assert_eq!(row.gl_errors, 0, "{} / {}: GL errors", s.name, row.label);
        }
        // What the scenario's sentence claims follows from its table.
        for (sentence, holds) in s.checked(&r.rows) {
            if !holds {
                failures.push(format!("{}: its sentence claims {sentence}", s.name));
            }
        }
        assert!(!s.expects.is_empty(), "{}: a sentence that claims nothing checkable", s.name);
        // The inset is magnified 4x or more, inside the view.
        let zoom = shadowlab::report::inset_zoom(r.inset, (w, h));
        assert!(zoom >= 4, "{}: the inset {:?} is magnified only {zoom}x", s.name, r.inset);
        assert_eq!(r.grid.width(), 2 * 2 * w, "{}: two tiles of full view + crop per row", s.name);
    }
    assert!(failures.is_empty(), "{failures:#?}");
    common::assert_no_gl_errors(&gpu);
}

#[test]
fn compare_writes_every_scenario_on_both_backends() {
    for backend in ["egl", "osmesa"] {
        if backend == "osmesa" && !common::osmesa_available() {
            continue;
        }
        let out = std::env::temp_dir().join(format!("shadowlab-scenarios-{backend}-{}", std::process::id()));
        let (code, log) = common::run_example(
            "compare",
            &["--scenario", "all", "--size", "160x90", "--backend", backend, "--out", out.to_str().unwrap()],
        );
        assert_eq!(code, 0, "{backend}: {log}");
        for s in SCENARIOS {
            let report: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(out.join(s.name).join("report.json")).unwrap()).unwrap();
            for t in report["techniques"].as_array().unwrap() {
                assert_eq!(t["gl_errors"], 0, "{backend} {} / {}: GL errors", s.name, t["label"]);
            }
            assert!(out.join(s.name).join("grid.png").exists());
        }
        let _ = std::fs::remove_dir_all(out);
    }
    let (code, log) = common::run_example("compare", &["--scenario", "castle", "--size", "64x36"]);
    assert_ne!(code, 0);
    assert!(log.contains("unknown scenario 'castle'"), "{log}");
}

/// A tile's label that prints a setting ("glPolygonOffset 2, 4", "pcf 5x5") prints the value
/// that variant runs with: every figure of a label is a number of one of its flags' values
/// (its entry's own, the scenario's extra flags, and the defaults), so a default that moves
/// leaves no label behind (issue 41; the lecture page's check leaves these labels to this test).
#[test]
fn every_label_prints_the_settings_its_variant_runs_with() {
    use shadowlab::app::lecture::figures;
    let mut wrong = Vec::new();
    for s in SCENARIOS {
        for (label, name, extra) in s.techniques {
            let entry = shadowlab::techniques::entry(name).unwrap_or_else(|| panic!("no entry {name}"));
            let settings = entry.settings(extra).unwrap();
            let values: Vec<String> = settings.iter().flat_map(|v| figures(v)).collect();
            for figure in figures(label) {
                if !values.contains(&figure) {
                    let run = [*name].iter().chain(extra.iter()).copied().collect::<Vec<_>>().join(" ");
                    wrong.push(format!("{}: \"{label}\" prints {figure}, which {run} does not set", s.name));
                }
            }
        }
    }
    assert!(wrong.is_empty(), "{wrong:#?}");
}
