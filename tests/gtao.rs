//! gtao (BEYOND.md B5) on real GL: an open plane reads unoccluded, and against the ray-traced
//! AO at the same radius GTAO has a lower MAE and a higher correlation than both SSAO
//! variants at the same samples per pixel (the default stage, compare's AO table).

mod common;

use shadowlab::app::claims;

use shadowlab::report::Timings;
use shadowlab::scene::View;
use shadowlab::techniques::gtao::{Gtao, GtaoParams};
use shadowlab::techniques::ssao::Blur;
use shadowlab::techniques::{default_params, Frame, Technique, TechniqueBuild};

const W: usize = 320;
const H: usize = 180;

/// The flat plane's horizons are its tangent in every slice, so the closed-form arc is the
/// whole hemisphere. One slice's estimate of it is not 1 (‖n_slice‖·â ranges from about 0.5
/// to 1.4 with the slice's angle on this view); their mean over slice angles is, and the 4×4
/// box blur averages the tile's 16 rotations × 2 slices: AO ≥ 0.99 on every pixel.
/// Measured: blurred min 0.9998, mean 1.0000; unblurred mean 0.99999 (per pixel 0.94–1.05).
#[test]
fn an_open_plane_reads_unoccluded() {
    let _lock = common::gl_lock();
    let scene = common::open_plane();
    let gpu = common::egl();
    let mesh = scene.upload(&gpu.gl);
    let view = View::new(scene.camera, W as i32, H as i32);
    let frame = Frame { gpu: &gpu, scene: &scene, mesh: &mesh, view: &view };
    for blur in [Blur::Off, Blur::Box] {
        let mut g =
            Gtao::new(&gpu, &scene, Gtao::default_light(&scene), GtaoParams { blur, ..default_params() }).unwrap();
        g.render_shadows(&frame, &mut Timings::default());
        let v = g.ao_buffer();
        // The near half of the image (GL rows from the bottom): the plane out to ~15 m, the
        // blur's two-pixel border left out.
        let region: Vec<f32> =
            (2..H / 2).flat_map(|y| (2..W - 2).map(move |x| (y, x))).map(|(y, x)| v[y * W + x]).collect();
        let mean = region.iter().sum::<f32>() / region.len() as f32;
        let (min, max) = region.iter().fold((f32::INFINITY, 0.0f32), |(a, b), &x| (a.min(x), b.max(x)));
        eprintln!("{blur:?}: open plane AO mean {mean:.5}, min {min:.4}, max {max:.4}");
        assert!((mean - 1.0).abs() < 0.01, "{blur:?}: the open plane's mean AO is {mean}");
        if blur == Blur::Box {
            assert!(min >= 0.99, "the blurred open plane occludes itself (min AO {min}, mean {mean})");
        }
    }
    common::assert_no_gl_errors(&gpu);
}

claim_test!(
    /// B5's claim on the default stage (640x360, radius 0.5 for all, 64 reference rays per
    /// pixel): GTAO with 2 slices × 4 steps × 2 sides = 16 position reads per pixel against both
    /// SSAO variants with 16 points. Measured: MAE 0.0143 against 0.0288 (hemisphere) and 0.0305
    /// (crytek); correlation 0.926 against 0.847 and 0.787.
    gtao_beats_both_ssao_variants_at_the_same_samples_per_pixel,
    "B5",
    claims::beyond::b5_gtao_beats_ssao
);
