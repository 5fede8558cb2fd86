//! Bad input through the example binary: one clear sentence on stderr, a non-zero exit,
//! never a panic.

mod common;

use std::path::PathBuf;

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("shadowlab-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs point_shadows with `args`; asserts failure with one "error:" sentence containing `expect`.
fn fails_with(args: &[&str], expect: &str) {
    example_fails_with("point_shadows", args, expect)
}

fn example_fails_with(example: &str, args: &[&str], expect: &str) {
    let out = std::env::temp_dir().join(format!("shadowlab-bad-out-{}", std::process::id()));
    let mut all = vec!["--out", out.to_str().unwrap()];
    // Only the flags the program takes: an unknown one would be refused for the wrong reason.
    let (_, help) = common::run_example(example, &["--help"]);
    for (flag, small) in [("--size", "64x64"), ("--shadow-size", "64")] {
        if !args.contains(&flag) && help.contains(flag) {
            all.extend([flag, small]);
        }
    }
    all.extend_from_slice(args);
    let (code, log) = common::run_example(example, &all);
    assert_ne!(code, 0, "{args:?} exited 0: {log}");
    assert!(!log.contains("panicked") && !log.contains("RUST_BACKTRACE"), "{args:?} panicked: {log}");
    let first = log.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
    assert!(first.starts_with("error:"), "{args:?}: expected one error sentence, got {log:?}");
    assert!(log.contains(expect), "{args:?}: expected '{expect}' in {log:?}");
    // One sentence: clap adds only its "For more information" hint and the list of possible values.
    let other: Vec<_> = log
        .lines()
        .skip_while(|l| l.trim().is_empty())
        .skip(1)
        .filter(|l| !l.trim().is_empty() && !l.contains("--help") && !l.trim_start().starts_with("[possible values"))
        .collect();
    assert!(other.is_empty(), "{args:?}: more than one sentence: {log:?}");
}

#[test]
fn missing_obj() {
    fails_with(&["--scene", "/nonexistent/model.obj"], "no such file");
}

#[test]
fn unparsable_obj() {
    let p = write("broken.obj", "v 0 0 0\nv 1 0 0\nf 1 2 x\nthis is not obj\n");
    fails_with(&["--scene", p.to_str().unwrap()], "is not a valid OBJ file");
}

#[test]
fn obj_without_triangles() {
    let p = write("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    fails_with(&["--scene", p.to_str().unwrap()], "has no triangles");
}

#[test]
fn obj_with_non_finite_coordinates() {
    let p = write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
    fails_with(&["--scene", p.to_str().unwrap()], "non-finite coordinate");
}

#[test]
fn obj_with_out_of_range_indices() {
    let p = write("oob.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    fails_with(&["--scene", p.to_str().unwrap()], "does not have");
}

#[test]
fn unknown_scene_name() {
    fails_with(&["--scene", "castle"], "unknown scene");
}

#[test]
fn bad_flag_values() {
    fails_with(&["--size", "0x0"], "is not a size");
    fails_with(&["--shadow-size", "5"], "--shadow-size");
    fails_with(&["--fov", "500"], "outside 1..170");
    fails_with(&["--bias-slope", "-1"], "must not be negative");
    fails_with(&["--light-dir", "0,0,0"], "zero vector");
}

#[test]
fn shadow_map_larger_than_the_driver_allows() {
    fails_with(&["--shadow-size", "65536"], "GL_MAX_CUBE_MAP_TEXTURE_SIZE");
}

#[test]
fn far_below_near() {
    fails_with(&["--near", "2", "--far", "1"], "must be larger than near");
}

#[test]
fn camera_far_below_camera_near() {
    fails_with(
        &["--camera-near", "5", "--camera-far", "1"],
        "--camera-far 1 must be larger than the camera's near plane (5)",
    );
    fails_with(&["--camera-near", "0"], "must be greater than 0");
    example_fails_with("cascaded_shadows", &["--camera-far", "-3"], "must be greater than 0");
}

#[test]
fn directional_light_for_a_point_light_technique() {
    fails_with(&["--light-dir", "0,-1,0"], "needs a point light");
}

#[test]
fn directional_bad_combinations() {
    example_fails_with("directional_shadows", &["--snap", "--axes", "tight"], "--snap needs --axes any");
    example_fails_with("directional_shadows", &["--light-pos", "0,5,0"], "needs a directional light");
    example_fails_with("directional_shadows", &["--shadow-distance", "0"], "must be greater than 0");
    example_fails_with("directional_shadows", &["--path", "spiral"], "--path");
    example_fails_with("directional_shadows", &["--scene", "/nonexistent.obj"], "no such file");
}

/// The first line of `--help` is what the example shows, not a parameter struct's doc comment.
/// PCSS is scored against the soft reference of its own light only.
#[test]
fn pcss_against_a_reference_of_another_light() {
    example_fails_with(
        "pcss",
        &["--light-angle", "2", "--reference-soft", "1", "--size", "64x36"],
        "score it against the same light",
    );
    example_fails_with("pcss", &["--light-angle", "50"], "--light-angle");
}

/// Every program, the tools included, refuses the example contract's three bad inputs (a
/// missing model, a broken one, an empty size) with an "error:" sentence and no panic.
#[test]
fn every_example_refuses_the_contracts_bad_input() {
    let broken = write("contract-broken.obj", "v 0 0 0\nv 1 0 0\nf 1 2 9\nthis is not obj\n");
    let missing = broken.with_file_name("does-not-exist.obj");
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path().file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    for name in names {
        for bad in [["--scene", missing.to_str().unwrap()], ["--scene", broken.to_str().unwrap()], ["--size", "0x0"]] {
            example_fails_with(&name, &bad, "");
        }
    }
}

#[test]
fn every_examples_help_opens_with_its_own_technique() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path().file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    for name in names {
        let (code, help) = common::run_example(&name, &["--help"]);
        assert_eq!(code, 0, "{name} --help: {help}");
        let first = help.lines().next().unwrap_or("");
        assert!(first.starts_with(&format!("{name}: ")), "{name}'s help opens with {first:?}");
        if let Some(info) = shadowlab::techniques::REGISTRY.iter().map(|e| e.info).find(|i| i.name == name) {
            assert!(first.contains(info.summary) && first.contains(info.slides[0]), "{name}: {first:?}");
        }
    }
}

/// A write that fails mid-run leaves no partial file, no temporary file and no report.json
/// (not even one from an earlier run): report.json's presence means the run finished.
#[test]
fn a_failed_write_leaves_no_partial_files_and_no_report() {
    let out = std::env::temp_dir().join(format!("shadowlab-failed-write-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(out.join("visibility.png/blocker")).unwrap();
    std::fs::write(out.join("report.json"), "{\"from\": \"an earlier run\"}").unwrap();
    let (code, log) = common::run_example(
        "point_shadows",
        &["--size", "64x64", "--shadow-size", "64", "--out", out.to_str().unwrap()],
    );
    assert_ne!(code, 0, "{log}");
    assert!(log.starts_with("error: cannot write") && log.contains("visibility.png"), "{log}");
    assert!(!log.contains("panicked"), "{log}");
    assert!(!out.join("report.json").exists(), "a report.json is left although the run did not finish");
    let names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(names.iter().all(|n| !n.contains("partial")), "temporary files left: {names:?}");
    // What was written before the failure is whole.
    image::open(out.join("point_shadows.png")).expect("point_shadows.png is a complete PNG");
}

/// A C whose exp(C·z0) overflows float32 shadowed everything and exited 0; now it is refused
/// with the fix named (the same C in log space renders).
#[test]
fn esm_c_past_the_float32_limit_is_refused_without_log_space() {
    example_fails_with("esm", &["--c", "1000"], "use --log-space");
    example_fails_with("cascaded_shadows", &["--filter", "esm", "--c", "100"], "overflows float32");
    let out = std::env::temp_dir().join(format!("shadowlab-esm-log-{}", std::process::id()));
    let (code, log) = common::run_example(
        "esm",
        &["--c", "1000", "--log-space", "--size", "64x64", "--shadow-size", "64", "--out", out.to_str().unwrap()],
    );
    assert_eq!(code, 0, "{log}");
}

/// Absurd numbers in files and flags get one sentence naming what is wrong, before any GL or
/// BVH work; they used to panic in the BVH builder, blame --eye, or exit 0 with NaN matrices.
#[test]
fn absurd_numbers_are_refused_centrally() {
    let one_point = write("one_point.obj", "v 1e30 1e30 1e30\nv 1e30 1e30 1e30\nv 1e30 1e30 1e30\nf 1 2 3\n");
    fails_with(&["--scene", one_point.to_str().unwrap()], "all of its vertices lie at one point");
    example_fails_with("esm", &["--scene", one_point.to_str().unwrap(), "--reference"], "lie at one point");
    let far_away = write("far_away.obj", "v 1e30 0 0\nv 1e30 1 0\nv 1e30 0 1\nf 1 2 3\n");
    fails_with(&["--scene", far_away.to_str().unwrap()], "float32 cannot hold its shape");
    let flat = write("no_area.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
    fails_with(&["--scene", flat.to_str().unwrap()], "none of its faces has any area");
    fails_with(&["--light-pos", "1e30,1e30,1e30"], "--light-pos 1e30,1e30,1e30 is");
    fails_with(&["--eye", "1e30,0,0"], "--eye at 1e30,0.0,0.0 is");
    // A 16384² cube (6 GiB of depth) is refused by the memory budget before the driver is
    // asked: tests/hostile.rs's item-5 rows.
    // The family's map size goes to 16384; the convolution map's 2M/4 RGBA32F targets stop at 8192.
    example_fails_with("convolution_shadows", &["--shadow-size", "16384"], "too large for convolution shadow maps");
}

/// Numbers that look odd but mean something render: a huge light direction is a direction,
/// and a camera looking straight down is a top view.
#[test]
fn huge_directions_and_top_views_render() {
    let out = std::env::temp_dir().join(format!("shadowlab-top-{}", std::process::id()));
    let run = |example: &str, args: &[&str]| {
        let mut all = vec!["--size", "64x64", "--shadow-size", "64", "--out", out.to_str().unwrap()];
        all.extend_from_slice(args);
        let (code, log) = common::run_example(example, &all);
        assert_eq!(code, 0, "{args:?}: {log}");
        serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap()
    };
    let report = run("directional_shadows", &["--light-dir", "1e30,-1e30,0"]);
    let d: Vec<f64> = report["light"]["direction"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let half = std::f64::consts::FRAC_1_SQRT_2;
    assert!((d[0] - half).abs() < 1e-3 && (d[1] + half).abs() < 1e-3, "{d:?}");
    let report = run("point_shadows", &["--eye", "0,10,0", "--target", "0,0,0"]);
    assert_eq!(report["camera"]["up"], serde_json::json!([0.0, 0.0, -1.0]));
    let img = image::open(out.join("point_shadows.png")).unwrap().to_rgba8();
    assert!(img.pixels().any(|p| p != img.get_pixel(0, 0)), "the top view is blank");
}

/// Materials and device choices that were silently ignored or rendered wrong.
#[test]
fn bad_materials_and_device_choices_are_named() {
    let dir = std::env::temp_dir().join(format!("shadowlab-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("nan.mtl"), "newmtl red\nKd nan 5 -3\n").unwrap();
    let nan_kd = write("nan_kd.obj", "mtllib nan.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    fails_with(&["--scene", nan_kd.to_str().unwrap()], "diffuse colour (Kd) that is not three finite numbers");
    // An endless material library is not read (it grew memory without bound).
    let endless = write("endless.obj", "mtllib /dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    let out = std::env::temp_dir().join(format!("shadowlab-endless-{}", std::process::id()));
    let (code, log) = common::run_example(
        "point_shadows",
        &[
            "--scene",
            endless.to_str().unwrap(),
            "--size",
            "64x64",
            "--shadow-size",
            "64",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 0, "{log}");
    assert!(log.contains("warning: material library /dev/zero is not a regular file"), "{log}");
    fails_with(&["--device", "0", "--backend", "osmesa"], "--device picks an EGL device; OSMesa has none");
    let (code, log) = common::run_command(
        std::process::Command::new(common::example("point_shadows"))
            .args(["--size", "64x64", "--shadow-size", "64", "--out", out.to_str().unwrap()])
            .env("SHADOWLAB_EGL_DEVICE", "abc"),
    );
    assert_ne!(code, 0);
    assert!(log.starts_with("error: SHADOWLAB_EGL_DEVICE='abc' is not an EGL device number"), "{log}");
}

/// A hung example is killed and fails its test instead of stalling CI.
#[test]
#[should_panic(expected = "and was killed")]
fn a_hung_example_is_killed() {
    common::run_command_within(std::process::Command::new("sleep").arg("30"), std::time::Duration::from_millis(300));
}
