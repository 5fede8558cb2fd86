//! Every registered technique renders the default scene with its default parameters and
//! zero GL errors.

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
        let mut r = Renderer::new(gpu, scene, (160, 90), entry.build_default).unwrap_or_else(|e| panic!("{}: {e}", entry.info.name));
        r.render_frame();
        assert_eq!(r.technique.info().name, entry.info.name);
        let lit = r.main_pass.lit();
        assert!(lit.pixels().any(|p| p != lit.get_pixel(0, 0)), "{}: blank image", entry.info.name);
        let errors = r.gpu.errors();
        assert!(errors.is_empty(), "{}: GL errors {errors:#?}", entry.info.name);
    }
}
