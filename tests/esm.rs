//! esm (F7, F8, E1–E4) on real GL: the blurred map stays finite up to C = 80, no acne on lit
//! surfaces facing the light, log space holds at C = 200 where float32 exp(C·z0) does not,
//! and the stored map is exp(C·z0).

mod common;

use shadowlab::reference::LightModel;
use shadowlab::report::Timings;
use shadowlab::scene::Light;
use shadowlab::techniques::esm::{Esm, EsmParams};
use shadowlab::techniques::{default_params, Technique, TechniqueBuild};

fn params(c: f32, log_space: bool) -> EsmParams {
    EsmParams { c, log_space, shadow_size: 512, ..default_params() }
}

/// Runs the shadow pass and prefilter of ESM with `p` on the default view; returns the count
/// of non-finite texels in the filtered map.
fn non_finite(p: EsmParams) -> usize {
    let stage = common::Stage::new(320, 180);
    let mut esm = Esm::overflowing(&stage.gpu, &stage.scene, Esm::default_light(&stage.scene), p).unwrap();
    esm.render_shadows(&stage.frame(), &mut Timings::default());
    common::assert_no_gl_errors(&stage.gpu);
    esm.non_finite_texels()
}

#[test]
fn the_blurred_map_stays_finite_up_to_c_80() {
    let _lock = common::gl_lock();
    for c in [10.0, 40.0, 80.0] {
        assert_eq!(non_finite(params(c, false)), 0, "C = {c}");
    }
}

#[test]
fn log_space_holds_at_c_200_where_float32_overflows() {
    let _lock = common::gl_lock();
    let plain = non_finite(params(200.0, false));
    let log = non_finite(params(200.0, true));
    eprintln!("C = 200: {plain} non-finite texels in float32, {log} in log space");
    assert!(plain > 0, "exp(200 z0) should overflow float32");
    assert_eq!(log, 0);
}

/// E1: where the reference is lit, away from shadow edges, on surfaces facing the light, the
/// shadow factor is 1 (to 1%): ESM needs no bias and has no acne there.
#[test]
fn no_acne_on_lit_surfaces_facing_the_light() {
    let _lock = common::gl_lock();
    let (w, h) = (640usize, 360usize);
    let r = common::render::<Esm>((w as u32, h as u32), default_params());
    let Light::Directional { direction } = r.technique.light() else { unreachable!() };
    let truth = r.reference(LightModel::Hard).unwrap();
    let (vis, normals) = (r.main_pass.visibility(), r.main_pass.normals());
    let (mut checked, mut acne) = (0, Vec::new());
    // Acne is a surface shadowing itself. So: smooth patches (every normal within R pixels
    // within 11° of the centre one: planes, and the sphere and torus away from their rims)
    // that the reference lights all over. The blur (radius 2 texels, about
    // 3 pixels here) spreads every shadow edge, and every occluder rising beside a receiver
    // (the step's riser above its tread, the pillar's foot), over a few pixels: prefiltered
    // ESM darkens lit receivers there (a known cost of filtering across depth
    // discontinuities, measured in the closing note), which is not acne.
    const R: usize = 6;
    for y in R..h - R {
        for x in R..w - R {
            let i = y * w + x;
            let lit_around = (y - R..=y + R)
                .all(|yy| (x - R..=x + R).all(|xx| truth.mask[yy * w + xx] && truth.reference[yy * w + xx] == 1.0));
            let smooth =
                (y - R..=y + R).all(|yy| (x - R..=x + R).all(|xx| normals[yy * w + xx].dot(normals[i]) > 0.98));
            if !lit_around || !smooth || normals[i].dot(-direction) < 0.3 {
                continue;
            }
            checked += 1;
            if vis[i] < 0.99 {
                acne.push((x, y, vis[i]));
            }
        }
    }
    eprintln!("{checked} lit, light-facing pixels; {} below 0.99: {:?}", acne.len(), &acne[..acne.len().min(10)]);
    assert!(checked > 50_000);
    assert!(acne.is_empty(), "{} lit pixels darkened: {:?}", acne.len(), &acne[..acne.len().min(10)]);
    common::assert_no_gl_errors(&r.gpu);
}

/// E2, read back: without blur or mipmaps each texel holds exp(C·z0), z0 the depth the same
/// pass wrote into its depth buffer (to the depth buffer's 24-bit step: C·2⁻²⁴ relative), and
/// empty texels the clear value exp(C). Measured: worst 3.5e-6 relative at C = 40.
#[test]
fn the_stored_map_is_exp_c_times_depth() {
    let _lock = common::gl_lock();
    let stage = common::Stage::new(320, 180);
    let c = 40.0f32;
    let mut esm =
        Esm::new(&stage.gpu, &stage.scene, Esm::default_light(&stage.scene), EsmParams { blur: 0, ..params(c, false) })
            .unwrap();
    esm.render_shadows(&stage.frame(), &mut Timings::default());
    let (map, depth) = esm.map_and_depth();
    let (mut written, mut worst) = (0, 0.0f32);
    for (m, d) in map.iter().zip(&depth) {
        let expected = (c * d).exp();
        worst = worst.max((m - expected).abs() / expected);
        written += (*d < 1.0) as usize;
    }
    eprintln!("{written} texels written; worst relative error against exp(C·z0) {worst:e}");
    assert!(written > 10_000, "{written}");
    assert!(worst < 1e-5, "a texel differs from exp(C·z0) by {worst:e} (relative)");
    common::assert_no_gl_errors(&stage.gpu);
}
