//! Every registered technique renders the default scene with its entry's flags and zero GL
//! errors, and every entry's name is unique and starts with its technique's name.

mod common;

use shadowlab::reference::LightModel;
use shadowlab::techniques::{Outputs, REGISTRY};

/// How far a shadow technique's mean visibility over the receivers may be from the ground
/// truth's at 160x90. Measured: at most 0.0106 (convolution_shadows:mipmaps); one that drew
/// no shadow at all would be 0.032 off.
const MEAN_TOLERANCE: f32 = 0.016;

/// An AO technique's correlation with ray-traced AO at 160x90. Measured: lowest 0.648
/// (both ssao variants; crytek's MAE of 0.033 is barely below the 0.0345 of drawing no AO);
/// no AO at all correlates 0.
const MIN_AO_CORRELATION: f64 = 0.5;

#[test]
fn every_technique_renders_the_default_scene_without_gl_errors() {
    let _lock = common::gl_lock();
    assert!(!REGISTRY.is_empty());
    for entry in REGISTRY {
        let r = common::render_entry(entry.name, common::default_scene(), None, (160, 90), &[]);
        assert_eq!(r.technique.info().name, entry.info.name);
        let lit = r.main_pass.lit();
        assert!(lit.pixels().any(|p| p != lit.get_pixel(0, 0)), "{}: blank image", entry.name);
        // Not blank is not enough: some receivers lit and some shadowed, and on average as lit
        // as the ground truth says; an AO technique must follow ray-traced AO's pattern.
        let truth = r.reference(LightModel::Hard).unwrap();
        if let Some(ao) = &truth.ao {
            eprintln!("{:<36} AO correlation {:.3}, MAE {:.4}", entry.name, ao.correlation, ao.mae);
            assert!(
                ao.correlation > MIN_AO_CORRELATION,
                "{}: AO correlation {} with ray-traced AO",
                entry.name,
                ao.correlation
            );
        } else {
            let vis = r.main_pass.visibility();
            let on =
                |v: &[f32]| -> Vec<f32> { v.iter().zip(&truth.mask).filter(|(_, m)| **m).map(|(v, _)| *v).collect() };
            let (mine, theirs) = (on(&vis), on(&truth.reference));
            let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
            let (lit_px, dark_px) =
                (mine.iter().filter(|v| **v > 0.9).count(), mine.iter().filter(|v| **v < 0.6).count());
            eprintln!(
                "{:<36} mean visibility {:.4}, reference {:.4}; {lit_px} lit, {dark_px} dark of {}",
                entry.name,
                mean(&mine),
                mean(&theirs),
                mine.len()
            );
            assert!(
                lit_px > mine.len() / 4 && dark_px > mine.len() / 100,
                "{}: {lit_px} lit, {dark_px} dark of {} receivers",
                entry.name,
                mine.len()
            );
            assert!(
                (mean(&mine) - mean(&theirs)).abs() < MEAN_TOLERANCE,
                "{}: mean visibility {} against the reference's {}",
                entry.name,
                mean(&mine),
                mean(&theirs)
            );
        }
        let errors = r.gpu.errors();
        assert!(errors.is_empty(), "{}: GL errors {errors:#?}", entry.name);
    }
}

#[test]
fn entry_names_are_unique_and_name_their_technique() {
    for (i, e) in REGISTRY.iter().enumerate() {
        assert!(e.name == e.info.name || e.name.starts_with(&format!("{}:", e.info.name)), "{}", e.name);
        assert!(REGISTRY[i + 1..].iter().all(|o| o.name != e.name), "{} twice", e.name);
    }
}

/// `--mipmaps` is right on the first frame: the map's levels exist before the first blur reads
/// it (an incomplete mip chain read as zeros and shadowed everything: mean visibility 0.486
/// against 0.984 on frame 1 before the fix), so frame 1 equals frame 2.
#[test]
fn mipmapped_maps_are_right_on_the_first_frame() {
    let _lock = common::gl_lock();
    let entries: Vec<_> = REGISTRY.iter().filter(|e| e.args.contains(&"--mipmaps")).collect();
    assert!(entries.len() >= 3, "esm, vsm and convolution_shadows each have a :mipmaps entry");
    for entry in entries {
        let mut r = common::render_entry(entry.name, common::default_scene(), None, (320, 180), &[]);
        let first = r.main_pass.visibility();
        r.render_frame();
        let second = r.main_pass.visibility();
        let worst = first.iter().zip(&second).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        let mean = first.iter().sum::<f32>() / first.len() as f32;
        assert!(worst < 1e-5, "{}: frame 1 differs from frame 2 by up to {worst} (mean visibility {mean})", entry.name);
        common::assert_no_gl_errors(&r.gpu);
    }
}

/// The fields DESIGN.md's example contract asks of every report.json.
const CONTRACT_FIELDS: [&str; 14] = [
    "example",
    "technique",
    "slides",
    "backend",
    "gl.renderer",
    "gl.version",
    "size",
    "scene.name",
    "scene.triangles",
    "scene.bbox",
    "camera",
    "params",
    "outputs",
    "timing_ms.frame",
];

/// The example contract, checked on one finished run in `out`: NAME.png and visibility.png at
/// the asked size, the lit image not one colour, report.json with the contract's fields and
/// naming this example, and every file it lists in `outputs` present.
fn keeps_the_example_contract(name: &str, out: &std::path::Path, size: (u32, u32)) {
    for png in [format!("{name}.png"), "visibility.png".to_string()] {
        let image = image::open(out.join(&png)).unwrap_or_else(|e| panic!("{name}: {png}: {e}")).to_rgba8();
        assert_eq!(image.dimensions(), size, "{name}: {png} is not at the asked size");
        if png.starts_with(name) {
            let first = image.get_pixel(0, 0);
            assert!(image.pixels().any(|p| p != first), "{name}: {png} is a single colour");
        }
    }
    let text = std::fs::read_to_string(out.join("report.json")).unwrap_or_else(|e| panic!("{name}: report.json: {e}"));
    let report: serde_json::Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{name}: report.json: {e}"));
    for field in CONTRACT_FIELDS {
        let value = field.split('.').try_fold(&report, |v, key| v.get(key));
        assert!(value.is_some_and(|v| !v.is_null()), "{name}: report.json lacks {field}");
    }
    assert_eq!(report["example"], name, "{name}: report.json names another example");
    for file in report["outputs"].as_array().unwrap_or_else(|| panic!("{name}: outputs is not a list")) {
        let file = file.as_str().unwrap_or_else(|| panic!("{name}: an output is not a file name"));
        assert!(out.join(file).exists(), "{name}: report.json lists {file} but it is not there");
    }
}

/// EGL and OSMesa (the same llvmpipe behind two context APIs) render every example alike,
/// not only point_shadows: FLIP mean and p99 of the lit images at 160x90 (measured: 0 and 0
/// for all ten, identical pictures). Each run also keeps the example contract; without OSMesa
/// only the EGL runs and their contract are checked.
#[test]
fn every_example_agrees_on_egl_and_osmesa() {
    let backends: &[&str] = if common::osmesa_available() {
        &["egl", "osmesa"]
    } else {
        common::skipped("libOSMesa.so.8 is not installed (apt-get install libosmesa6): EGL alone");
        &["egl"]
    };
    let _lock = common::gl_lock();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path().file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    names.retain(|n| n != "compare" && n != "bench");
    names.sort();
    let out = std::env::temp_dir().join(format!("shadowlab-backends-all-{}", std::process::id()));
    for name in names {
        let (_, help) = common::run_example(&name, &["--help"]);
        let mut images = Vec::new();
        for backend in backends {
            let o = out.join(&name).join(backend);
            let mut args = vec!["--backend", backend, "--size", "160x90", "--out", o.to_str().unwrap()];
            if help.contains("--shadow-size") {
                args.extend(["--shadow-size", "256"]);
            }
            let (code, log) = common::run_example(&name, &args);
            assert_eq!(code, 0, "{name} on {backend}: {log}");
            keeps_the_example_contract(&name, &o, (160, 90));
            images.push(image::open(o.join(format!("{name}.png"))).unwrap().to_rgba8());
        }
        let [egl, osmesa] = &images[..] else { continue };
        let (mean, p99, _) = common::flip(egl, osmesa);
        eprintln!("{name:<20} EGL vs OSMesa: FLIP mean {mean:.5}, p99 {p99:.4}");
        assert!(mean < 1e-3 && p99 < 1e-2, "{name}: EGL and OSMesa differ (FLIP mean {mean}, p99 {p99})");
    }
    let _ = std::fs::remove_dir_all(out);
}

/// Flags no other test ran: each must change the picture, or it did nothing. (entry, flags
/// for the baseline, flags that must make a difference, pixels that must change: half the
/// count measured at 160x90, given beside each).
#[test]
fn flags_that_must_change_the_picture() {
    let _lock = common::gl_lock();
    let cases: &[(&str, &[&str], &[&str], usize)] = &[
        // A9/A10: depth-aware blur against the box blur of the noise tile.
        ("ssao:hemisphere", &["--blur", "box"], &["--blur", "bilateral"], 900), // 1,978
        // A9: per-pixel rotation by a hash instead of the noise texture.
        ("ssao:hemisphere", &["--rotation", "texture"], &["--rotation", "hash"], 2400), // 4,932
        // A2: baked AO does not follow a moved object.
        ("ao_bake", &["--samples", "16"], &["--samples", "16", "--move", "sphere"], 25), // 58: the sphere is small here
        // F7: the blur changes the map.
        ("esm", &["--blur", "0"], &["--blur", "2"], 70), // 145
        // C2: without the attenuation the series rings.
        ("convolution_shadows", &[], &["--attenuation", "0"], 65), // 136
        // L6: cascades read with ESM instead of 2x2 PCF.
        ("cascaded_shadows", &["--filter", "pcf"], &["--filter", "esm"], 100), // 216
    ];
    for &(name, base, flags, min_changed) in cases {
        let _entry = shadowlab::techniques::entry(name).unwrap();
        let render = |extra: &[&str]| {
            common::render_entry(name, common::default_scene(), None, (160, 90), extra).main_pass.visibility()
        };
        let (a, b) = (render(base), render(flags));
        let changed = a.iter().zip(&b).filter(|(x, y)| (*x - *y).abs() > 1.0 / 255.0).count();
        eprintln!("{name}: {flags:?} changes {changed} of {} pixels", a.len());
        assert!(changed >= min_changed, "{name}: {flags:?} changed only {changed} pixels");
    }
}

/// The timed frame renders what an application renders: every entry's lean main pass writes
/// the lit colour alone, and the very image the analysis pass (which also writes the shadow
/// factor, normals and measures) draws over the same state.
#[test]
fn the_lean_main_pass_writes_the_lit_image_alone_and_the_same_one() {
    let _lock = common::gl_lock();
    for entry in REGISTRY {
        let r = common::render_entry(entry.name, common::default_scene(), None, (160, 90), &[]);
        let frame = r.frame();
        let analysis = r.main_pass.lit();
        r.main_pass.draw(&frame, r.technique.as_ref(), Outputs::Lean);
        let lean = r.main_pass.lit();
        let differ = lean.pixels().zip(analysis.pixels()).filter(|(a, b)| a != b).count();
        assert_eq!(differ, 0, "{}: the lean pass's lit image differs from the analysis pass's", entry.name);
        for name in ["outVisibility", "outNormal", "outAux"] {
            let lean_program = r.technique.bind_main(&frame, Outputs::Lean);
            assert_eq!(lean_program.output_location(name), None, "{}: the lean build writes {name}", entry.name);
            let analysis_program = r.technique.bind_main(&frame, Outputs::Analysis);
            assert!(
                analysis_program.output_location(name).is_some(),
                "{}: the analysis build lacks {name}",
                entry.name
            );
        }
        assert_eq!(r.technique.bind_main(&frame, Outputs::Lean).output_location("outColor"), Some(0));
        common::assert_no_gl_errors(&r.gpu);
    }
}
