//! psm (L1–L4) on real GL: in the good view of the large scene PSM and LiSPSM give each
//! texel fewer screen pixels than the uniform map; zero GL errors; the golden image.

mod common;

use shadowlab::app::Renderer;
use shadowlab::scene::{Light, LoadOptions, Scene};
use shadowlab::techniques::psm::{Psm, PsmParams, Variant};
use shadowlab::techniques::{default_params, Technique, TechniqueBuild};

fn render(scene: &str, size: (u32, u32), variant: Variant, shadow_size: u32) -> Renderer {
    let gpu = common::egl();
    let scene = Scene::load(scene, LoadOptions::default()).unwrap();
    let light: Light = Psm::default_light(&scene);
    let p = PsmParams { variant, shadow_size, ..default_params() };
    let mut r = Renderer::new(gpu, scene, size, |gpu, scene| Ok(Box::new(Psm::new(gpu, scene, light, p)?) as Box<dyn Technique>)).unwrap();
    r.render_frame();
    common::assert_no_gl_errors(&r.gpu);
    r
}

/// L3: on the large scene, with the light from the side of the view (its default light),
/// both warps beat the uniform map's effective resolution.
#[test]
fn warps_beat_the_uniform_map_in_the_good_view() {
    let _lock = common::gl_lock();
    let median = |v| render("large", (640, 360), v, 1024).main_pass.texel_density().unwrap();
    let (uniform, psm, lispsm) = (median(Variant::Uniform), median(Variant::Psm), median(Variant::Lispsm));
    eprintln!("px per texel (median / p95): uniform {:.1} / {:.0}, psm {:.2} / {:.1}, lispsm {:.2} / {:.1}", uniform.0, uniform.1, psm.0, psm.1, lispsm.0, lispsm.1);
    assert!(psm.0 < uniform.0 && psm.1 < uniform.1);
    assert!(lispsm.0 < uniform.0 && lispsm.1 < uniform.1);
}

#[test]
fn golden_image() {
    let _lock = common::gl_lock();
    let r = render("default", (320, 180), Variant::Lispsm, 1024);
    common::check_golden("psm", &r.main_pass.lit(), 0.01, 0.25);
}
