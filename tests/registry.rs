//! Every registered technique renders the default scene with its entry's flags and zero GL
//! errors, and every entry's name is unique and starts with its technique's name.

mod common;

use shadowlab::app::Renderer;
use shadowlab::scene::{LoadOptions, Scene};
use shadowlab::techniques::REGISTRY;

#[test]
fn every_technique_renders_the_default_scene_without_gl_errors() {
    let _lock = common::gl_lock();
    assert!(!REGISTRY.is_empty());
    for entry in REGISTRY {
        let gpu = common::egl();
        let scene = Scene::load("default", LoadOptions::default()).unwrap();
        let mut r = Renderer::new(gpu, scene, (160, 90), |gpu, scene| entry.build(gpu, scene, None, &[])).unwrap_or_else(|e| panic!("{}: {e}", entry.name));
        r.render_frame();
        assert_eq!(r.technique.info().name, entry.info.name);
        let lit = r.main_pass.lit();
        assert!(lit.pixels().any(|p| p != lit.get_pixel(0, 0)), "{}: blank image", entry.name);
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
        let gpu = common::egl();
        let scene = Scene::load("default", LoadOptions::default()).unwrap();
        let mut r = Renderer::new(gpu, scene, (320, 180), |gpu, scene| entry.build(gpu, scene, None, &[])).unwrap();
        r.render_frame();
        let first = r.main_pass.visibility();
        r.render_frame();
        let second = r.main_pass.visibility();
        let worst = first.iter().zip(&second).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        let mean = first.iter().sum::<f32>() / first.len() as f32;
        assert!(worst < 1e-5, "{}: frame 1 differs from frame 2 by up to {worst} (mean visibility {mean})", entry.name);
        common::assert_no_gl_errors(&r.gpu);
    }
}
