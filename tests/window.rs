//! The viewer in a real window: under Xvfb (`.ci/run` runs this with SHADOWLAB_WINDOW_TEST=1
//! inside xvfb-run), open the viewer of one example, render a few frames, close, exit 0 with
//! zero GL errors (the viewer exits non-zero on any), and the window shows scene and panel.
//! Without a display server the test says so and passes: `cargo test` needs no X server.

mod common;

#[test]
fn the_viewer_opens_renders_and_closes() {
    if std::env::var("SHADOWLAB_WINDOW_TEST").map(|v| v != "1").unwrap_or(true) {
        common::skipped("set SHADOWLAB_WINDOW_TEST=1 and run under xvfb-run (.ci/run does)");
        return;
    }
    let out = std::env::temp_dir().join(format!("shadowlab-window-{}", std::process::id()));
    let (code, log) = common::run_example(
        "point_shadows",
        &["--window", "--frames", "5", "--size", "640x360", "--shadow-size", "256", "--out", out.to_str().unwrap()],
    );
    assert_eq!(code, 0, "{log}");
    assert!(log.contains("viewer: 5 frames"), "{log}");
    let shot = image::open(out.join("point_shadows_window.png")).unwrap().to_rgba8();
    assert_eq!(shot.dimensions(), (640, 360));
    // The panel's fill down its right margin (left of the separator), the scene on the right.
    let fill = (0..360).filter(|&y| shot.get_pixel(246, y).0[..3] == [27, 27, 27]).count();
    assert!(fill > 300, "no panel: its fill in {fill} of 360 pixels of its right margin");
    let scene = shot.get_pixel(450, 40).0;
    assert!(scene[2] > 150, "no scene (sky) at the top right: {scene:?}");
    let _ = std::fs::remove_dir_all(out);
}

/// `compare --window`: two entries side by side, the divider drawn between them.
#[test]
fn the_compare_split_view_opens_and_closes() {
    if std::env::var("SHADOWLAB_WINDOW_TEST").map(|v| v != "1").unwrap_or(true) {
        common::skipped("set SHADOWLAB_WINDOW_TEST=1 and run under xvfb-run (.ci/run does)");
        return;
    }
    let out = std::env::temp_dir().join(format!("shadowlab-split-{}", std::process::id()));
    let (code, log) = common::run_example(
        "compare",
        &[
            "--window",
            "--frames",
            "4",
            "--size",
            "640x360",
            "--techniques",
            "directional_shadows:scene,pcf:hardware",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 0, "{log}");
    let shot = image::open(out.join("compare_window.png")).unwrap().to_rgba8();
    // The divider: a white column in the middle, below the top panel.
    let mid = shot.get_pixel(320, 300).0;
    assert_eq!(&mid[..3], &[255, 255, 255], "no divider at the middle: {mid:?}");
    let _ = std::fs::remove_dir_all(out);
}
