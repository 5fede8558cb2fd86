//! # Exponential shadow maps (slides F7, F8, E1–E4)
//!
//! **What it fixes.** A depth map cannot be filtered (F4). Read a texel instead as a
//! distribution of occluder depths (F8): lighting as a function of the receiver's depth z is
//! a step at the occluder's depth z0, and ESM approximates that step by an exponential,
//! `F(z) = min(1, exp(C·(z0 − z))) = min(1, exp(−C·z) · exp(C·z0))` (E1). Averaging such
//! functions only averages `exp(C·z0)` (E2), so the map stores that and may be blurred and
//! mipmapped before use like any texture (F7); the main pass multiplies by `exp(−C·z)` (E3).
//!
//! **What it costs.** A float colour target (E4) with its own depth buffer, the prefilter
//! passes, and C: large C sharpens the step but `exp(C·z0)` overflows float32 above
//! C ≈ 88 (ln of f32::MAX is 88.7) — `--log-space` stores C·z0 and blurs in log space, which
//! holds at any C; small C leaks light near contacts, where z − z0 is small and
//! exp(−C·(z − z0)) stays near 1. The report measures both sides.

use serde::Serialize;

use crate::gl::{read_texture_depth, read_texture_red, Gpu, Program};
use crate::params::Ranged;
use crate::scene::{Light, Scene};

use super::moments::{side_by_side, MomentFilter, MomentParams, MomentShadow, Moments, Storage};
use super::{Frame, LightKind, MainPass, TechniqueBuild, TechniqueInfo};

/// What the technique is, in the lecture's words: its registry entry's name, slides and light.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "esm",
    slides: &["F7", "F8", "E1", "E2", "E3", "E4"],
    light: LightKind::Directional,
    summary: "exponential shadow maps: store exp(C·z0), blur and mipmap it, multiply by exp(-C·z)",
};

// ---------------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------------

/// E1's C: float32 overflows above ~88 (E4), log space allows any.
/// From 5: below it every shadow of the default stage is gone (measured with --reference:
/// C = 1 and 2 miss all 3.1% of shadowed pixels, C = 5 misses 2.5%, 10 0.9%, 80 0.09%); E4's
/// sweep starts there.
pub const C: Ranged<f32> = Ranged::real(5.0, 1000.0, 0.5, "");

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct EsmParams {
    #[command(flatten)]
    #[serde(flatten)]
    pub map: MomentParams,
    /// The exponent's sharpness C (E1): large is a sharper step and a float32 overflow above ~88 (E4); small leaks light at contacts
    #[arg(long, default_value_t = 80.0, value_parser = C, add = C, allow_negative_numbers = true)]
    pub c: f32,
    /// Store C·z0 and filter in log space: no overflow at any C (mipmaps then average logarithms, an approximation)
    #[arg(long)]
    pub log_space: bool,
}

/// What the map holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// exp(C·z0) (E2).
    Exp,
    /// C·z0, filtered in log space.
    Log,
    /// z0 itself, compared after filtering: F4's counter-example, for blur_compare.png.
    Depth,
}

/// The technique: its parameters on the family's plumbing ([`Moments`]).
pub type Esm = Moments<EsmParams, Encoding>;

impl TechniqueBuild for Esm {
    type Params = EsmParams;
    const INFO: TechniqueInfo = INFO;
    const VARIANTS_AT_MAP_SIZE: bool = true;

    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: EsmParams) -> anyhow::Result<Self> {
        if !params.log_space {
            check_c_fits_float32(params.c, "--log-space, or ")?;
        }
        Esm::overflowing(gpu, scene, light, params)
    }
}

/// ln(f32::MAX): above this C, exp(C·z0) is infinite for the far texels (E4).
pub const C_FLOAT32_LIMIT: f32 = 88.72;

/// Refuses a C whose exp(C·z0) overflows float32: the map would shadow everything, silently.
pub fn check_c_fits_float32(c: f32, fix: &str) -> anyhow::Result<()> {
    if c > C_FLOAT32_LIMIT {
        anyhow::bail!("--c {c} overflows float32: exp(C·z0) is infinite above C = {C_FLOAT32_LIMIT} (E4); use {fix}--c {C_FLOAT32_LIMIT} or less");
    }
    Ok(())
}

impl Esm {
    /// E4's experiment: ESM with any C, even where float32 exp(C·z0) overflows (the map then
    /// holds infinities, which [`Esm::non_finite_texels`] counts).
    pub fn overflowing(gpu: &Gpu, scene: &Scene, light: Light, params: EsmParams) -> anyhow::Result<Esm> {
        let encoding = if params.log_space { Encoding::Log } else { Encoding::Exp };
        Esm::with_encoding(gpu, scene, light, params, encoding)
    }

    /// ESM storing `encoding` (F4's blurred depth map too).
    pub fn with_encoding(
        gpu: &Gpu,
        scene: &Scene,
        light: Light,
        params: EsmParams,
        encoding: Encoding,
    ) -> anyhow::Result<Esm> {
        // E4: a floating-point colour target for exp(C·z0), with a depth buffer of its own.
        let storage = Storage { format: glow::R32F, targets: 1, log_space: encoding == Encoding::Log };
        let defines = match encoding {
            Encoding::Exp => vec![],
            Encoding::Log => vec![("LOG_SPACE", "1".to_string())],
            Encoding::Depth => vec![("DEPTH", "1".to_string())],
        };
        let shadow = MomentShadow::new(gpu, scene, light, "esm", &params.map, storage, &defines)?;
        Ok(Moments { params, stores: encoding, shadow })
    }

    /// What an empty texel holds: the encoding of the far side of the box, z0 = 1.
    fn clear_value(&self) -> f32 {
        match self.stores {
            Encoding::Exp => self.params.c.exp(),
            Encoding::Log => self.params.c,
            Encoding::Depth => 1.0,
        }
    }

    /// The map as stored (its red channel) and the depth buffer it was drawn with, texel for
    /// texel (GL's row order): E2's exp(C·z0) can be checked against z0.
    pub fn map_and_depth(&self) -> (Vec<f32>, Vec<f32>) {
        let map = &self.shadow.map;
        (
            read_texture_red(&self.shadow.gl, &map.targets[0]),
            read_texture_depth(&self.shadow.gl, &map.depth, glow::TEXTURE_2D),
        )
    }

    /// Texels of the map that are not finite numbers (E4's overflow).
    pub fn non_finite_texels(&self) -> usize {
        read_texture_red(&self.shadow.gl, &self.shadow.map.targets[0]).iter().filter(|v| !v.is_finite()).count()
    }

    /// This ESM with another C, plain or in log space.
    pub fn variant(&self, gpu: &Gpu, scene: &Scene, c: f32, log_space: bool) -> anyhow::Result<Esm> {
        Esm::overflowing(gpu, scene, self.shadow.light(), EsmParams { c, log_space, ..self.params.clone() })
    }
}

impl MomentFilter for Esm {
    // -----------------------------------------------------------------------------------------
    // Shadow pass: exp(C·z0) into the float target (E2); the family's prefilter follows (F7)
    // -----------------------------------------------------------------------------------------
    fn store(&self, frame: &Frame) {
        self.shadow.store(frame, [self.clear_value(); 4], |program| program.set_f32("uC", self.params.c));
    }

    // -----------------------------------------------------------------------------------------
    // Main pass: min(1, exp(−C·z) · stored) (E1, E3)
    // -----------------------------------------------------------------------------------------
    fn bind_reconstruction(&self, p: &Program) {
        p.set_texture("uMap", &self.shadow.map.targets[0]);
        p.set_f32("uC", self.params.c);
    }

    // -----------------------------------------------------------------------------------------
    // Debug views: blurred ESM beside a blurred depth map (F4 vs F7); the overflow (E4)
    // -----------------------------------------------------------------------------------------
    fn pictures(&self, frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        Ok(vec![
            ("blur_compare.png".into(), self.blur_compare(frame)?),
            ("precision.png".into(), self.precision_image(frame)?.0),
        ])
    }
}

impl Esm {
    /// F4 vs F7 on one zoomed shadow edge: the blurred depth map compared (still a hard,
    /// displaced edge), then blurred ESM (a smooth edge).
    fn blur_compare(&self, frame: &Frame) -> anyhow::Result<image::RgbaImage> {
        let zoom = {
            let pass = MainPass::new(&frame.gpu.gl, frame.view.width, frame.view.height)?;
            let mut probe = self.variant(frame.gpu, frame.scene, self.params.c, self.params.log_space)?;
            pass.render(frame, &mut probe);
            pass.zoomed_on_shadow_edge(frame.view, 10.0).unwrap_or(*frame.view)
        };
        let blur = self.params.map.blur.max(2);
        let params = EsmParams { map: MomentParams { blur, ..self.params.map.clone() }, ..self.params.clone() };
        let encoded = |encoding| {
            let params = params.clone();
            move || Esm::with_encoding(frame.gpu, frame.scene, self.shadow.light(), params.clone(), encoding)
        };
        let depth_label = format!("blurred depth map, compared (F4), radius {blur}");
        let esm_label = format!("blurred ESM (F7), radius {blur}, C = {}", self.params.c);
        side_by_side(
            frame,
            &[(String::new(), zoom)],
            &[(&encoded(Encoding::Depth), &|_| depth_label.clone()), (&encoded(Encoding::Log), &|_| esm_label.clone())],
            false,
        )
    }

    /// E4's precision limit: C = 200 stored as exp(C·z0) overflows float32; in log space it
    /// holds. The picture, and the non-finite texels its labels print (plain, log space), so
    /// that whoever quotes the number quotes this very experiment.
    pub fn precision_image(&self, frame: &Frame) -> anyhow::Result<(image::RgbaImage, [usize; 2])> {
        let (g, s) = (frame.gpu, frame.scene);
        let counts = std::cell::RefCell::new([0usize; 2]);
        let label = |v: &Esm| {
            let (how, slot) = if v.params.log_space {
                ("C = 200, filtered in log space", 1)
            } else {
                ("C = 200, exp(C z0) in float32 (E4)", 0)
            };
            let n = v.non_finite_texels();
            counts.borrow_mut()[slot] = n;
            format!("{how}\n{n} non-finite texels")
        };
        let image = side_by_side(
            frame,
            &[],
            &[(&|| self.variant(g, s, 200.0, false), &label), (&|| self.variant(g, s, 200.0, true), &label)],
            true,
        )?;
        Ok((image, counts.into_inner()))
    }
}
