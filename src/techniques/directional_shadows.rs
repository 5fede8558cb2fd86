//! # Directional light: one orthographic shadow map, fitted (slides D1–D7, F1–F2)
//!
//! **What it does.** A directional light's rays are parallel, so its shadow map is one
//! orthographic projection given by a centre C and axes X, Y, Z, with Z towards the light
//! (D1, D2). The whole question is which box to fit:
//! - `--fit scene` (D4): the scene's bounding box. Safe, and wasteful: the whole scene lands
//!   in the map, most of it off-screen (D5).
//! - `--fit visible` (D5, D6): what the camera sees (its frustum up to `--shadow-distance`,
//!   clipped to the scene bounds) plus whatever lies between that and the light.
//! - `--axes tight` (D3, D7): X and Y turned to the minimum-area rectangle around the fitted
//!   points, the OBB reduction that maximises the effective resolution.
//! - `--snap` (F2): the box follows the camera only in whole texels, with an extent the
//!   camera's rotation cannot change, so static shadows stop crawling. It cannot help when
//!   the light moves: then every texel lands somewhere new.
//!
//! The map is sampled through a `sampler2DShadow` with GL_NEAREST, so its texels stay
//! visible (F1), and every receiver pixel reports how many screen pixels one texel covers
//! (`texel_density`, D3). All the fitting math is in `projection::ortho`.
//!
//! **What it costs.** One depth pass and N² depth texels; the fit is a few microseconds of
//! CPU per frame.

use glam::{Mat4, Vec3};
use serde::Serialize;

use crate::gl::{Gl, Gpu, Program};
use crate::params::LENGTH;
use crate::projection::ortho::{
    fit_ortho_snapped, fit_ortho_to_bounds, fit_ortho_to_visible, tight_axes, visible_receivers, LightAxes, OrthoFit,
};
use crate::report::{draw_label, Timings};
use crate::scene::{Light, Scene};

use super::depth_map::{
    bind_directional, directional_light_report, require_directional, BiasParams, DepthMap, SHADOW_SIZE,
};
use super::{
    idle_when, Frame, IdleFlag, LightKind, MainPass, MainProgram, MapInfo, Outputs, Technique, TechniqueBuild,
    TechniqueInfo,
};

/// What the technique is, in the lecture's words: its registry entry's name, slides and light.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "directional_shadows",
    slides: &["D1", "D2", "D3", "D4", "D5", "D6", "D7", "F1", "F2"],
    light: LightKind::Directional,
    summary: "directional light: one orthographic shadow map fitted to the scene or to what the camera sees",
};

// ---------------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------------

/// Which points the orthographic box is fitted to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Fit {
    /// The 8 corners of the scene's bounding box (D4).
    Scene,
    /// The receivers the camera sees and the casters between them and the light (D5, D6).
    Visible,
}

/// How X and Y are turned about Z.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Axes {
    /// A fixed pair: Y is world up projected onto the light plane (D2).
    Any,
    /// Along the minimum-area rectangle around the fitted points (D3, D7).
    Tight,
}

/// How the orthographic box is chosen (D1–D7, F2); shared by every technique that shadows a
/// directional light with one map (PCF, ESM, VSM, ...).
#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct FitParams {
    /// What the box is fitted to: the whole scene (D4) or what the camera sees and what shadows it (D5, D6)
    #[arg(long, value_enum, default_value_t = Fit::Visible)]
    pub fit: Fit,
    /// X and Y: a fixed pair (D2) or the minimum-area rectangle around the fitted points (D3, D7)
    #[arg(long, value_enum, default_value_t = Axes::Tight)]
    pub axes: Axes,
    /// Move the box only by whole texels, with an extent camera rotation cannot change (F2); needs --axes any
    #[arg(long)]
    pub snap: bool,
    /// How far from the camera receivers get shadows (default: the camera's far plane)
    #[arg(long, value_parser = LENGTH, add = LENGTH, allow_negative_numbers = true)]
    pub shadow_distance: Option<f32>,
}

impl FitParams {
    pub fn check(&self) -> anyhow::Result<()> {
        if self.snap && self.axes == Axes::Tight {
            anyhow::bail!("--snap needs --axes any: tight axes turn with the camera, and a turning grid crawls whatever the snapping");
        }
        Ok(())
    }

    /// The fit's flags that the scene fit ignores: it boxes the whole scene whatever the camera sees.
    pub fn idle_flags(&self) -> Vec<IdleFlag> {
        idle_when(self.fit == Fit::Scene, &["snap", "shadow_distance"], || {
            "--fit scene boxes the whole scene (D4) whatever the camera sees; add --fit visible".to_string()
        })
    }

    /// D1–D7, F2: the box for this frame's camera, for light travelling along `direction`
    /// and a `size`² map.
    pub fn fit(&self, frame: &Frame, direction: Vec3, size: u32) -> OrthoFit {
        let any = LightAxes::any(direction);
        let bounds = &frame.scene.bounds;
        let axes_for = |points: &[Vec3]| if self.axes == Axes::Tight { tight_axes(points, any) } else { any };
        let scene_fit = || fit_ortho_to_bounds(bounds, axes_for(&bounds.corners()));
        match self.fit {
            Fit::Scene => scene_fit(),
            Fit::Visible => {
                let cam = &frame.view.camera;
                let aspect = frame.view.width as f32 / frame.view.height as f32;
                let distance = self.shadow_distance.unwrap_or(cam.far).min(cam.far).max(cam.near * 2.0);
                if self.snap {
                    return fit_ortho_snapped(cam, aspect, distance, bounds, any, size);
                }
                let receivers = visible_receivers(cam, aspect, distance, bounds);
                if receivers.len() < 3 {
                    // The camera sees none of the scene: nothing needs a shadow, any box will do.
                    return scene_fit();
                }
                fit_ortho_to_visible(&receivers, bounds, axes_for(&receivers))
            }
        }
    }
}

/// One orthographic depth map's fit and polygon offset: the two groups every technique that
/// compares depths in such a map takes (directional_shadows, pcf, bias, pcss).
#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct OrthoMapParams {
    #[command(flatten)]
    #[serde(flatten)]
    pub fit: FitParams,
    #[command(flatten)]
    #[serde(flatten)]
    pub bias: BiasParams,
}

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct DirectionalShadowParams {
    /// Side of the square shadow map, in texels
    #[arg(long, default_value_t = 1024, value_parser = SHADOW_SIZE, add = SHADOW_SIZE)]
    pub shadow_size: u32,
    #[command(flatten)]
    #[serde(flatten)]
    pub map: OrthoMapParams,
}

/// A one-pixel line from `a` to `b` (pixels), clipped to the image.
fn draw_line(img: &mut image::RgbaImage, a: (f32, f32), b: (f32, f32), color: image::Rgba<u8>) {
    let steps = (b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil().max(1.0) as u32;
    for i in 0..=steps {
        let t = i as f32 / steps as f32;
        let (x, y) = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
        if x >= 0.0 && y >= 0.0 && (x as u32) < img.width() && (y as u32) < img.height() {
            img.put_pixel(x as u32, y as u32, color);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The map the fit is drawn into: shared by every technique with one directional map
// ---------------------------------------------------------------------------------------------

/// The plumbing of every one-map directional technique (directional_shadows, pcf, bias,
/// pcss): the direction light travels, how its box is fitted, this frame's box and the depth
/// map drawn through it. How the map is sampled is the technique's own (its texture's compare
/// and filter modes, set after [`OrthoDepth::new`]).
pub struct OrthoDepth {
    /// The direction light travels.
    pub direction: Vec3,
    fitting: FitParams,
    size: u32,
    /// The box, refitted to each frame's camera.
    pub fit: OrthoFit,
    pub map: DepthMap,
}

impl OrthoDepth {
    /// `light`'s map of `size`² for the technique `name` (which refuses a point light in
    /// one sentence), fitted by `fitting` each frame and boxed around the whole scene until
    /// the first.
    pub fn new(
        gpu: &Gpu,
        scene: &Scene,
        light: Light,
        name: &str,
        size: u32,
        fitting: &FitParams,
    ) -> anyhow::Result<OrthoDepth> {
        let direction = require_directional(light, name)?;
        fitting.check()?;
        let map = DepthMap::new(gpu, size)?;
        let fit = fit_ortho_to_bounds(&scene.bounds, LightAxes::any(direction));
        Ok(OrthoDepth { direction, fitting: fitting.clone(), size, fit, map })
    }

    pub fn light(&self) -> Light {
        Light::Directional { direction: self.direction }
    }

    /// The shadow pass: the box for this frame's camera (timed as CPU work), then the scene's
    /// depth through it, pushed back by `offset`.
    pub fn render(&mut self, frame: &Frame, timings: &mut Timings, offset: &BiasParams) {
        timings.time_cpu("fit", || self.fit = self.fitting.fit(frame, self.direction, self.size));
        timings.time(frame.gpu, "shadow", || self.map.draw(frame, &self.fit.view_projection(), offset));
    }

    /// Binds `program` with the light's uniforms (the map's own sampler is the technique's to
    /// set: a shadow sampler or a plain one).
    pub fn bind(&self, program: &Program) {
        bind_directional(program, &self.fit, self.direction, self.size);
    }

    /// report.json's `light`.
    pub fn light_report(&self) -> serde_json::Value {
        directional_light_report(self.direction, &self.fit)
    }

    /// report.json's `shadow_maps` entry: one 2D map.
    pub fn map_info(&self) -> MapInfo {
        MapInfo::of("2d", &self.map.texture, 1)
    }

    /// The map's side and the matrix it was drawn through (the shadow-map floor of the report).
    pub fn shadow_floor(&self) -> Option<(i32, Vec<Mat4>)> {
        Some((self.map.texture.width, vec![self.fit.view_projection()]))
    }
}

// ---------------------------------------------------------------------------------------------
// The technique: the fit's map, compared once per pixel
// ---------------------------------------------------------------------------------------------

/// A one-map directional technique: its parameters `P`, the light's fitted map and its main
/// program. directional_shadows, pcf and bias are this with their own parameters (as the
/// moment family's members are [`super::moments::Moments`] with theirs); each file implements
/// what its slide says differs: how the map is sampled, the main pass, the debug pictures.
pub struct Ortho<P> {
    pub gl: Gl,
    pub params: P,
    pub shadow: OrthoDepth,
    pub main_program: MainProgram,
}

/// The technique: its parameters on the family's plumbing ([`Ortho`]).
pub type DirectionalShadows = Ortho<DirectionalShadowParams>;

impl TechniqueBuild for DirectionalShadows {
    type Params = DirectionalShadowParams;
    const INFO: TechniqueInfo = INFO;

    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: DirectionalShadowParams) -> anyhow::Result<Self> {
        let shadow = OrthoDepth::new(gpu, scene, light, "directional_shadows", params.shadow_size, &params.map.fit)?;
        // Hardware compare, nearest so the texels show (F1).
        shadow.map.texture.set_compare(true);
        Ok(DirectionalShadows {
            gl: gpu.gl.clone(),
            main_program: MainProgram::new(&gpu.gl, "common/scene.vert", "directional_shadows/main.frag", &[])?,
            params,
            shadow,
        })
    }
}

impl DirectionalShadows {
    /// The same light and map size with another fit, for side-by-side pictures.
    fn variant(&self, gpu: &Gpu, scene: &Scene, fit: Fit, axes: Axes) -> anyhow::Result<DirectionalShadows> {
        let fit = FitParams { fit, axes, snap: false, ..self.params.map.fit.clone() };
        let params =
            DirectionalShadowParams { map: OrthoMapParams { fit, ..self.params.map.clone() }, ..self.params.clone() };
        DirectionalShadows::new(gpu, scene, self.shadow.light(), params)
    }
}

impl Technique for DirectionalShadows {
    fn light(&self) -> Light {
        self.shadow.light()
    }

    // -----------------------------------------------------------------------------------------
    // The fit (CPU), then the shadow pass: the scene's depth through the orthographic box
    // -----------------------------------------------------------------------------------------
    fn render_shadows(&mut self, frame: &Frame, timings: &mut Timings) {
        self.shadow.render(frame, timings, &self.params.map.bias);
    }

    // -----------------------------------------------------------------------------------------
    // Main pass: one hardware-compared, nearest-filtered lookup
    // -----------------------------------------------------------------------------------------
    fn bind_main(&self, _frame: &Frame, outputs: Outputs) -> &Program {
        let p = self.main_program.bind(outputs);
        self.shadow.bind(p);
        p.set_texture("uShadowMap", &self.shadow.map.texture);
        p
    }

    // -----------------------------------------------------------------------------------------
    // Debug views: the shadow map itself, and the three fits side by side (D4, D5, D7)
    // -----------------------------------------------------------------------------------------
    fn debug_images(&self, frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        Ok(vec![("shadow_map.png".to_string(), self.shadow.map.image()), ("fits.png".into(), self.fits_image(frame)?)])
    }

    fn shadow_maps(&self) -> Vec<MapInfo> {
        vec![self.shadow.map_info()]
    }

    fn report(&self) -> serde_json::Value {
        let mut light = self.shadow.light_report();
        light["texel_world_size"] = serde_json::json!(self.shadow.fit.texel(self.params.shadow_size).to_array());
        serde_json::json!({
            "params": self.params,
            "light": light,
        })
    }

    fn shadow_floor(&self) -> Option<(i32, Vec<Mat4>)> {
        self.shadow.shadow_floor()
    }
}

impl DirectionalShadows {
    /// The fits seen from the light (D1, D4, D5, D7): the depth map of the scene's box fit,
    /// inset in a 640x640 picture, with the three fits' rectangles outlined on it — the scene's box (D4, white),
    /// the visible receivers and their casters with the fixed axes (D6, cyan) and with the
    /// tight axes (D7, magenta) — each labelled with its median screen pixels per texel from
    /// this frame's camera. All three share the light's Z, so each rectangle projects exactly.
    fn fits_image(&self, frame: &Frame) -> anyhow::Result<image::RgbaImage> {
        // The box fit's map is the whole map: drawn inset by a margin, so that its white
        // rectangle lies on the dark background and what the other fits reach beyond it shows.
        const SIDE: u32 = 640;
        const MARGIN: u32 = 56;
        const INNER: u32 = SIDE - 2 * MARGIN;
        let fits = [
            ("box (D4)", Fit::Scene, Axes::Any, image::Rgba([255, 255, 255, 255])),
            ("visible (D6)", Fit::Visible, Axes::Any, image::Rgba([40, 220, 240, 255])),
            ("tight (D7)", Fit::Visible, Axes::Tight, image::Rgba([240, 60, 220, 255])),
        ];
        let mut image: Option<image::RgbaImage> = None;
        let mut box_frame = Mat4::IDENTITY;
        let mut labels = Vec::new();
        for (label, fit, axes, color) in fits {
            let mut variant = self.variant(frame.gpu, frame.scene, fit, axes)?;
            let pass = MainPass::new(&self.gl, frame.view.width, frame.view.height)?;
            pass.render(frame, &mut variant);
            let density =
                pass.texel_density().map(|(median, _, _)| format!(": {median:.2} px/texel")).unwrap_or_default();
            let img = match image.as_mut() {
                Some(img) => img,
                None => {
                    box_frame = variant.shadow.fit.view_projection();
                    // Texels nothing was drawn into (the clear depth) in blue-grey.
                    let mut map = variant.shadow.map.image();
                    for p in map.pixels_mut().filter(|p| p.0[0] == 255) {
                        *p = image::Rgba([70, 90, 140, 255]);
                    }
                    let map = image::imageops::resize(&map, INNER, INNER, image::imageops::FilterType::Triangle);
                    let mut canvas = image::RgbaImage::from_pixel(SIDE, SIDE, image::Rgba([36, 38, 46, 255]));
                    image::imageops::overlay(&mut canvas, &map, MARGIN as i64, MARGIN as i64);
                    image.insert(canvas)
                }
            };
            // The rectangle's corners: light space -> world -> the box fit's map.
            let to_world = variant.shadow.fit.view_projection().inverse();
            let corners: Vec<(f32, f32)> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .iter()
                .map(|&(x, y)| {
                    let p = box_frame.project_point3(to_world.project_point3(Vec3::new(x, y, 0.0)));
                    let at = |t: f32| MARGIN as f32 - 1.0 + t * (INNER + 1) as f32;
                    (at(p.x * 0.5 + 0.5), at(0.5 - p.y * 0.5))
                })
                .collect();
            for k in 0..4 {
                // Two pixels wide, so that a rectangle along another's edge still shows.
                for d in [0.0, 1.0] {
                    let (a, b) = (corners[k], corners[(k + 1) % 4]);
                    draw_line(img, (a.0 + d, a.1 + d), (b.0 + d, b.1 + d), color);
                }
            }
            labels.push((format!("{label}{density}"), color));
        }
        let map = anyhow::Context::context(image, "no fit drawn")?;
        // The key in a band under the map, so that no label covers a fit's rectangle.
        let rows = 1 + labels.len() as u32;
        let mut img = image::RgbaImage::from_pixel(SIDE, SIDE + rows * 26 + 8, image::Rgba([20, 20, 24, 255]));
        image::imageops::overlay(&mut img, &map, 0, 0);
        draw_label(
            &mut img,
            4,
            SIDE + 4,
            &format!("seen from the light; view {}x{}", frame.view.width, frame.view.height),
            2,
        );
        for (i, (text, color)) in labels.iter().enumerate() {
            let y = SIDE + 4 + (i as u32 + 1) * 26;
            draw_label(&mut img, 4, y, &format!("   {text}"), 2);
            for dy in 6..18 {
                for dx in 10..34 {
                    img.put_pixel(4 + dx, y + dy, *color);
                }
            }
        }
        Ok(img)
    }
}
