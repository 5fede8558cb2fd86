//! pcf (F3–F6) on real GL: hardware PCF is the bilinear blend of four 0/1 compares (F5),
//! nearest gives only 0 or 1, grid N = 1 is the single tap, wider grids widen the penumbra,
//! filtering the depth itself (F4) is worse than PCF.

mod common;

use shadowlab::app::claims;
use shadowlab::techniques::default_params;
use shadowlab::techniques::pcf::{Filter, Pcf, PcfParams, Taps};

fn params(filter: Filter, kernel: u32, taps: Taps) -> PcfParams {
    PcfParams { filter, kernel, taps, shadow_size: 256, ..default_params() }
}

claim_test!(
    /// F5: with GL_LINEAR and GL_COMPARE_REF_TO_TEXTURE the sampler returns the bilinear blend of
    /// the four neighbouring texels' 0/1 comparisons (GL 4.5 §8.22.1), computed on the CPU from the
    /// read-back depth map; with GL_NEAREST it returns only 0 or 1 (`claims::f5_*`, the page's F5).
    hardware_pcf_is_the_bilinear_blend_of_four_compares,
    "F5",
    claims::filtering::f5_hardware_pcf_is_four_texels
);

#[test]
fn grid_of_one_is_the_single_tap() {
    let _lock = common::gl_lock();
    for (taps, single) in [(Taps::Hardware, Filter::Hardware), (Taps::Nearest, Filter::Nearest)] {
        let a = common::render::<Pcf>((320, 180), params(Filter::Grid, 1, taps)).main_pass.visibility();
        let b = common::render::<Pcf>((320, 180), params(single, 1, taps)).main_pass.visibility();
        let max = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max);
        assert!(max <= 1.0 / 255.0, "grid 1x1 with {taps:?} taps differs from {single:?} by {max}");
    }
}

claim_test!(
    /// F3: wider grids widen the penumbra at every step (`claims::f3_*`, the page's F3; measured
    /// 535, 1729, 2657, 3508, 4295 pixels for N = 1 … 9 at 320x180).
    wider_grids_widen_the_penumbra,
    "F3",
    claims::filtering::f3_smoothing_widens_the_penumbra
);

claim_test!(
    /// F4: comparing against the filtered depth does not help: it has more pixels on the wrong
    /// side of the edge than hardware PCF, most of them false shadow (`claims::f4_*`; measured
    /// 0.112% against 0.064%, false shadow 0.109% against 0.029%).
    filtering_the_depth_is_worse_than_filtering_the_compare,
    "F4",
    claims::filtering::f4_filtering_depth_is_pointless
);
