//! # Perspective shadow maps: PSM and LiSPSM against the uniform map (slides L1–L4)
//!
//! **What it fixes.** On a large scene even a big, well-fitted map is not enough (L1): near
//! the camera one texel covers many pixels. A non-uniform mapping of texels to the world (L2)
//! — a perspective transform on top of the light's projection (L3) — spends more texels
//! near the eye. `--variant uniform` is the `visible` fit of directional_shadows;
//! `--variant psm` (Stamminger & Drettakis 2002) works in the camera's post-perspective space,
//! pulled back by `--pullback`; `--variant lispsm` (Wimmer et al. 2004) warps in the light's
//! plane with the paper's n_opt (`--lispsm-n` overrides it). The matrices, with their
//! sources and fixes, are in `projection::psm`.
//!
//! **Where it breaks (L4).** The warp helps when the light comes from the side of the view;
//! when the camera looks towards the light (or away from it) the view axis and the light
//! nearly coincide, the warp has nothing to stretch along, LiSPSM falls back towards the
//! uniform map and PSM's post-perspective light sits inside or behind the view volume.
//! `psm_variants.png` and the report show both views (psm.png is the lit image, as for every example).

use glam::{Mat4, Vec3};
use serde::Serialize;

use crate::gl::{Gl, Gpu, Program};
use crate::params::LENGTH;
use crate::projection::psm::{body, fit_lispsm, fit_psm, fit_uniform, WarpFit};
use crate::report::{grid, mat4_json, Tile, Timings};
use crate::scene::{Light, Scene};

use super::depth_map::{bind_directional_matrix, require_directional, BiasParams, DepthMap, SHADOW_SIZE};
use super::{Frame, LightKind, MainPass, MainProgram, MapInfo, Outputs, Technique, TechniqueBuild, TechniqueInfo};

/// What the technique is, in the lecture's words: its registry entry's name, slides and light.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "psm",
    slides: &["L1", "L2", "L3", "L4"],
    light: LightKind::Directional,
    summary: "perspective shadow maps: PSM and LiSPSM warp the light's map towards the camera",
};

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Variant {
    /// No warp: the visible fit (D5, D6).
    Uniform,
    /// Stamminger & Drettakis 2002: the map made in the camera's post-perspective space.
    Psm,
    /// Wimmer et al. 2004: a perspective warp in the light's plane.
    Lispsm,
}

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct PsmParams {
    /// Side of the square shadow map, in texels
    #[arg(long, default_value_t = 2048, value_parser = SHADOW_SIZE, add = SHADOW_SIZE)]
    pub shadow_size: u32,
    /// uniform (no warp), psm, or lispsm
    #[arg(long, value_enum, default_value_t = Variant::Lispsm)]
    pub variant: Variant,
    /// PSM: pull the virtual camera back by at least this distance (scene units; default 5% of the shadow distance), and always far enough that every caster of a visible receiver is in front of it
    #[arg(long, value_parser = LENGTH, add = LENGTH, allow_negative_numbers = true)]
    pub pullback: Option<f32>,
    /// LiSPSM: the warp's n instead of the paper's n_opt = (z_n + sqrt(z_n z_f)) / sin(gamma)
    #[arg(long, value_parser = LENGTH, add = LENGTH, allow_negative_numbers = true)]
    pub lispsm_n: Option<f32>,
    /// How far from the camera receivers get shadows (default: the camera's far plane)
    #[arg(long, value_parser = LENGTH, add = LENGTH, allow_negative_numbers = true)]
    pub shadow_distance: Option<f32>,
    #[command(flatten)]
    #[serde(flatten)]
    pub bias: BiasParams,
}

pub struct Psm {
    gl: Gl,
    params: PsmParams,
    direction: Vec3,
    fit: WarpFit,
    map: DepthMap,
    main_program: MainProgram,
}

impl TechniqueBuild for Psm {
    type Params = PsmParams;
    const INFO: TechniqueInfo = INFO;

    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: PsmParams) -> anyhow::Result<Self> {
        let direction = require_directional(light, "psm")?;
        // Issue 28, item 8: a tiny n warps every depth onto the map's near plane and every
        // shadow goes (measured on the default stage, n_opt 28.6: n = 1 scores 0.03% wrong,
        // 0.1 0.5%, 0.01 3.0%, 1e-3 all 3.1% of shadow missed): at least n_opt / 100, n_opt
        // taken over the camera's whole depth range (1.7 there; each frame fits its own).
        if let (Variant::Lispsm, Some(n)) = (params.variant, params.lispsm_n) {
            let cam = &scene.camera;
            let sin_gamma = (cam.target - cam.eye).normalize().cross(direction.normalize()).length();
            let distance = params.shadow_distance.unwrap_or(cam.far).min(cam.far);
            let n_opt = crate::projection::psm::lispsm_n_opt(cam.near, distance, sin_gamma);
            anyhow::ensure!(
                n >= n_opt / 100.0,
                "--lispsm-n {n} is under a hundredth of n_opt over the camera's whole depth range ({n_opt:.3}): the warp would press every depth onto the map's near plane and lose the shadows; give at least {:.3}",
                n_opt / 100.0
            );
        }
        let map = DepthMap::new(gpu, params.shadow_size)?;
        map.texture.set_compare(true);
        map.texture.set_filter(glow::LINEAR, glow::LINEAR);
        Ok(Psm {
            gl: gpu.gl.clone(),
            main_program: MainProgram::new(&gpu.gl, "common/scene.vert", "psm/main.frag", &[])?,
            direction: direction.normalize(),
            fit: WarpFit {
                matrix: Mat4::IDENTITY,
                inverted: false,
                kind: "none yet",
                parameter: 0.0,
                clip_plane: glam::Vec4::W,
            },
            params,
            map,
        })
    }

    fn idle_flags(p: &PsmParams, _light: &Light) -> Vec<super::IdleFlag> {
        let variant = crate::params::flag_value(&p.variant);
        let mut idle = super::idle_when(p.variant != Variant::Psm, &["pullback"], || {
            format!("it pulls back PSM's virtual camera and --variant is {variant}; add --variant psm")
        });
        idle.extend(super::idle_when(p.variant != Variant::Lispsm, &["lispsm_n"], || {
            format!("it is LiSPSM's warp n and --variant is {variant}; add --variant lispsm")
        }));
        idle
    }
}

impl Psm {
    /// The warped projection for this frame's camera.
    pub fn fit_for(&self, frame: &Frame) -> WarpFit {
        let cam = &frame.view.camera;
        let aspect = frame.view.width as f32 / frame.view.height as f32;
        let distance = self.params.shadow_distance.unwrap_or(cam.far).min(cam.far);
        let bounds = &frame.scene.bounds;
        let (receivers, casters) = body(cam, aspect, distance, bounds, self.direction);
        if receivers.len() < 3 {
            return fit_uniform(&bounds.corners(), bounds, self.direction).0;
        }
        let all: Vec<Vec3> = receivers.iter().chain(&casters).copied().collect();
        match self.params.variant {
            Variant::Uniform => fit_uniform(&receivers, bounds, self.direction).0,
            Variant::Psm => {
                fit_psm(cam, aspect, distance, &all, self.direction, self.params.pullback.unwrap_or(0.05 * distance))
            }
            Variant::Lispsm => fit_lispsm(cam, distance, &all, self.direction, self.params.lispsm_n),
        }
    }

    fn variant(&self, gpu: &Gpu, scene: &Scene, variant: Variant, direction: Vec3) -> anyhow::Result<Psm> {
        Psm::new(gpu, scene, Light::Directional { direction }, PsmParams { variant, ..self.params.clone() })
    }

    /// L4's two views of this camera: the light of the scene (from the side on the `large`
    /// scene), and a light shining towards the camera from straight ahead of it, low.
    pub fn views(&self, frame: &Frame) -> [(&'static str, Vec3); 2] {
        let f = frame.view.camera.target - frame.view.camera.eye;
        let ahead = Vec3::new(f.x, 0.0, f.z).normalize_or(Vec3::NEG_Z);
        [
            ("good: light from the side", self.direction),
            ("worst: camera looking towards the light", (-ahead * 0.89 - Vec3::Y * 0.45).normalize()),
        ]
    }
}

impl Technique for Psm {
    fn light(&self) -> Light {
        Light::Directional { direction: self.direction }
    }

    // -----------------------------------------------------------------------------------------
    // The warp (CPU), then the shadow pass through it
    // -----------------------------------------------------------------------------------------
    fn render_shadows(&mut self, frame: &Frame, timings: &mut Timings) {
        timings.time_cpu("fit", || self.fit = self.fit_for(frame));
        self.map.texture.set_compare_func(true, if self.fit.inverted { glow::GEQUAL } else { glow::LEQUAL });
        let fit = self.fit;
        timings.time(frame.gpu, "shadow", || {
            self.map.draw_clipped(frame, &fit.matrix, &self.params.bias, fit.inverted, fit.clip_plane)
        });
    }

    // -----------------------------------------------------------------------------------------
    // Main pass: the directional shader with the warped matrix (it divides by w)
    // -----------------------------------------------------------------------------------------
    fn bind_main(&self, _frame: &Frame, outputs: Outputs) -> &Program {
        let p = self.main_program.bind(outputs);
        bind_directional_matrix(p, &self.fit.matrix, self.direction, self.params.shadow_size);
        p.set_texture("uShadowMap", &self.map.texture);
        p
    }

    fn debug_images(&self, frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        let (img, _) = self.grid(frame)?;
        Ok(vec![("psm_variants.png".into(), img), ("shadow_map.png".into(), self.map.image())])
    }

    fn shadow_maps(&self) -> Vec<MapInfo> {
        vec![MapInfo::of("2d", &self.map.texture, 1)]
    }

    fn report(&self) -> serde_json::Value {
        serde_json::json!({
            "params": self.params,
            "light": {
                "kind": "directional",
                "direction": self.direction.to_array(),
                "warp": self.fit.kind,
                "inverted_depth": self.fit.inverted,
                "warp_parameter": self.fit.parameter,
                "view_projection": mat4_json(&self.fit.matrix),
            },
        })
    }

    fn shadow_floor(&self) -> Option<(i32, Vec<Mat4>)> {
        Some((self.map.texture.width, vec![self.fit.matrix]))
    }
}

impl Psm {
    /// The three variants in both views, each tile labelled with its effective resolution;
    /// and the same numbers as a table.
    pub fn grid(&self, frame: &Frame) -> anyhow::Result<(image::RgbaImage, Vec<serde_json::Value>)> {
        let pass = MainPass::new(&self.gl, frame.view.width, frame.view.height)?;
        let (mut tiles, mut table) = (Vec::new(), Vec::new());
        for (view, direction) in self.views(frame) {
            for variant in [Variant::Uniform, Variant::Psm, Variant::Lispsm] {
                let mut v = self.variant(frame.gpu, frame.scene, variant, direction)?;
                pass.render(frame, &mut v);
                let density = pass.texel_density();
                let label = match density {
                    Some((median, p95, _)) => {
                        format!("{view}\n{variant:?}: {median:.2} px/texel (p95 {p95:.1})\n{}", v.fit.kind)
                    }
                    None => format!("{view}\n{variant:?}"),
                };
                table.push(serde_json::json!({
                    "view": view, "variant": variant, "light_direction": direction.to_array(), "warp": v.fit.kind,
                    "median": density.as_ref().map(|d| d.0), "p95": density.as_ref().map(|d| d.1),
                }));
                let img = pass.half_size_lit();
                tiles.push(Some(Tile { image: img, label }));
            }
        }
        Ok((grid(tiles, 3, image::Rgba([0, 0, 0, 255])), table))
    }
}
