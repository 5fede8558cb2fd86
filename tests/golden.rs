//! The golden frames: one per registry entry, declared in one table with its size, flags and
//! bounds. Each frame's float shadow factor is compared per pixel with a lossless golden
//! buffer, its lit image by FLIP as a coarse check; and every entry's golden must fail
//! against every other entry's, or the goldens could not tell them apart.

mod common;

use common::GoldenBounds;
use shadowlab::techniques::REGISTRY;

/// One golden frame: a registry entry, on the default stage at `size`, with `flags` after
/// the entry's own.
struct Golden {
    entry: &'static str,
    size: (u32, u32),
    flags: &'static [&'static str],
    bounds: GoldenBounds,
}

/// The shadow factor of a frame is the same from run to run and on EGL and OSMesa (measured:
/// 0 pixels differ at all, every entry); 16 of a 320x180 frame's pixels (0.03%) may move by
/// more than 1/255 before the test fails, for a driver or compiler that rounds differently.
/// The closest two entries that should differ are 57 pixels apart (directional_shadows'
/// scene and visible fits). The lit image's FLIP bounds are the coarse check the goldens
/// had before.
const BOUNDS: GoldenBounds = GoldenBounds { lit_mean: 0.01, lit_p99: 0.25, tolerance: 1.0 / 255.0, outliers: 16 };

const SIZE: (u32, u32) = (320, 180);
/// A shadow map no larger than the frame needs, so the table renders quickly.
const SMALL_MAP: &[&str] = &["--shadow-size", "512"];

macro_rules! golden {
    ($entry:literal) => {
        Golden { entry: $entry, size: SIZE, flags: SMALL_MAP, bounds: BOUNDS }
    };
    ($entry:literal, $flags:expr) => {
        Golden { entry: $entry, size: SIZE, flags: $flags, bounds: BOUNDS }
    };
}

const GOLDENS: &[Golden] = &[
    golden!("point_shadows", &["--shadow-size", "256"]),
    golden!("directional_shadows:scene"),
    golden!("directional_shadows:visible"),
    golden!("directional_shadows:visible+tight"),
    golden!("directional_shadows:snap"),
    golden!("bias:constant"),
    golden!("bias:slope"),
    golden!("bias:normal-offset"),
    golden!("bias:receiver-plane"),
    golden!("bias:adaptive"),
    golden!("pcf:nearest"),
    golden!("pcf:linear-depth"),
    golden!("pcf:hardware"),
    golden!("pcf:grid"),
    golden!("esm"),
    golden!("esm:log-space"),
    golden!("esm:mipmaps"),
    golden!("vsm"),
    golden!("vsm:bleed-reduction"),
    golden!("vsm:mipmaps"),
    golden!("evsm"),
    golden!("evsm:2"),
    golden!("msm"),
    golden!("msm:quantize"),
    golden!("pcss"),
    golden!("pcss:point", &["--shadow-size", "256"]),
    golden!("convolution_shadows"),
    golden!("convolution_shadows:m8"),
    golden!("convolution_shadows:mipmaps"),
    golden!("psm:uniform"),
    golden!("psm:psm"),
    golden!("psm:lispsm"),
    golden!("cascaded_shadows"),
    golden!("cascaded_shadows:tight"),
    golden!("cascaded_shadows:vsm"),
    golden!("cascaded_shadows:sdsm"),
    golden!("ao_bake", &["--samples", "16"]),
    golden!("ssao:hemisphere", &[]),
    golden!("ssao:crytek", &[]),
    golden!("gtao", &[]),
];

/// The golden's file stem: the entry's name with `:` and `+` as `_`.
fn file_name(entry: &str) -> String {
    entry.replace([':', '+'], "_")
}

#[test]
fn every_registry_entry_has_one_golden() {
    for e in REGISTRY {
        assert_eq!(GOLDENS.iter().filter(|g| g.entry == e.name).count(), 1, "{}: add it to GOLDENS", e.name);
    }
    assert_eq!(GOLDENS.len(), REGISTRY.len(), "a golden names an entry the registry lacks");
}

#[test]
fn every_entry_matches_its_golden() {
    let _lock = common::gl_lock();
    for g in GOLDENS {
        let r = common::render_entry(g.entry, common::default_scene(), None, g.size, g.flags);
        common::check_golden_frame(&file_name(g.entry), &r, g.bounds);
    }
}

/// Every entry's golden shadow factor (values, width, height), read once.
fn golden_buffers() -> Vec<(Vec<f32>, u32, u32)> {
    GOLDENS
        .iter()
        .map(|g| {
            common::golden_visibility(&file_name(g.entry)).unwrap_or_else(|| panic!("{}: no golden buffer", g.entry))
        })
        .collect()
}

/// Pixels of a golden buffer that another would leave as outliers under `tolerance`.
fn outliers_between(a: &(Vec<f32>, u32, u32), b: &(Vec<f32>, u32, u32), tolerance: f32) -> usize {
    if (a.1, a.2) != (b.1, b.2) {
        return usize::MAX;
    }
    common::outliers(&a.0, &b.0, tolerance).0
}

/// Entries that draw the same picture by design. F3: PCF's `nearest` filter is the single
/// unfiltered compare of plain shadow mapping, with D7's visible+tight fit, which is
/// directional_shadows:visible+tight. B6: bias:slope is the same map with the same
/// glPolygonOffset, its one nearest texel compared in the shader instead of by a shadow
/// sampler.
const THE_SAME_BY_DESIGN: &[(&str, &str)] = &[
    ("pcf:nearest", "directional_shadows:visible+tight"),
    ("bias:slope", "directional_shadows:visible+tight"),
    ("bias:slope", "pcf:nearest"),
];

/// The goldens tell entries apart: each entry's golden, offered as another entry's frame,
/// fails that entry's test (the lit PNGs with FLIP alone did not: esm and vsm passed each
/// other's test in both directions). The pairs that are the same by design are identical.
#[test]
fn every_golden_fails_against_every_other_entrys() {
    let buffers = golden_buffers();
    let mut closest = (usize::MAX, "", "");
    for (a, va) in GOLDENS.iter().zip(&buffers) {
        for (b, vb) in GOLDENS.iter().zip(&buffers).filter(|(b, _)| b.entry != a.entry) {
            let n = outliers_between(va, vb, a.bounds.tolerance);
            if THE_SAME_BY_DESIGN.iter().any(|&(x, y)| (x, y) == (a.entry, b.entry) || (y, x) == (a.entry, b.entry)) {
                assert_eq!(n, 0, "{} and {} should draw the same picture", a.entry, b.entry);
                continue;
            }
            assert!(n > a.bounds.outliers, "{}'s golden passes {}'s test: only {n} pixels differ", b.entry, a.entry);
            if n < closest.0 {
                closest = (n, a.entry, b.entry);
            }
        }
    }
    eprintln!("closest pair: {} and {}, {} pixels apart", closest.1, closest.2, closest.0);
}

/// No technique leaks into the next: on one context, every entry rendered after the others
/// (in registry order, as `compare` runs them, then in reverse) gives exactly the shadow
/// factor and lit image it gives on a fresh context. A render state, texture binding or
/// sampler unit left behind by one pass would show here (measured: with
/// `RenderState::apply` leaving the last polygon offset on, the shadow passes without an
/// offset inherit one — esm, vsm, convolution_shadows (27060 pixels), cascaded_shadows:vsm
/// and :sdsm, ao_bake — and the test fails).
///
/// A context is current from when it is made until the next is made (`Gpu` never switches),
/// so the shared sequence runs first, alone, and each fresh frame is read before the next
/// context exists.
#[test]
fn an_entry_renders_the_same_after_the_others_on_one_context() {
    let _lock = common::gl_lock();
    let order: Vec<&Golden> = GOLDENS.iter().chain(GOLDENS.iter().rev()).collect();
    let read = |r: &shadowlab::app::renderer::Renderer| (r.main_pass.visibility(), r.main_pass.lit());
    let after_the_others: Vec<_> = {
        let shared = std::rc::Rc::new(common::egl());
        let frames = order
            .iter()
            .map(|g| {
                let entry = shadowlab::techniques::entry(g.entry).unwrap();
                let extra: Vec<String> = g.flags.iter().map(|s| s.to_string()).collect();
                let mut r = shadowlab::app::renderer::Renderer::new(
                    shared.clone(),
                    common::default_scene(),
                    g.size,
                    |gpu, scene| entry.build(gpu, scene, None, &extra),
                )
                .unwrap_or_else(|e| panic!("{}: {e}", g.entry));
                r.render_frame();
                read(&r)
            })
            .collect();
        common::assert_no_gl_errors(&shared);
        frames
    };
    let mut differing = Vec::new();
    for (g, (vis, lit)) in order.iter().zip(&after_the_others) {
        let (fresh_vis, fresh_lit) =
            read(&common::render_entry(g.entry, common::default_scene(), None, g.size, g.flags));
        let moved = fresh_vis.iter().zip(vis).filter(|(x, y)| x.to_bits() != y.to_bits()).count();
        let lit = fresh_lit.pixels().zip(lit.pixels()).filter(|(x, y)| x != y).count();
        if moved + lit > 0 {
            differing.push(format!("{}: {moved} shadow-factor and {lit} lit pixels", g.entry));
        }
    }
    assert!(differing.is_empty(), "rendered after the others, these differ from a fresh context: {differing:#?}");
}

/// Every lit image leaves the main pass through one display gamma (common/lighting.glsl), a
/// polynomial in x^(1/4) standing in for pow(x, 1/2.2): over 4096 inputs spanning [0, 1], on
/// real GL, it stays within a tenth of an 8-bit step of x^(1/2.2) (measured: 0.050; the
/// polynomial in √x it replaced, 0.436, fails), so no lit pixel moves by more than one step and
/// few move at all, and black and white (whole steps) stay exact.
#[test]
fn the_display_gamma_is_x_to_the_one_over_2_2_within_a_tenth_of_a_step() {
    use shadowlab::gl::{read_rgba_f32, Framebuffer, FullscreenTriangle, RenderState, Texture};
    let _lock = common::gl_lock();
    let gpu = common::egl();
    let gl = &gpu.gl;
    const WIDTH: i32 = 4096;
    let program = shadowlab::shader::program(gl, "common/fullscreen.vert", "test/display_gamma.frag", &[]).unwrap();
    let out = Texture::new_2d(gl, glow::RGBA32F, WIDTH, 1);
    let fb = Framebuffer::builder(gl, WIDTH, 1).color(&out).build().unwrap();
    fb.begin(RenderState::FULLSCREEN);
    program.bind();
    program.set_f32("uWidth", WIDTH as f32);
    FullscreenTriangle::new(gl).draw();
    let got = read_rgba_f32(gl, &fb, 0);
    let steps = |i: usize| {
        let x = i as f64 / (WIDTH - 1) as f64;
        (got[i * 4] as f64 - x.powf(1.0 / 2.2)).abs() * 255.0
    };
    let worst = (0..WIDTH as usize).map(steps).fold(0.0, f64::max);
    eprintln!("display gamma against x^(1/2.2): largest difference {worst:.3} of an 8-bit step");
    assert!(worst < 0.1, "the display gamma is {worst:.3} of an 8-bit step from x^(1/2.2)");
    common::assert_no_gl_errors(&gpu);
}
