//! # The moment-filter family (F7, F8): ESM, VSM, EVSM, MSM and convolution shadow maps
//!
//! A depth map cannot be filtered (F4). These techniques store, per texel, moments of a
//! function of the occluder depth z0 instead: ESM exp(C·z0) (E2), VSM z0 and z0² (V1), EVSM
//! the moments of z0 warped through exponentials (B1), MSM z0…z0⁴ (B2), the convolution map
//! the Fourier coefficients of the shadow test (C1). A moment is linear in the distribution
//! of depths a texel covers, so the stored map may be blurred and mipmapped like any texture
//! (F7), and the main pass reconstructs the shadow from the filtered moments (F8).
//!
//! What they share is written here once: the map's parameters ([`MomentParams`]), the shadow
//! pass into float colour targets, the prefilter, binding the filtered map for the main pass,
//! the report and the side-by-side debug tiles. Each technique's file keeps what its slide
//! says differs ([`MomentFilter`]): what it stores (its shadow shader, what an empty texel
//! holds) and how it reconstructs (its main shader and uniforms).

use glam::Vec3;
use serde::Serialize;

use crate::gl::{Gl, Gpu, Program};
use crate::projection::ortho::{fit_ortho_to_bounds, LightAxes, OrthoFit};
use crate::report::{grid, Tile, Timings};
use crate::scene::{Light, Scene, View};
use crate::shader;

use super::depth_map::{bind_directional, directional_light_report, require_directional};
use super::directional_shadows::FitParams;
use super::prefilter::{FilterableMap, BLUR, FILTERABLE_MAP_SIZE};
use super::{Frame, MainPass, MainProgram, MapInfo, Outputs, Technique, TechniqueBuild};

// ---------------------------------------------------------------------------------------------
// Parameters: the map, its prefilter and the light's box
// ---------------------------------------------------------------------------------------------

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct MomentParams {
    /// Side of the square map (each target's, where there are several), in texels
    #[arg(long, default_value_t = 1024, value_parser = FILTERABLE_MAP_SIZE, add = FILTERABLE_MAP_SIZE)]
    pub shadow_size: u32,
    /// Separable Gaussian blur of the stored moments before use, radius in texels (F7); 0 = off
    #[arg(long, default_value_t = 2, value_parser = BLUR, add = BLUR)]
    pub blur: u32,
    /// Build the moments' mip chain after the blur and read it trilinearly (F7)
    #[arg(long)]
    pub mipmaps: bool,
    #[command(flatten)]
    #[serde(flatten)]
    pub fit: FitParams,
}

/// What a member of the family stores: the float format of its targets, how many, and
/// whether the prefilter blurs logarithms (ESM in log space).
pub struct Storage {
    pub format: u32,
    pub targets: usize,
    pub log_space: bool,
}

impl Storage {
    /// One target of `format`, filtered as it is.
    pub fn one(format: u32) -> Storage {
        Storage { format, targets: 1, log_space: false }
    }
}

// ---------------------------------------------------------------------------------------------
// The shared shadow pass: the light's box, the map, the program that stores
// ---------------------------------------------------------------------------------------------

/// The plumbing every member of the family owns: the directional light, its fitted box, the
/// filterable map, the shadow program that writes the moments and the main program that
/// reconstructs the shadow from them.
pub struct MomentShadow {
    pub gl: Gl,
    pub params: MomentParams,
    /// The direction light travels.
    pub direction: Vec3,
    /// The box, refitted to each frame's camera.
    pub fit: OrthoFit,
    pub map: FilterableMap,
    pub shadow_program: Program,
    pub main_program: MainProgram,
}

impl MomentShadow {
    /// The map for `storage` and the technique's two shaders, `glsl/NAME/shadow.frag` and
    /// `glsl/NAME/main.frag`, built with `defines`.
    pub fn new(
        gpu: &Gpu,
        scene: &Scene,
        light: Light,
        name: &str,
        params: &MomentParams,
        storage: Storage,
        defines: &[(&str, String)],
    ) -> anyhow::Result<MomentShadow> {
        let direction = require_directional(light, name)?;
        params.fit.check()?;
        let gl = &gpu.gl;
        let map = FilterableMap::new(
            gpu,
            storage.format,
            params.shadow_size,
            storage.targets,
            params.blur,
            params.mipmaps,
            storage.log_space,
        )?;
        Ok(MomentShadow {
            gl: gl.clone(),
            shadow_program: shader::program(gl, "common/depth.vert", &format!("{name}/shadow.frag"), defines)?,
            main_program: MainProgram::new(gl, "common/scene.vert", &format!("{name}/main.frag"), defines)?,
            fit: fit_ortho_to_bounds(&scene.bounds, LightAxes::any(direction)),
            direction: direction.normalize(),
            params: params.clone(),
            map,
        })
    }

    pub fn light(&self) -> Light {
        Light::Directional { direction: self.direction }
    }

    /// Draws the scene into the map with the shadow program, `uniforms` setting what the
    /// technique's store needs beyond the light's matrix, after clearing every texel to
    /// `empty` (what a texel with no occluder holds: the far side of the box, z0 = 1).
    pub fn store(&self, frame: &Frame, empty: [f32; 4], uniforms: impl FnOnce(&Program)) {
        self.shadow_program.bind();
        self.shadow_program.set_mat4("uViewProjection", &self.fit.view_projection());
        uniforms(&self.shadow_program);
        self.map.render(frame, &self.shadow_program, empty);
    }
}

// ---------------------------------------------------------------------------------------------
// What each member writes itself: what it stores and how it reconstructs
// ---------------------------------------------------------------------------------------------

/// A member of the family: its parameters `P`, what else it keeps about what it stores `S`
/// (ESM's encoding), and the shared plumbing. `Vsm`, `Evsm`, `Msm`, `Esm` and
/// `ConvolutionShadows` are this with their own parameters.
pub struct Moments<P, S = ()> {
    pub params: P,
    pub stores: S,
    pub shadow: MomentShadow,
}

/// What each member writes itself. Its [`Technique`] is the family's: fit the box, store,
/// prefilter (F7), then the main pass with the technique's reconstruction.
pub trait MomentFilter: TechniqueBuild {
    /// The shadow pass: what the technique stores ([`MomentShadow::store`] with its empty
    /// texel and uniforms).
    fn store(&self, frame: &Frame);

    /// The main pass: the filtered map and the uniforms of the technique's reconstruction on
    /// `program` (bound, the light's matrix set).
    fn bind_reconstruction(&self, program: &Program);

    /// The slide's debug pictures (file name, image).
    fn pictures(&self, frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>>;

    /// What report.json gives beyond `params` and `light` (an object).
    fn report_extra(&self) -> serde_json::Value {
        serde_json::json!({})
    }
}

impl<P: Serialize + 'static, S: 'static> Technique for Moments<P, S>
where
    Moments<P, S>: MomentFilter,
{
    fn light(&self) -> Light {
        self.shadow.light()
    }

    fn render_shadows(&mut self, frame: &Frame, timings: &mut Timings) {
        let s = &mut self.shadow;
        timings.time_cpu("fit", || s.fit = s.params.fit.fit(frame, s.direction, s.params.shadow_size));
        timings.time(frame.gpu, "shadow", || self.store(frame));
        // -------------------------------------------------------------------------------------
        // Prefilter (F7): blur across and down, then the mip chain
        // -------------------------------------------------------------------------------------
        self.shadow.map.prefilter(frame.gpu, timings);
    }

    fn bind_main(&self, _frame: &Frame, outputs: Outputs) -> &Program {
        let s = &self.shadow;
        let p = s.main_program.bind(outputs);
        bind_directional(p, &s.fit, s.direction, s.params.shadow_size);
        self.bind_reconstruction(p);
        p
    }

    fn debug_images(&self, frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        self.pictures(frame)
    }

    fn shadow_maps(&self) -> Vec<MapInfo> {
        self.shadow.map.shadow_maps()
    }

    fn report(&self) -> serde_json::Value {
        let mut report = self.report_extra();
        report["params"] = serde_json::json!(self.params);
        report["light"] = directional_light_report(self.shadow.direction, &self.shadow.fit);
        report
    }

    fn shadow_floor(&self) -> Option<(i32, Vec<glam::Mat4>)> {
        let s = &self.shadow;
        Some((s.map.targets[0].width, vec![s.fit.view_projection()]))
    }
}

// ---------------------------------------------------------------------------------------------
// Debug tiles: variants side by side
// ---------------------------------------------------------------------------------------------

/// One tile of a side-by-side picture: how to build the variant, and its label, read once the
/// variant has drawn (a count of its map's texels, say).
pub type Variant<'a, T> = (&'a dyn Fn() -> anyhow::Result<T>, &'a dyn Fn(&T) -> String);

/// Each variant's lit image, one row per view of `views` (the frame's own view when it is
/// empty; a label then starts with the view's name), the shadow passes fitted to the frame's
/// camera; `half` halves each tile.
pub fn side_by_side<T: Technique>(
    frame: &Frame,
    views: &[(String, View)],
    variants: &[Variant<T>],
    half: bool,
) -> anyhow::Result<image::RgbaImage> {
    let pass = MainPass::new(&frame.gpu.gl, frame.view.width, frame.view.height)?;
    let mut tiles = Vec::new();
    let own = [(String::new(), *frame.view)];
    for (where_, view) in if views.is_empty() { &own[..] } else { views } {
        let seen = Frame { view, ..*frame };
        for (build, label) in variants {
            let mut v = build()?;
            pass.render_seen_from(frame, &seen, &mut v);
            let label = if where_.is_empty() { label(&v) } else { format!("{where_}\n{}", label(&v)) };
            tiles.push(Some(Tile { image: if half { pass.half_size_lit() } else { pass.lit() }, label }));
        }
    }
    Ok(grid(tiles, variants.len(), image::Rgba([0, 0, 0, 255])))
}
