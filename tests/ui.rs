//! The egui panel headless (`--ui`): drawn, with fonts, and the panel's code path (its
//! widgets' values turned back into flags) changes the render and the report.

mod common;

use clap::{Args, FromArgMatches};
use shadowlab::app::ui::ParamPanel;
use shadowlab::techniques::directional_shadows::{DirectionalShadowParams, DirectionalShadows};

fn run(extra: &[&str], tag: &str) -> image::RgbaImage {
    let out = std::env::temp_dir().join(format!("shadowlab-ui-{tag}-{}", std::process::id()));
    let mut args = vec!["--size", "640x360", "--shadow-size", "512", "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let (code, log) = common::run_example("directional_shadows", &args);
    assert_eq!(code, 0, "{log}");
    let img = image::open(out.join("directional_shadows.png")).unwrap().to_rgba8();
    let _ = std::fs::remove_dir_all(out);
    img
}

#[test]
fn the_panel_is_painted_with_fonts() {
    let _lock = common::gl_lock();
    let (plain, with_ui) = (run(&[], "plain"), run(&["--ui"], "ui"));
    assert_eq!(with_ui.dimensions(), plain.dimensions());
    // The panel's dark fill over the left 250 px, where the plain render has sky and ground.
    let fill = with_ui.get_pixel(200, 340).0;
    assert!(fill[0] < 40 && fill[0] == fill[1] && fill[1] == fill[2], "no panel fill at (200, 340): {fill:?}");
    assert_ne!(plain.get_pixel(200, 340).0, fill);
    // The scene to the right of the panel is untouched.
    assert_eq!(plain.get_pixel(500, 200), with_ui.get_pixel(500, 200));
    // The title and parameter widgets (above the timings, which change from run to run):
    // text drawn with real glyphs, compared with the golden.
    let head = image::imageops::crop_imm(&with_ui, 0, 0, 250, 225).to_image();
    let light = head.pixels().filter(|p| p.0[0] > 120).count();
    assert!(light > 300, "too little text in the panel ({light} bright pixels)");
    common::check_golden("ui_panel", &head, 0.02, 0.3);
}

/// The panel's path: its fields from the parameter struct, a value changed as a widget would,
/// the flags it gives back parsed by the technique: the image and the report change.
#[test]
fn changing_a_parameter_through_the_panel_changes_the_render_and_the_report() {
    let _lock = common::gl_lock();
    let cmd = DirectionalShadowParams::augment_args(clap::Command::new("directional_shadows").no_binary_name(true));
    let defaults = cmd.clone().try_get_matches_from(Vec::<String>::new()).unwrap();
    let mut panel = ParamPanel::from_command("directional_shadows", &cmd, &defaults);
    let render = |panel: &ParamPanel| {
        let params =
            DirectionalShadowParams::from_arg_matches(&cmd.clone().try_get_matches_from(panel.args()).unwrap())
                .unwrap();
        let r = common::render::<DirectionalShadows>((320, 180), params);
        (r.main_pass.lit(), r.technique.report()["params"].clone())
    };
    let (before, report_before) = render(&panel);
    panel.fields.iter_mut().find(|f| f.long == "shadow-size").unwrap().value = "64".into();
    let (after, report_after) = render(&panel);
    assert_eq!(report_before["shadow_size"], 1024);
    assert_eq!(report_after["shadow_size"], 64);
    let differing = before.pixels().zip(after.pixels()).filter(|(a, b)| a != b).count();
    assert!(differing > 100, "a 64² map should change the shadows: {differing} pixels differ");
}
