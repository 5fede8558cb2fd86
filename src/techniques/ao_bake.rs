//! # Baked ambient occlusion (slides A1–A2)
//!
//! **What it does.** Ambient light "from everywhere" can be shadowed too (A1): corners,
//! recesses and contacts get less. Baking precomputes it (A2): for every texel of a per-mesh
//! AO texture, cosine-weighted rays up to `--radius` (`--samples` of them) through the scene's
//! BVH, the fraction that escapes; stored single-channel (R8) and multiplied into the
//! ambient term. The meshes carry no UV set, so each gets a generated per-triangle atlas
//! (`reference::bake`, dilated against bleeding). Cached on disk: a second run starts at once.
//!
//! **What it costs (A2).** Nothing per frame but one texture read. But it ignores occlusion
//! between objects if each was baked alone (`--bake per-object`: the ground under a box stays
//! lit) and it does not follow animation (`--move OBJECT`: the object moves, its baked
//! contact stays behind). `bake_compare.png` shows both bakes side by side.

use std::time::Instant;

use glam::Vec3;
use glow::HasContext;
use serde::Serialize;

use crate::gl::{Gpu, MeshBuffers, Program, Texture};
use crate::params::{parse_vec3, Ranged, LENGTH};
use crate::reference::bake::{bake_scene, Atlas, BakeMode, BakeParams};
use crate::report::{gray_image, grid, unique_file_names, Tile, Timings};
use crate::scene::{Light, Scene};

use super::depth_map::require_directional;
use super::{Frame, LightKind, MainPass, MainProgram, MapInfo, Outputs, Technique, TechniqueBuild, TechniqueInfo};

/// What the technique is, in the lecture's words: its registry entry's name, slides and light.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "ao_bake",
    slides: &["A1", "A2"],
    light: LightKind::Ambient,
    summary: "baked ambient occlusion: cosine rays from every texel of a per-mesh atlas, stored in R8",
};

const SAMPLES: Ranged<u32> = Ranged::whole(1, 4096, 1, "rays per texel").logarithmic();

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct AoBakeParams {
    /// Rays travel at most this far (scene units)
    #[arg(long, default_value_t = 0.5, value_parser = LENGTH, add = LENGTH, allow_negative_numbers = true)]
    pub radius: f32,
    /// Rays per texel (stratified, rounded up to a square)
    #[arg(long, default_value_t = 64, value_parser = SAMPLES, add = SAMPLES)]
    pub samples: u32,
    /// Bake every object with the others as occluders (scene) or each alone (per-object, A2)
    #[arg(long, value_enum, default_value_t = BakeMode::Scene)]
    pub bake: BakeMode,
    /// After baking, move this object (a mesh name, e.g. boxes or sphere): baked AO does not follow (A2)
    #[arg(long = "move", value_name = "OBJECT")]
    pub move_object: Option<String>,
    /// How far --move moves it, X,Y,Z
    #[arg(long, default_value = "-1,0,0.9", value_parser = parse_vec3, allow_hyphen_values = true)]
    #[serde(serialize_with = "vec3")]
    pub move_by: Vec3,
}

fn vec3<S: serde::Serializer>(v: &Vec3, s: S) -> Result<S::Ok, S::Error> {
    v.to_array().serialize(s)
}

/// Texel-samples (atlas texels × `--samples`) baked a second on one core: the default stage's
/// 1,694,976 texels × 64 in 5.0 s on 2 cores, a fresh cache (`ao_bake --size 64x64`, 2026-12-22).
const TEXEL_SAMPLES_PER_CORE_SECOND: f64 = 10.8e6;
/// A bake estimated past this is refused: an hour of one example's run.
const LONGEST_BAKE_S: f64 = 3600.0;

/// Issue 42, H1: a bake says how long it will take before it starts (atlas texels × rays,
/// at the measured rate on this machine's cores) when that is more than half a minute, and
/// one past an hour is refused with the numbers (`--samples 4096` on a 200k-triangle model).
/// Layers the cache already holds take no time, so this is the longest it can take.
fn say_how_long_the_bake_takes(scene: &Scene, samples: u32) -> anyhow::Result<()> {
    let texels: u64 = scene
        .meshes
        .iter()
        .map(|m| (crate::reference::bake::Atlas::for_triangles(m.triangle_count()).size as u64).pow(2))
        .sum();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get()) as f64;
    let seconds = (texels * samples as u64) as f64 / (TEXEL_SAMPLES_PER_CORE_SECOND * cores);
    let what = format!(
        "the bake is {texels} atlas texels × {samples} rays, about {seconds:.0} s on {cores} cores at the rate measured here (less for layers already cached)"
    );
    if seconds > LONGEST_BAKE_S {
        anyhow::bail!("{what}, past the hour a bake may take: lower --samples, or bake a lighter model");
    }
    if seconds > 30.0 {
        eprintln!("note: {what}");
    }
    Ok(())
}

pub struct AoBake {
    params: AoBakeParams,
    direction: Vec3,
    mesh: MeshBuffers,
    ao: Texture,
    layers: Vec<(String, Atlas, Vec<f32>)>,
    main_program: MainProgram,
    bake_seconds: f64,
    rays: u64,
}

impl TechniqueBuild for AoBake {
    type Params = AoBakeParams;
    const INFO: TechniqueInfo = INFO;

    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: AoBakeParams) -> anyhow::Result<Self> {
        let direction = require_directional(light, "ao_bake")?;
        if let Some(name) = &params.move_object {
            if !scene.meshes.iter().any(|m| &m.name == name) {
                let names: Vec<&str> = scene.meshes.iter().map(|m| m.name.as_str()).collect();
                anyhow::bail!("--move {name}: the scene has no such object (it has {})", names.join(", "));
            }
            // Issue 28, item 8: 1e30 sent the object past float32's reach of the scene; the
            // lesson (A2) needs it moved within the stage, a few of its sizes at most.
            let size = scene.bounds.size().length();
            let by = params.move_by.as_dvec3().length() as f32;
            if by.is_nan() || by > 10.0 * size {
                anyhow::bail!("--move-by moves {name} {by:.3e} away, more than 10 times the scene's size ({size:.3}): baked AO not following needs it moved within the stage");
            }
        }
        say_how_long_the_bake_takes(scene, params.samples)?;
        let gl = &gpu.gl;
        let start = Instant::now();
        let (baked, rays) =
            bake_scene(scene, params.bake, BakeParams { radius: params.radius, samples: params.samples });
        let bake_seconds = start.elapsed().as_secs_f64();
        let size = baked.iter().map(|(a, _)| a.size).max().unwrap_or(1) as i32;
        if size > gpu.info.max_texture_size {
            anyhow::bail!(
                "the AO atlas needs {size}² texels, over this driver's GL_MAX_TEXTURE_SIZE ({})",
                gpu.info.max_texture_size
            );
        }
        // One R8 layer per mesh (A2: a single-channel texture).
        let ao = Texture::new_2d_array(gl, glow::R8, size, size, baked.len() as i32);
        ao.set_filter(glow::LINEAR, glow::LINEAR);
        for (layer, (atlas, texels)) in baked.iter().enumerate() {
            let bytes: Vec<u8> = texels.iter().map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8).collect();
            unsafe {
                gl.bind_texture(glow::TEXTURE_2D_ARRAY, Some(ao.raw));
                gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 1);
                gl.tex_sub_image_3d(
                    glow::TEXTURE_2D_ARRAY,
                    0,
                    0,
                    0,
                    layer as i32,
                    atlas.size as i32,
                    atlas.size as i32,
                    1,
                    glow::RED,
                    glow::UNSIGNED_BYTE,
                    glow::PixelUnpackData::Slice(Some(&bytes)),
                );
                gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 4);
            }
        }
        // Every triangle with its own three vertices: the atlas gives each its own chart.
        let mut vertices = Vec::new();
        for (layer, (m, (atlas, _))) in scene.meshes.iter().zip(&baked).enumerate() {
            let offset =
                if params.move_object.as_deref() == Some(m.name.as_str()) { params.move_by } else { Vec3::ZERO };
            let scale = atlas.size as f32 / size as f32;
            for (ti, t) in m.indices.chunks_exact(3).enumerate() {
                let uv = atlas.corners(ti);
                for k in 0..3 {
                    let (p, n) = (m.positions[t[k] as usize] + offset, m.normals[t[k] as usize]);
                    vertices.extend_from_slice(&[
                        p.x,
                        p.y,
                        p.z,
                        n.x,
                        n.y,
                        n.z,
                        m.albedo.x,
                        m.albedo.y,
                        m.albedo.z,
                        uv[k].x * scale,
                        uv[k].y * scale,
                        layer as f32,
                    ]);
                }
            }
        }
        let indices: Vec<u32> = (0..(vertices.len() / 12) as u32).collect();
        let mesh = MeshBuffers::new(gl, &vertices, &indices, &[3, 3, 3, 3]);
        let layers = scene.meshes.iter().zip(baked).map(|(m, (a, t))| (m.name.clone(), a, t)).collect();
        Ok(AoBake {
            main_program: MainProgram::new(gl, "ao_bake/main.vert", "ao_bake/main.frag", &[])?,
            params,
            direction,
            mesh,
            ao,
            layers,
            bake_seconds,
            rays,
        })
    }

    fn idle_flags(p: &AoBakeParams, _light: &Light) -> Vec<super::IdleFlag> {
        super::idle_when(p.move_object.is_none(), &["move_by"], || {
            "it says how far --move moves an object and no object is moved; add --move OBJECT".to_string()
        })
    }
}

impl AoBake {
    /// Each mesh's name, atlas and baked texels (f32, before R8).
    pub fn baked(&self) -> &[(String, Atlas, Vec<f32>)] {
        &self.layers
    }

    fn with_mode(&self, gpu: &Gpu, scene: &Scene, bake: BakeMode) -> anyhow::Result<AoBake> {
        AoBake::new(gpu, scene, self.light(), AoBakeParams { bake, ..self.params.clone() })
    }
}

impl Technique for AoBake {
    fn light(&self) -> Light {
        Light::Directional { direction: self.direction }
    }

    fn ao_radius(&self) -> Option<f32> {
        Some(self.params.radius)
    }

    /// Nothing per frame: the work was done when baking.
    fn render_shadows(&mut self, _frame: &Frame, _timings: &mut Timings) {}

    fn main_mesh(&self) -> Option<&MeshBuffers> {
        Some(&self.mesh)
    }

    fn bind_main(&self, _frame: &Frame, outputs: Outputs) -> &Program {
        let p = self.main_program.bind(outputs);
        p.set_texture("uAo", &self.ao);
        p.set_vec3("uLightDir", self.direction);
        p
    }

    /// Each mesh's AO texture, and per-object against scene baking side by side.
    fn debug_images(&self, frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        // Exported files often name every mesh alike: one file per mesh all the same.
        let files = unique_file_names(self.layers.iter().map(|(name, _, _)| format!("ao_{name}")));
        let mut out: Vec<(String, image::RgbaImage)> = self
            .layers
            .iter()
            .zip(files)
            .map(|((_, atlas, texels), file)| (format!("{file}.png"), gray_image(texels, atlas.size, atlas.size)))
            .collect();
        let pass = MainPass::new(&frame.gpu.gl, frame.view.width, frame.view.height)?;
        let mut tiles = Vec::new();
        for (label, mode) in [
            ("--bake per-object: no occlusion between objects (A2)", BakeMode::PerObject),
            ("--bake scene", BakeMode::Scene),
        ] {
            let mut v = self.with_mode(frame.gpu, frame.scene, mode)?;
            pass.render(frame, &mut v);
            tiles.push(Some(Tile { image: pass.lit(), label: label.to_string() }));
        }
        out.push(("bake_compare.png".into(), grid(tiles, 2, image::Rgba([0, 0, 0, 255]))));
        Ok(out)
    }

    fn shadow_maps(&self) -> Vec<MapInfo> {
        vec![MapInfo::of("ao atlas, one layer per mesh", &self.ao, self.ao.layers)]
    }

    fn report(&self) -> serde_json::Value {
        let texels: u64 = self.layers.iter().map(|(_, a, _)| (a.size as u64).pow(2)).sum();
        let mut report = serde_json::json!({
            "params": self.params,
            "light": { "kind": "ambient (direct light from the directional light, unshadowed)", "direction": self.direction.to_array() },
            "bake": {
                "seconds": self.bake_seconds,
                "rays": self.rays,
                "from_cache": self.rays == 0,
                "texels": texels,
                "meshes": self.layers.iter().map(|(n, a, _)| serde_json::json!({ "mesh": n, "atlas": a.size })).collect::<Vec<_>>(),
            },
        });
        // A bake read whole from the cache traced nothing: no rate to give (it was `null`).
        let bake = &mut report["bake"];
        if self.rays > 0 {
            bake["rays_per_second"] = serde_json::json!(self.rays as f64 / self.bake_seconds);
        } else {
            bake["note"] = "every layer came from the cache: no rays traced, so no rate".into();
        }
        report
    }

    fn shadow_floor(&self) -> Option<(i32, Vec<glam::Mat4>)> {
        None
    }
}
