//! # Cascaded shadow maps (slides L5–L6)
//!
//! **What it fixes.** On a large scene one map spreads its texels over everything the camera
//! sees, near and far alike (L1). Cascades split the view frustum by depth (L5) and give each
//! slice its own map: small boxes near the eye (many texels per metre), large ones far away.
//! `--split uniform|log|practical` places the splits (`--lambda` blends the last, PSSM), and
//! each cascade is fitted `--fit tight` (to its sub-frustum) or `--fit stable` (a sphere and
//! whole-texel snapping, so cascades don't shimmer: F2 per cascade). `--split-at` fixes the
//! cascades' far ends instead, as tutorials do (LearnOpenGL's: 10, 20, 50, 250 and 500 m).
//!
//! **What it costs (L6).** K maps (memory: K·N² texels), K shadow passes, a cascade choice in
//! the main pass, and care at the transitions: `--blend-band` fades into the next cascade
//! over the last part of each so the resolution change leaves no seam. It combines easily
//! with filtering (L6): `--filter nearest|pcf|esm|vsm` reads each cascade exactly as the
//! single-map technique does (the same GLSL), with that technique's prefilter per cascade;
//! `--kernel N` takes N×N nearest or 2×2 compares a texel apart (F6's grid).
//!
//! **Which depths are split (B4).** `--split-range bounds` (the default) splits the depths at
//! which the camera sees any object's bounds (frustum ∩ each box) instead of [near, far]: on a
//! stage 5 m away, [0.05 m, 22 m] with λ = 0.95 put three of four splits before the stage.
//! `--split-range depth` is SDSM (Lauritzen et al. 2011): a depth pre-pass from the camera,
//! reduced on the GPU to its nearest and farthest depth (two floats read back); with
//! `--partition tight` each cascade's box is fitted to the light-space bounds of the depth
//! samples that fall into it (read back and reduced on the CPU) instead of to its slice.
//!
//! **Only cascades that see something.** A cascade whose depths (and the band before it)
//! hold none of the scene is not drawn, its layer cleared once: fixed splits such as the
//! tutorial's 250–500 m reach past a 50 m stage, and drawing them is a whole map's depth
//! clear for nothing (report.json: each cascade's `drawn`).
//!
//! **One texture array.** The K maps are the layers of one `GL_TEXTURE_2D_ARRAY` (depth for
//! nearest/pcf, R32F/RG32F for esm/vsm), each layer attached for its pass with
//! `glFramebufferTextureLayer` and blurred on its own; the main pass reads them all through
//! one `sampler2DArrayShadow` (or `sampler2DArray`), the cascade index the layer coordinate:
//! no branch per cascade. The lecture's K shadow passes are the default; `--layered` draws
//! all K in one pass instead, a geometry shader with `invocations = K` picking `gl_Layer`.

use std::sync::atomic::Ordering::Relaxed;

mod maps;
mod sdsm;

use maps::Maps;
use sdsm::CameraDepth;

use glam::{Mat4, Vec3};
use serde::Serialize;

use crate::gl::{Gl, Gpu, Program};
use crate::params::{Ranged, LENGTH};
use crate::projection::cascades::{
    cascades_in_view, fit_cascade, fit_to_samples, fixed_splits, parse_split_ends, scale_offset_from, shadow_distance,
    snap_range, split_distances, visible_depth_range, CascadeFit, Partition, SplitEnds, SplitRange, SplitScheme,
};
use crate::projection::ortho::{LightAxes, OrthoFit};
use crate::report::{mat4_json, percentile, Timings};
use crate::scene::{Light, Scene};

use super::depth_map::{require_directional, BiasParams};
use super::esm::C;
use super::prefilter::FILTERABLE_MAP_SIZE;
use super::vsm::{BLEED_REDUCTION, MIN_VARIANCE};
use super::{Frame, LightKind, MainPass, MainProgram, MapInfo, Outputs, Technique, TechniqueBuild, TechniqueInfo};

/// What the technique is, in the lecture's words: its registry entry's name, slides and light.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "cascaded_shadows",
    slides: &["L1", "L2", "L5", "L6"],
    light: LightKind::Directional,
    summary: "cascaded shadow maps: the view frustum split by depth, one map per slice",
};

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CascadeFilter {
    /// Hard compare, nearest texel.
    Nearest,
    /// Hardware 2x2 PCF (F5).
    Pcf,
    /// Exponential shadow maps (E1–E4), prefiltered.
    Esm,
    /// Variance shadow maps (V1–V9), prefiltered.
    Vsm,
}

/// L5's K: the main pass declares eight cascade samplers.
const CASCADES: Ranged<u32> = Ranged::whole(1, 8, 1, "");
/// PSSM's blend from uniform (0) to logarithmic (1) splits.
const LAMBDA: Ranged<f32> = Ranged::real(0.0, 1.0, 0.01, "");
/// L6's band: at most half a cascade, so a band never reaches past the next split.
const BLEND_BAND: Ranged<f32> = Ranged::real(0.0, 0.5, 0.01, "of each cascade's depth range");
/// Taps per side of the grid over each cascade (odd, so it centres on the pixel).
const KERNEL: Ranged<u32> = Ranged::whole(1, 7, 2, "taps per side");
const CASCADE_BLUR: Ranged<u32> = Ranged::whole(0, 16, 1, "texels");

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct CascadeParams {
    /// Side of each cascade's square map, in texels
    #[arg(long, default_value_t = 1024, value_parser = FILTERABLE_MAP_SIZE, add = FILTERABLE_MAP_SIZE)]
    pub shadow_size: u32,
    /// Number of cascades K (L5)
    #[arg(long, default_value_t = 4, value_parser = CASCADES, add = CASCADES)]
    pub cascades: u32,
    /// Where the view frustum is split: uniform, log, or practical (PSSM: lambda·log + (1 − lambda)·uniform)
    #[arg(long, value_enum, default_value_t = SplitScheme::Practical)]
    pub split: SplitScheme,
    /// The practical scheme's blend towards log (0.95: near log, as a kilometre of view depth wants)
    #[arg(long, default_value_t = 0.95, value_parser = LAMBDA, add = LAMBDA, allow_negative_numbers = true)]
    pub lambda: f32,
    /// Fixed splits instead of --split's scheme: the far end of each cascade in view depth, comma-separated, the first cascade starting at the near plane (10,20,50,250,500 are the cascades tutorial's)
    #[arg(long, value_parser = parse_split_ends)]
    pub split_at: Option<SplitEnds>,
    /// Which view depths are split: bounds (where the camera sees the scene), planes (near to the shadow distance) or depth (SDSM: the camera's depth buffer, min/max reduced on the GPU; B4)
    #[arg(long, value_enum, default_value_t = SplitRange::Bounds)]
    pub split_range: SplitRange,
    /// What each cascade's box is fitted to: slice (its part of the view frustum, by --fit) or tight (SDSM: the light-space bounds of the depth samples in it; B4)
    #[arg(long, value_enum, default_value_t = Partition::Slice)]
    pub partition: Partition,
    /// Each cascade's box: tight (its sub-frustum) or stable (sphere + texel snapping, no shimmer)
    #[arg(long, value_enum, default_value_t = CascadeFit::Stable)]
    pub fit: CascadeFit,
    /// Fraction of each cascade's depth range over which it fades into the next (L6); 0 = hard switch
    #[arg(long, default_value_t = 0.1, value_parser = BLEND_BAND, add = BLEND_BAND, allow_negative_numbers = true)]
    pub blend_band: f32,
    /// How each cascade is read: nearest, pcf (hardware 2x2), esm or vsm
    #[arg(long, value_enum, default_value_t = CascadeFilter::Pcf)]
    pub filter: CascadeFilter,
    /// nearest/pcf: N×N taps of the filter a texel apart (F6's grid over each cascade); 1 = one tap
    #[arg(long, default_value_t = 1, value_parser = KERNEL, add = KERNEL)]
    pub kernel: u32,
    /// How far from the camera the cascades reach (default: the camera's far plane)
    #[arg(long, value_parser = LENGTH, add = LENGTH, allow_negative_numbers = true)]
    pub shadow_distance: Option<f32>,
    /// esm/vsm: blur radius of each cascade's map, in texels; 0 = off
    #[arg(long, default_value_t = 1, value_parser = CASCADE_BLUR, add = CASCADE_BLUR)]
    pub blur: u32,
    /// esm: the exponent's sharpness C
    #[arg(long, default_value_t = 80.0, value_parser = C, add = C, allow_negative_numbers = true)]
    pub c: f32,
    /// vsm: smallest variance
    #[arg(long, default_value_t = 1e-7, value_parser = MIN_VARIANCE, add = MIN_VARIANCE, allow_negative_numbers = true)]
    pub min_variance: f32,
    /// vsm: light-bleeding reduction A
    #[arg(long, default_value_t = 0.0, value_parser = BLEED_REDUCTION, add = BLEED_REDUCTION, allow_negative_numbers = true)]
    pub bleed_reduction: f32,
    /// Draw every cascade in one pass (a geometry shader with invocations = K writes gl_Layer) instead of K passes; needs GL 4.0
    #[arg(long)]
    pub layered: bool,
    #[command(flatten)]
    #[serde(flatten)]
    pub bias: BiasParams,
}

pub struct CascadedShadows {
    gl: Gl,
    params: CascadeParams,
    direction: Vec3,
    splits: Vec<f32>,
    fits: Vec<OrthoFit>,
    /// This frame's cascades that see any of the scene (the others are not drawn), and the
    /// layers that hold nothing since their last clear (a cascade left out is cleared once).
    drawn: Vec<bool>,
    blank: Vec<bool>,
    maps: Maps,
    layered: Option<Program>,
    main_program: MainProgram,
    show_cascades: bool,
    /// SDSM's depth pre-pass and reduction (made at the first frame, at the view's size).
    camera_depth: Option<CameraDepth>,
    /// The view-depth range this frame's splits divide.
    range: (f32, f32),
    /// Each object's bounds, for `--split-range bounds`.
    object_bounds: Vec<crate::scene::Aabb>,
}

/// Whether the note that `--shadow-distance` falls inside the near plane (fitted per frame, so
/// known only in the frame) was printed: once a run, though an example builds several.
static DISTANCE_NOTED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

impl TechniqueBuild for CascadedShadows {
    type Params = CascadeParams;
    const INFO: TechniqueInfo = INFO;

    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: CascadeParams) -> anyhow::Result<Self> {
        let direction = require_directional(light, "cascaded_shadows")?;
        if let Some(d) = params.shadow_distance {
            let near = scene.camera.near;
            anyhow::ensure!(
                d > near * 1.01,
                "--shadow-distance {d} is not beyond the camera's near plane ({near} m): the cascades would cover nothing; give more than {near}"
            );
        }
        if let Some(ends) = params.split_at.as_ref().filter(|e| e.0.len() != params.cascades as usize) {
            anyhow::bail!(
                "--split-at gives {} cascade ends and --cascades is {}: give one end per cascade",
                ends.0.len(),
                params.cascades
            );
        }
        if params.filter == CascadeFilter::Esm {
            super::esm::check_c_fits_float32(params.c, "")?;
        }
        let gl = &gpu.gl;
        let k = params.cascades as usize;
        if params.layered && !gpu.info.at_least(4, 0) {
            anyhow::bail!(
                "--layered needs GL 4.0 (geometry shader invocations); this context is GL {}",
                gpu.info.version
            );
        }
        let (maps, layered) = Maps::new(gpu, &params)?;
        let filter = match params.filter {
            CascadeFilter::Nearest => "FILTER_NEAREST",
            CascadeFilter::Pcf => "FILTER_COMPARE",
            CascadeFilter::Esm => "FILTER_ESM",
            CascadeFilter::Vsm => "FILTER_VSM",
        };
        let defines = [
            (filter, "1".to_string()),
            ("CASCADES", k.to_string()),
            ("KERNEL", params.kernel.to_string()),
            // Without a band the second lookup is left out of the shader: llvmpipe would run it.
            ("BLEND_BAND", u8::from(params.blend_band > 0.0).to_string()),
        ];
        Ok(CascadedShadows {
            gl: gl.clone(),
            main_program: MainProgram::new(gl, "common/scene.vert", "cascaded_shadows/main.frag", &defines)?,
            direction: direction.normalize(),
            splits: vec![0.0; k + 1],
            fits: Vec::new(),
            drawn: vec![true; k],
            blank: vec![false; k],
            params,
            maps,
            layered,
            show_cascades: false,
            camera_depth: None,
            range: (0.0, 0.0),
            object_bounds: scene.meshes.iter().map(crate::scene::Mesh::bounds).collect(),
        })
    }

    fn idle_flags(p: &CascadeParams, _light: &Light) -> Vec<super::IdleFlag> {
        use super::idle_when;
        use CascadeFilter::{Esm, Vsm};
        let filter = crate::params::flag_value(&p.filter);
        let mut idle = idle_when(!matches!(p.filter, Esm | Vsm), &["blur"], || {
            format!("it blurs the cascades' moments and --filter {filter} keeps depths; add --filter esm or vsm")
        });
        idle.extend(idle_when(p.filter != Esm, &["c"], || {
            format!("it is ESM's C and --filter is {filter}; add --filter esm")
        }));
        idle.extend(idle_when(p.filter != Vsm, &["min_variance", "bleed_reduction"], || {
            format!("it belongs to VSM's reconstruction and --filter is {filter}; add --filter vsm")
        }));
        idle.extend(idle_when(p.cascades == 1, &["blend_band", "split", "lambda"], || {
            "with --cascades 1 one map covers the whole range: there is no split to place and no transition to blend across; add --cascades 2 or more".to_string()
        }));
        idle.extend(idle_when(p.partition == Partition::Tight, &["fit"], || {
            "--partition tight fits each cascade to its own depth samples, and --fit shapes the slices of --partition slice; add --partition slice".to_string()
        }));
        idle.extend(idle_when(p.split_at.is_some(), &["split", "lambda", "split_range", "shadow_distance"], || {
            "--split-at fixes every cascade's depth range; leave one of them out".to_string()
        }));
        idle.extend(idle_when(matches!(p.filter, Esm | Vsm), &["kernel"], || {
            format!(
                "it sets the taps of nearest or pcf and --filter {filter} reads prefiltered moments; add --filter pcf"
            )
        }));
        idle.extend(idle_when(p.split != SplitScheme::Practical, &["lambda"], || {
            "λ blends the practical split scheme and --split is not practical; add --split practical".to_string()
        }));
        idle
    }
}

impl CascadedShadows {
    /// This frame's split distances and per-cascade boxes.
    pub fn cascades(&self) -> (&[f32], &[OrthoFit]) {
        (&self.splits, &self.fits)
    }

    /// This frame's range, splits and boxes; `measured` is SDSM's depth range and `samples`
    /// the depth samples' world positions, when the pre-pass ran.
    fn fit(&mut self, frame: &Frame, measured: Option<(f32, f32)>, samples: &[Vec3]) {
        let cam = &frame.view.camera;
        let aspect = frame.view.width as f32 / frame.view.height as f32;
        let distance = shadow_distance(self.params.shadow_distance, cam.near, cam.far);
        if let Some(d) = self.params.shadow_distance.filter(|d| *d < distance && !DISTANCE_NOTED.swap(true, Relaxed)) {
            eprintln!("note: --shadow-distance {d} is inside the camera's near plane ({} m) here: the cascades reach {distance:.3} m, the near plane and a hair, and shadow almost nothing; give more than {}", cam.near, cam.near);
        }
        let k = self.params.cascades as usize;
        let bounds = &frame.scene.bounds;
        let range = match self.params.split_range {
            SplitRange::Planes => None,
            SplitRange::Bounds => visible_depth_range(cam, aspect, distance, &self.object_bounds),
            SplitRange::Depth => measured,
        };
        // Stable cascades need slices that hold still while the camera moves (F2).
        let stable = self.params.fit == CascadeFit::Stable && self.params.partition == Partition::Slice;
        let range = if stable { range.map(|r| snap_range(r, cam.near, distance)) } else { range };
        // Nothing of the scene in view: the planes, which at least give valid boxes.
        self.range = range.unwrap_or((cam.near, distance));
        match &self.params.split_at {
            Some(ends) => {
                self.splits = fixed_splits(cam.near, ends);
                self.range = (self.splits[0], self.splits[k]);
            }
            None => self.splits = split_distances(self.range.0, self.range.1, k, self.params.split, self.params.lambda),
        }
        // A cascade whose depths hold none of the scene is read by no pixel.
        let seen = match self.params.split_range {
            SplitRange::Bounds if self.params.split_at.is_none() => range,
            _ => visible_depth_range(cam, aspect, cam.far, &self.object_bounds),
        };
        self.drawn = cascades_in_view(&self.splits, self.params.blend_band, seen);
        let axes = LightAxes::any(self.direction);
        let forward = (cam.target - cam.eye).normalize();
        self.fits = (0..k)
            .map(|i| {
                let slice = || {
                    fit_cascade(
                        cam,
                        aspect,
                        (self.splits[i], self.splits[i + 1]),
                        bounds,
                        axes,
                        self.params.fit,
                        self.params.shadow_size,
                    )
                };
                if self.params.partition == Partition::Slice {
                    return slice();
                }
                let (d0, d1) = (self.splits[i], self.splits[i + 1]);
                let mine: Vec<Vec3> =
                    samples.iter().copied().filter(|p| (d0..=d1).contains(&(*p - cam.eye).dot(forward))).collect();
                fit_to_samples(&mine, bounds, axes).unwrap_or_else(slice)
            })
            .collect();
    }

    fn needs_camera_depth(&self) -> bool {
        (self.params.split_range == SplitRange::Depth && self.params.split_at.is_none())
            || self.params.partition == Partition::Tight
    }

    fn variant(&self, gpu: &Gpu, scene: &Scene) -> anyhow::Result<CascadedShadows> {
        CascadedShadows::new(gpu, scene, self.light(), self.params.clone())
    }
}

impl Technique for CascadedShadows {
    fn light(&self) -> Light {
        Light::Directional { direction: self.direction }
    }

    // -----------------------------------------------------------------------------------------
    // The splits and boxes (CPU), then one shadow pass per cascade (and its prefilter)
    // -----------------------------------------------------------------------------------------
    fn render_shadows(&mut self, frame: &Frame, timings: &mut Timings) {
        // SDSM (B4): the camera's depth, its nearest and farthest value reduced on the GPU.
        let (measured, samples) = if self.needs_camera_depth() {
            let tight = self.params.partition == Partition::Tight;
            sdsm::measure(&mut self.camera_depth, frame, timings, self.params.shadow_distance, tight)
        } else {
            (None, Vec::new())
        };
        timings.time_cpu("fit", || self.fit(frame, measured, &samples));
        let vps: Vec<Mat4> = self.fits.iter().map(OrthoFit::view_projection).collect();
        // --layered: one pass, the geometry shader sends each triangle to every layer.
        if let Some(layered) = &self.layered {
            layered.bind();
            layered.set_mat4("uViewProjection", &Mat4::IDENTITY);
            layered.set_vec4("uClipPlane", glam::Vec4::W);
            layered.set_mat4_array("uCascadeViewProjection[0]", &vps);
        }
        // K passes draw the cascades that see the scene and clear the others once; the
        // layered pass draws every layer.
        let passes: Vec<(usize, Option<&Mat4>)> = (0..vps.len())
            .filter(|&i| self.drawn[i] || !self.blank[i])
            .map(|i| (i, self.drawn[i].then_some(&vps[i])))
            .collect();
        if self.layered.is_none() {
            self.blank = self.drawn.iter().map(|d| !d).collect();
        }
        self.maps.draw(frame, timings, self.layered.as_ref(), &passes, &self.params);
    }

    // -----------------------------------------------------------------------------------------
    // Main pass: choose the cascade by view depth, blend across the band
    // -----------------------------------------------------------------------------------------
    fn bind_main(&self, _frame: &Frame, outputs: Outputs) -> &Program {
        let p = self.main_program.bind(outputs);
        let vps: Vec<Mat4> = self.fits.iter().map(OrthoFit::view_projection).collect();
        // The last cascade's matrix (applied per vertex: common/scene.vert's
        // uLightViewProjection), every cascade as its scale and offset per axis. Not cascade
        // 0's: a small box's clip coordinates of a point far outside it are large, and the
        // rounding of their interpolation is magnified where a far cascade scales them down
        // (the street looking down its length, 1280x720: SDSM 0.311 % wrong against 0.304 %
        // with a matrix per pixel; 0.304 % so). Every fit takes the same LightAxes, so the
        // scaling always exists; were it broken, the debug log says so (the example fails on
        // it) and the cascade reads as uncovered.
        let (scales, offsets): (Vec<Vec3>, Vec<Vec3>) = vps
            .iter()
            .map(|vp| {
                scale_offset_from(&vps[vps.len() - 1], vp).unwrap_or_else(|| {
                    crate::gl::report_error(&self.gl, "cascades whose boxes do not share the light's axes");
                    (Vec3::ZERO, Vec3::splat(-1.0))
                })
            })
            .unzip();
        p.set_mat4("uLightViewProjection", &vps[vps.len() - 1]);
        p.set_vec3_array("uCascadeScale[0]", &scales);
        p.set_vec3_array("uCascadeOffset[0]", &offsets);
        p.set_f32_array("uSplits[0]", &self.splits);
        let texel_depth: Vec<f32> =
            self.fits.iter().map(|f| f.texel(self.params.shadow_size).max_element() / (2.0 * f.half.z)).collect();
        p.set_f32_array("uTexelDepth[0]", &texel_depth);
        p.set_vec3("uLightDir", self.direction);
        p.set_f32("uShadowSize", self.params.shadow_size as f32);
        p.set_f32("uBlendBand", self.params.blend_band);
        p.set_i32("uShowCascades", self.show_cascades as i32);
        p.set_f32("uC", self.params.c);
        p.set_f32("uMinVariance", self.params.min_variance);
        p.set_f32("uBleedReduction", self.params.bleed_reduction);
        p.set_texture("uCascades", self.maps.texture());
        p
    }

    // -----------------------------------------------------------------------------------------
    // Debug view: the cascades coloured
    // -----------------------------------------------------------------------------------------
    fn debug_images(&self, frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        let pass = MainPass::new(&self.gl, frame.view.width, frame.view.height)?;
        let mut v = self.variant(frame.gpu, frame.scene)?;
        v.show_cascades = true;
        pass.render(frame, &mut v);
        Ok(vec![("cascades.png".into(), pass.lit())])
    }

    fn shadow_maps(&self) -> Vec<MapInfo> {
        let format = self.maps.texture().format_name();
        let size = self.params.shadow_size as i32;
        vec![MapInfo {
            kind: "2d array, one layer per cascade",
            format,
            size: [size, size],
            layers: self.params.cascades as i32,
            mipmaps: None,
            bytes: self.maps.bytes(),
            note: None,
        }]
    }

    fn report(&self) -> serde_json::Value {
        let per_map = self.maps.bytes() / self.params.cascades as u64;
        let cascades: Vec<_> = self
            .fits
            .iter()
            .enumerate()
            .map(|(i, f)| {
                serde_json::json!({
                    "index": i,
                    "split": [self.splits[i], self.splits[i + 1]],
                    // false: the scene lies outside its depths; not drawn, no pixel reads it.
                    "drawn": self.drawn[i],
                    "resolution": [self.params.shadow_size, self.params.shadow_size],
                    "bytes": per_map,
                    "texel_world_size": f.texel(self.params.shadow_size).to_array(),
                    "half_extents": f.half.to_array(),
                    "view_projection": mat4_json(&f.view_projection()),
                })
            })
            .collect();
        serde_json::json!({
            "params": self.params,
            "split_view_depth": [self.range.0, self.range.1],
            "light": { "kind": "directional", "direction": self.direction.to_array(), "cascades": cascades },
        })
    }

    /// texel_density per cascade of the frame drawn (the overall figure is the runner's).
    fn measurements(&self, _frame: &Frame, drawn: &MainPass) -> anyhow::Result<serde_json::Value> {
        let per_cascade = per_cascade_density(drawn, self.params.cascades as usize);
        Ok(serde_json::json!({ "texel_density_per_cascade": per_cascade }))
    }

    fn shadow_floor_format(&self) -> u32 {
        self.maps.floor_format()
    }

    /// As many images as the pass draws: the cascades that see the scene (every one, layered).
    fn shadow_floor(&self) -> Option<(i32, Vec<Mat4>)> {
        let drawn = |i: &usize| self.layered.is_some() || self.drawn[*i];
        let vps = (0..self.fits.len()).filter(drawn).map(|i| self.fits[i].view_projection()).collect();
        Some((self.params.shadow_size as i32, vps))
    }
}

/// Median and 95th percentile of screen pixels per texel, per cascade (from outAux: r the
/// density, g the coverage, b the cascade index).
pub fn per_cascade_density(pass: &MainPass, cascades: usize) -> Vec<serde_json::Value> {
    let (aux, depth) = (pass.aux(), pass.depth());
    (0..cascades)
        .map(|c| {
            let mut v: Vec<f32> = aux
                .iter()
                .zip(&depth)
                .filter(|(a, d)| **d < 1.0 && a[1] > 0.5 && a[2].round() as usize == c && a[0] > 0.0 && a[0].is_finite())
                .map(|(a, _)| a[0])
                .collect();
            if v.is_empty() {
                return serde_json::json!({ "cascade": c, "pixels": 0 });
            }
            serde_json::json!({ "cascade": c, "pixels": v.len(), "median": percentile(&mut v, 0.5), "p95": percentile(&mut v, 0.95) })
        })
        .collect()
}
