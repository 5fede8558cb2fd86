//! cascaded_shadows (L5–L6) on real GL: no seam at a cascade transition with the blend band,
//! 4 cascades of 1024² beat one 2048² map (same memory) on the large scene.

mod common;

use shadowlab::app::claims;

use shadowlab::app::Renderer;
use shadowlab::reference::LightModel;
use shadowlab::scene::{LoadOptions, Scene};
use shadowlab::techniques::cascaded_shadows::{CascadeParams, CascadedShadows};
use shadowlab::techniques::default_params;

claim_test!(
    /// L6: walking up the image along the true shadow edge, the shadow factor changes from row
    /// to row as the texel grid passes; with the blend band, crossing into the next cascade
    /// changes it no more than that, and less than a hard switch does.
    no_seam_at_cascade_transitions_with_the_blend_band,
    "L6",
    claims::large_scenes::l6_cascade_transitions
);

claim_test!(
    /// L1, L5: on the large scene 4 cascades of 1024² (4 Mi texels) give each texel fewer screen
    /// pixels than one 2048² map (the same 4 Mi texels).
    four_cascades_beat_one_map_of_the_same_memory,
    "L5",
    claims::large_scenes::l5_cascades_beat_one_map
);

use shadowlab::projection::cascades::{Partition, SplitRange};
use shadowlab::techniques::cascaded_shadows::per_cascade_density;

/// Pixels per cascade (from the main pass's cascade index).
fn pixels_per_cascade(r: &Renderer, k: u32) -> Vec<u64> {
    per_cascade_density(&r.main_pass, k as usize).iter().map(|c| c["pixels"].as_u64().unwrap()).collect()
}

/// B4: splitting where the camera sees the scene (the default, from the objects' bounds) or
/// SDSM's measured depth range gives every cascade pixels, on the default stage and on
/// `large`, at K = 2, 4 and 8. Splitting the scene-bounds [near, far] left the default stage's
/// every pixel in the last of four cascades (the stage starts ~6.6 m away, the splits at 0.48,
/// 1.5 and 5.3 m); the fitted camera planes give each cascade its part.
#[test]
fn every_cascade_covers_pixels_on_every_view() {
    let _lock = common::gl_lock();
    for scene in ["default", "large"] {
        for cascades in [2, 4, 8] {
            for split_range in [SplitRange::Bounds, SplitRange::Depth] {
                let p = CascadeParams { cascades, shadow_size: 512, split_range, ..default_params() };
                let r = common::render_in::<CascadedShadows>(
                    Scene::load(scene, LoadOptions::default()).unwrap(),
                    None,
                    (640, 360),
                    p,
                );
                let pixels = pixels_per_cascade(&r, cascades);
                assert!(
                    pixels.iter().all(|&n| n > 0),
                    "{scene}, K = {cascades}, {split_range:?}: pixels per cascade {pixels:?}"
                );
            }
        }
    }
    // Splitting [near, far] itself: with the camera's planes fitted to what it sees (5.9 to
    // 22 m on the default stage) every cascade gets pixels (measured 37742, 54196, 22108,
    // 4364); with the scene-bounds planes (0.044 to 22.3 m) all but the last get none.
    let planes = |camera_range| {
        let p = CascadeParams { cascades: 4, shadow_size: 512, split_range: SplitRange::Planes, ..default_params() };
        let mut scene = Scene::load("default", LoadOptions::default()).unwrap();
        scene.camera_range = camera_range;
        pixels_per_cascade(&common::render_in::<CascadedShadows>(scene, None, (640, 360), p), 4)
    };
    let fitted = planes(shadowlab::scene::CameraRange::Visible);
    assert!(fitted.iter().all(|&n| n > 1000), "[near, far] fitted on the default stage: {fitted:?}");
    let bounds = planes(shadowlab::scene::CameraRange::Pinned);
    assert_eq!(bounds[..3], [0, 0, 0], "[near, far] of the scene's bounds on the default stage: {bounds:?}");
}

/// B4's claims (the page's at 640x360), measured at 1280x720 with 4 x 1024² (mismatch over receivers facing the light;
/// `claims::b4_*`, the lecture page's B4):
/// - default stage: SDSM (the depth buffer's range, tight partitions) 0.065% against 0.098%
///   for L5's practical split of [near, far]; the objects' bounds (the default, its range snapped
///   to 1/8-octave steps so stable cascades hold still) 0.089%.
/// - large: SDSM's texels are finer (median 2.10 px per texel against 12.56, p95 22.9 against
///   107.2), but its mismatch is not lower: 0.439% against 0.405%. A finding, not asserted:
///   what remains there is the long street's far cascade and thin casters, which the finer
///   near texels do not reach.
/// - large: every cascade variant beats one visible+tight map of the same memory (2048²,
///   0.914%). On the default stage it does not: one 2048² map scores below the cascades,
///   since the stage spans only 6.6–21 m of view depth and every near slice is still nearly
///   the whole stage wide, in a map of half the side.
#[test]
fn sdsm_beats_the_practical_split_at_the_same_memory() {
    let _lock = common::gl_lock();
    let lab = common::lab();
    common::claim_holds(&lab, "B4", claims::beyond::b4_sdsm_beats_the_practical_split);
    // The rest at 1280x720, where the documented figures were measured (at the page's
    // 640x360 the bounds' split and [near, far] tie on the default stage: 0.086% both).
    let size = (1280, 720);
    let (planes, ..) = claims::beyond::cascade_score(&lab, "default", "planes", "slice", size).unwrap();
    let (bounds, ..) = claims::beyond::cascade_score(&lab, "default", "bounds", "slice", size).unwrap();
    eprintln!("default: mismatch of the visible bounds' split {bounds:.3}%");
    assert!(bounds < planes, "default: bounds {bounds:.3}%, planes {planes:.3}%");

    let (planes, ..) = claims::beyond::cascade_score(&lab, "large", "planes", "slice", size).unwrap();
    let (sdsm, ..) = claims::beyond::cascade_score(&lab, "large", "depth", "tight", size).unwrap();
    let r = lab
        .entry(
            "directional_shadows:visible+tight",
            claims::stage("large").unwrap(),
            None,
            size,
            &["--shadow-size", "2048"],
        )
        .unwrap();
    let single = r.reference(LightModel::Hard).unwrap().metrics.mismatch_pct;
    eprintln!("large: mismatch practical {planes:.3}%, SDSM {sdsm:.3}%, one 2048² visible+tight map {single:.3}%");
    assert!(
        sdsm < single && planes < single,
        "one map of the same memory scores {single:.3}%, cascades {planes:.3}% / SDSM {sdsm:.3}%"
    );
    assert_eq!(lab.errors(), 0);
}

/// F2 per cascade along `--path dolly`: stable cascades keep their slices still, so with the
/// range the camera sees (snapped to 1/8-octave steps) the fixed observer sees no change but
/// on the frame where an end of the range crosses a step (1 frame in 11 measured, 2.45% of
/// its pixels then); unsnapped, the range followed the camera and 2.3% changed every frame.
/// SDSM's tight partitions follow their samples and shimmer every frame (1.8% measured).
#[test]
fn stable_cascades_hold_still_along_a_dolly() {
    let _lock = common::gl_lock();
    let shimmer = |partition| {
        let p = CascadeParams {
            shadow_size: 512,
            split_range: if partition == Partition::Tight { SplitRange::Depth } else { SplitRange::Bounds },
            partition,
            ..default_params()
        };
        let mut r = common::renderer::<CascadedShadows>(common::default_scene(), None, (320, 180), p);
        r.set_path(shadowlab::scene::CameraPath::Dolly, 12).unwrap();
        for _ in 0..12 {
            r.render_frame();
        }
        assert!(r.shimmer_pixels().unwrap().iter().all(|&n| n > 20_000));
        r.shimmer().unwrap().to_vec()
    };
    let stable = shimmer(Partition::Slice);
    let tight = shimmer(Partition::Tight);
    eprintln!("shimmer per frame: stable {stable:?}; SDSM tight {tight:?}");
    assert!(stable.iter().filter(|s| **s > 0.0).count() <= 2, "stable cascades shimmer: {stable:?}");
    assert!(tight.iter().filter(|s| **s > 0.0).count() >= 8, "tight partitions held still: {tight:?}");
}

/// `--layered` (one pass, a geometry shader writing gl_Layer) fills the same array texture as
/// the K passes: every filter's shadow factor is the same, on the wall scene through all
/// four cascades, and no GL error.
#[test]
fn layered_pass_draws_the_same_cascades_as_k_passes() {
    use shadowlab::techniques::cascaded_shadows::CascadeFilter;
    let _lock = common::gl_lock();
    for filter in [CascadeFilter::Nearest, CascadeFilter::Pcf, CascadeFilter::Esm, CascadeFilter::Vsm] {
        let vis = |layered: bool| {
            let p = CascadeParams {
                cascades: 4,
                shadow_size: 256,
                shadow_distance: Some(300.0),
                filter,
                layered,
                ..default_params()
            };
            let r = common::render_in::<CascadedShadows>(claims::large_scenes::long_wall_scene(), None, (240, 180), p);
            common::assert_no_gl_errors(&r.gpu);
            r.main_pass.visibility()
        };
        let (passes, layered) = (vis(false), vis(true));
        let shadowed = passes.iter().filter(|v| **v < 0.5).count();
        let differ = passes.iter().zip(&layered).filter(|(a, b)| a != b).count();
        eprintln!("{filter:?}: {differ} pixels differ, {shadowed} shadowed");
        // Measured: 532 shadowed pixels of 43200 (nearest).
        assert!(shadowed > 200, "{filter:?}: only {shadowed} shadowed pixels: the scene shows no shadow to compare");
        assert_eq!(differ, 0, "{filter:?}: --layered differs from K passes on {differ} pixels");
    }
}

/// The cascades tutorial's like-for-like settings: one cascade per end of `ends`, each box
/// fitted to its slice, nearest compares.
fn tutorial_cascades(ends: &[f32]) -> CascadeParams {
    use shadowlab::projection::cascades::{CascadeFit, SplitEnds};
    use shadowlab::techniques::cascaded_shadows::CascadeFilter;
    CascadeParams {
        cascades: ends.len() as u32,
        split_at: Some(SplitEnds(ends.to_vec())),
        fit: CascadeFit::Tight,
        filter: CascadeFilter::Nearest,
        ..default_params()
    }
}

/// `--split-at` (the cascades tutorial's like-for-like splits): every cascade ends where it
/// was asked, the first starts at the near plane, and on the tutorial's stage (everything
/// within 30 m of the camera) the first three cascades hold the pixels, the last two none.
#[test]
fn fixed_splits_end_each_cascade_where_asked() {
    let _lock = common::gl_lock();
    let ends = vec![10.0, 20.0, 50.0, 250.0, 500.0];
    let p = CascadeParams { shadow_size: 256, ..tutorial_cascades(&ends) };
    let r = common::render_in::<CascadedShadows>(shadowlab::scene::stages::peer_cascades(), None, (320, 180), p);
    common::assert_no_gl_errors(&r.gpu);
    let report = r.technique.report();
    let splits: Vec<[f32; 2]> = report["light"]["cascades"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| serde_json::from_value(c["split"].clone()).unwrap())
        .collect();
    let near = r.view.camera.near;
    assert_eq!(splits[0][0], near, "the first cascade starts at the near plane");
    assert_eq!(splits.iter().map(|s| s[1]).collect::<Vec<_>>(), ends, "each cascade ends where --split-at says");
    let pixels = pixels_per_cascade(&r, 5);
    eprintln!("pixels per cascade: {pixels:?}");
    // Measured: [19961, 8004, 1920, 0, 0] of 57600.
    assert!(pixels[..3].iter().all(|n| *n > 1000) && pixels[3..].iter().all(|n| *n == 0), "{pixels:?}");
}

/// `--kernel N` for the depth filters: 3×3 nearest compares (the cascades tutorial's PCF)
/// leave partly lit pixels along every shadow edge, tens of times more than one nearest
/// compare leaves.
#[test]
fn a_kernel_of_nearest_compares_softens_the_edges() {
    use shadowlab::techniques::cascaded_shadows::CascadeFilter;
    let _lock = common::gl_lock();
    let partial = |kernel: u32| {
        let p =
            CascadeParams { cascades: 4, shadow_size: 256, filter: CascadeFilter::Nearest, kernel, ..default_params() };
        let r = common::render::<CascadedShadows>((320, 180), p);
        common::assert_no_gl_errors(&r.gpu);
        r.main_pass.visibility().iter().filter(|v| **v > 0.01 && **v < 0.99).count()
    };
    let (one, three) = (partial(1), partial(3));
    eprintln!("partly lit pixels: kernel 1 {one}, kernel 3 {three}");
    // Measured: kernel 1 17, kernel 3 876 of 57600. Until the kernel's slope bias (12-22) it
    // was 2356: the outer taps' acne on lit faces counted as partly lit too.
    assert!(three > 500 && three > 20 * one, "kernel 1: {one}, kernel 3: {three} partly lit pixels");
}

/// A cascade whose depths hold none of the scene is not drawn: with the cascades tutorial's
/// splits its stage (seen from 4 to 28 m) leaves the last two (50–250 and 250–500 m) out,
/// and the depth floor counts the three images drawn. A band that reaches back into the
/// seen depths keeps the next cascade: with splits at 10, 20, 30 m and a band of half a
/// cascade, the pixels from 25 to 28 m blend into the 30–250 m cascade, which is drawn. The
/// shadow factor is the same as `--layered`'s, which draws every layer, in both. (The band
/// pixels of the second case happen to be lit, so there only the list of cascades drawn
/// guards the band: seen failing with the band left out of the choice.)
#[test]
fn only_the_cascades_that_see_the_scene_are_drawn() {
    let _lock = common::gl_lock();
    for (ends, band, want) in [
        ([10.0, 20.0, 50.0, 250.0, 500.0], 0.0, [true, true, true, false, false]),
        ([10.0, 20.0, 30.0, 250.0, 500.0], 0.5, [true, true, true, true, false]),
    ] {
        let render = |layered: bool| {
            let p = CascadeParams { shadow_size: 512, blend_band: band, layered, ..tutorial_cascades(&ends) };
            let r =
                common::render_in::<CascadedShadows>(shadowlab::scene::stages::peer_cascades(), None, (320, 180), p);
            common::assert_no_gl_errors(&r.gpu);
            let report = r.technique.report();
            let drawn: Vec<bool> =
                report["light"]["cascades"].as_array().unwrap().iter().map(|c| c["drawn"].as_bool().unwrap()).collect();
            (drawn, r.technique.shadow_floor().map(|(_, v)| v.len()), r.main_pass.visibility())
        };
        let ((drawn, floor_images, a), (_, _, b)) = (render(false), render(true));
        assert_eq!(drawn, want, "splits {ends:?}, band {band}: cascades drawn");
        assert_eq!(floor_images, Some(want.iter().filter(|d| **d).count()), "the floor draws as many images");
        let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        let shadowed = a.iter().filter(|v| **v < 0.5).count();
        eprintln!("splits {ends:?}, band {band}: {differ} pixels differ from --layered, {shadowed} shadowed");
        assert!(shadowed > 1000, "only {shadowed} shadowed pixels: nothing to compare");
        assert_eq!(differ, 0, "splits {ends:?}, band {band}: {differ} pixels differ from --layered");
    }
}

/// `bench --peer`'s tutorial cascades (3x3 nearest compares a texel apart, no blend band,
/// tight boxes at the tutorial's splits) on the plainest stage, a sphere over a plane, at three
/// elevations: acne at most claims::bias::ACNE_FREE. The outer taps land on the receiver's own
/// slope a texel away; without a slope bias per pixel a lit face read 0.89-1.0 in a moiré.
#[test]
fn the_tutorial_cascades_kernel_leaves_no_acne_on_a_plain_scene() {
    use claims::bias::{errors, light_at, Contacts, ACNE_FREE};
    let _lock = common::gl_lock();
    let size = (640, 360);
    let mut failures = Vec::new();
    for elevation in [20.0, 45.0, 70.0] {
        let scene = Scene::load("sphere", LoadOptions::default()).unwrap();
        let light = shadowlab::scene::Light::Directional { direction: light_at(scene.light_dir, elevation) };
        let flags = ["--cascades", "5", "--split-at", "10,20,50,250,500", "--fit", "tight", "--filter", "nearest"];
        let flags: Vec<&str> =
            flags.into_iter().chain(["--kernel", "3", "--blend-band", "0", "--shadow-size", "4096"]).collect();
        let r = common::render_entry("cascaded_shadows", scene, Some(light), size, &flags);
        let contacts = Contacts::new(&r.gpu, &r.scene, light, size, &default_params()).unwrap();
        let (acne, checked, _, _) = errors(&r, &contacts).unwrap();
        eprintln!("tutorial cascades at {elevation}°: acne {:.3}% of {checked}", 100.0 * acne);
        assert!(checked > 10_000, "too few receivers checked");
        if acne > ACNE_FREE {
            failures.push(format!("at {elevation}°: acne {:.3}%", 100.0 * acne));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
