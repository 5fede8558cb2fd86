//! # Point light: a cube shadow map (slides P1–P7)
//!
//! **What it does.** A point light sees in every direction, so its shadow map is a cube map:
//! six perspective projections, one per face, each looking along one axis (P1, P2) with a 90°
//! square frustum (P5), together covering every direction exactly once. The whole scene is
//! drawn once per face, each face attached in turn with `glFramebufferTexture2D` (P3).
//! Each face's camera is rotated about its axis to match GL's cube-map table (P4); the table
//! and the rotations are in `projection::cube`.
//!
//! **What it costs.** Six depth passes over the whole scene per frame, and 6·N² depth texels.
//!
//! **Near and far (P6, P7).** far = max |(V − C)·D| over the scene's bounding-box corners
//! (`--fit bounds`, P7) or every vertex (`--fit vertices`, P6); near = the smallest distance
//! from the light to the scene over √3 (so nothing inside a face is clipped), with a floor.
//! `--near`/`--far` fix them, so a student can see what clipping does.
//!
//! **Filtered lookups (`--hardware-pcf`).** GL_LINEAR on the shadow sampler blends 2x2
//! comparisons, and seamless cube filtering takes some of them from the neighbouring face. That
//! face stores depth along its own axis with its own near/far, so along every seam the
//! comparisons disagree and draw dark lines. Filtered, every face therefore stores the distance
//! to the light over one far (the largest face far); unfiltered, one texel of one face is read
//! and the slides' per-face depth is exact.

use glam::{Mat4, Vec2, Vec3};
use glow::HasContext;
use serde::Serialize;

use crate::gl::{read_texture_depth, Framebuffer, Gl, Gpu, Program, RenderState, Texture};
use crate::params::LENGTH;
use crate::projection::cube::{distance_to_triangles, face_projection, near_from_distance, FACES};
use crate::projection::{fit_point_faces, CubeFace, FitPoints};
use crate::report::{grid, mat4_json, Tile, Timings};
use crate::scene::{Light, Scene};
use crate::shader;

use super::depth_map::{BIAS_CONSTANT, BIAS_SLOPE, SHADOW_SIZE};
use super::{Frame, LightKind, MainProgram, MapInfo, Outputs, Technique, TechniqueBuild, TechniqueInfo};

/// What the technique is, in the lecture's words: its registry entry's name, slides and light.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "point_shadows",
    slides: &["P1", "P2", "P3", "P4", "P5", "P6", "P7"],
    light: LightKind::Point,
    summary: "point light: six perspective faces of a depth cube map",
};

// ---------------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------------

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct PointShadowParams {
    /// Side of each of the six cube faces, in texels (P1)
    #[arg(long, default_value_t = 1024, value_parser = SHADOW_SIZE, add = SHADOW_SIZE)]
    pub shadow_size: u32,
    /// What far = max |(V - C)·D| is taken over: the 8 corners of the scene's bounding box (P7) or every vertex (P6)
    #[arg(long, value_enum, default_value_t = FitPoints::Bounds)]
    pub fit: FitPoints,
    /// Fix near for every face instead of fitting it (P6: "often just hard-coded")
    #[arg(long, value_parser = LENGTH, add = LENGTH, allow_negative_numbers = true)]
    pub near: Option<f32>,
    /// Fix far for every face instead of fitting it: too small clips casters, and their shadows vanish (P6)
    #[arg(long, value_parser = LENGTH, add = LENGTH, allow_negative_numbers = true)]
    pub far: Option<f32>,
    /// Smallest near a fit may choose, in scene units (depth precision falls as near shrinks)
    #[arg(long, default_value_t = 0.05, value_parser = LENGTH, add = LENGTH, allow_negative_numbers = true)]
    pub near_floor: f32,
    /// Slope-scaled depth bias: glPolygonOffset's factor (against acne on sloped receivers)
    #[arg(long, default_value_t = 2.0, value_parser = BIAS_SLOPE, add = BIAS_SLOPE, allow_negative_numbers = true)]
    pub bias_slope: f32,
    /// Constant depth bias: glPolygonOffset's units, in steps of the depth buffer
    #[arg(long, default_value_t = 8.0, value_parser = BIAS_CONSTANT, add = BIAS_CONSTANT, allow_negative_numbers = true)]
    pub bias_constant: f32,
    /// Filter the shadow sampler with GL_LINEAR: hardware 2x2 PCF (F5) instead of one nearest texel
    #[arg(long)]
    pub hardware_pcf: bool,
    /// Per-face culling: draw in each face's pass only the objects whose bounds touch that face's frustum (P1 draws everything six times; false shows that)
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set, value_name = "BOOL")]
    pub cull_faces: bool,
}

pub struct PointShadows {
    gl: Gl,
    params: PointShadowParams,
    light: Vec3,
    faces: [CubeFace; 6],
    cube: Texture,
    framebuffer: Framebuffer,
    shadow_program: Program,
    main_program: MainProgram,
    /// Each object's bounds, for per-face culling.
    object_bounds: Vec<crate::scene::Aabb>,
    /// Objects drawn per face in the last frame (with culling on).
    drawn: usize,
}

impl TechniqueBuild for PointShadows {
    type Params = PointShadowParams;
    const INFO: TechniqueInfo = INFO;

    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: PointShadowParams) -> anyhow::Result<Self> {
        let Light::Point { position: light } = light else {
            anyhow::bail!("point_shadows needs a point light (--light-pos), not a directional one");
        };
        let size = params.shadow_size as i32;
        if size > gpu.info.max_cube_map_size {
            anyhow::bail!(
                "--shadow-size {size} exceeds this driver's GL_MAX_CUBE_MAP_TEXTURE_SIZE ({})",
                gpu.info.max_cube_map_size
            );
        }
        let faces = fit_faces(scene, light, &params)?;
        let gl = &gpu.gl;
        // Six faces and the cube cross's readback, which reads one face at a time (an 8192²
        // cube is 1.5 GiB of depth alone).
        crate::gl::reserve(
            (size as u64).pow(2) * (6 * 4 + super::readback_bytes(glow::DEPTH_COMPONENT24)),
            &format!("--shadow-size {size}: a cube map of six {size}² faces and a face's readback"),
        )?;

        // The cube map, allocated face by face with glTexImage2D (P3), compared in hardware.
        let cube = Texture::new_cube(gl, glow::DEPTH_COMPONENT24, size);
        cube.set_compare(true);
        let filter = if params.hardware_pcf { glow::LINEAR } else { glow::NEAREST };
        cube.set_filter(filter, filter);

        // One framebuffer; each pass attaches its face. Check that every face is complete now.
        let mut builder = Framebuffer::builder(gl, size, size);
        for face in 1..6 {
            builder = builder.depth_target(glow::TEXTURE_CUBE_MAP_POSITIVE_X + face, &cube);
            builder.status()?;
        }
        let framebuffer = builder.depth_target(glow::TEXTURE_CUBE_MAP_POSITIVE_X, &cube).build()?;

        let (shadow_program, main_program) = if params.hardware_pcf {
            let defines = [("DISTANCE", "1".to_string())];
            (
                shader::program(gl, "point_shadows/distance.vert", "point_shadows/distance.frag", &[])?,
                MainProgram::new(gl, "common/scene.vert", "point_shadows/main.frag", &defines)?,
            )
        } else {
            (
                shader::program(gl, "common/depth.vert", "common/depth.frag", &[])?,
                MainProgram::new(gl, "common/scene.vert", "point_shadows/main.frag", &[])?,
            )
        };
        Ok(PointShadows {
            gl: gl.clone(),
            shadow_program,
            main_program,
            object_bounds: scene.meshes.iter().map(crate::scene::Mesh::bounds).collect(),
            drawn: 0,
            params,
            light,
            faces,
            cube,
            framebuffer,
        })
    }

    fn idle_flags(p: &PointShadowParams, _light: &Light) -> Vec<super::IdleFlag> {
        let mut idle = super::idle_when(p.near.is_some(), &["near_floor"], || {
            "it bounds the fitted near plane and --near fixes near; give one of them".to_string()
        });
        idle.extend(super::idle_when(p.far.is_some(), &["fit"], || {
            "it chooses what each face's far plane is fitted to (the scene's box or its vertices), and --far fixes far; give one of them".to_string()
        }));
        idle
    }
}

/// The largest far/near a face may have (measured, see `fit_faces`).
const MAX_DEPTH_RATIO: f32 = 1e5;

/// P6/P7 with the flags' overrides.
fn fit_faces(scene: &Scene, light: Vec3, p: &PointShadowParams) -> anyhow::Result<[CubeFace; 6]> {
    let points: Vec<Vec3> = match p.fit {
        FitPoints::Bounds => scene.bounds.corners().to_vec(),
        FitPoints::Vertices => scene.vertices().collect(),
    };
    let near =
        p.near.unwrap_or_else(|| near_from_distance(distance_to_triangles(light, scene.triangles()), p.near_floor));
    let mut faces = fit_point_faces(light, &points, near);
    // Issue 28, item 8: near past everything silently became far = 2·near (no shadow at
    // all), and a near 1e5 times under far left the depth buffer no steps for the scene
    // (measured on the default stage, far 8.3: near 1e-4 scored 0.47% wrong, 1e-5 6.2%).
    let flag = if p.near.is_some() { "--near" } else { "--near-floor" };
    // The deepest any point lies in any face: its largest coordinate from the light.
    let reach = points.iter().map(|v| (*v - light).abs().max_element()).fold(0.0f32, f32::max);
    if near >= reach {
        anyhow::bail!("{flag} {near} puts every face's near plane past the whole scene (at most {reach:.3} from the light): give less than {reach:.3}");
    }
    let far_max = faces.iter().map(|f| f.far).fold(0.0f32, f32::max);
    if far_max / near > MAX_DEPTH_RATIO {
        anyhow::bail!("{flag} {near} is {:.1e} times nearer than the faces' far plane ({far_max:.3}), past the {MAX_DEPTH_RATIO:e} at which the depth map still tells the scene's depths apart: give at least {:.3e}", far_max / near, far_max / MAX_DEPTH_RATIO);
    }
    if let Some(far) = p.far {
        if far <= near {
            anyhow::bail!("--far {far} must be larger than near ({near})");
        }
        for f in &mut faces {
            f.far = far;
            f.projection = face_projection(f.near, far);
        }
    }
    Ok(faces)
}

impl Technique for PointShadows {
    fn light(&self) -> Light {
        Light::Point { position: self.light }
    }

    // -----------------------------------------------------------------------------------------
    // Shadow pass: six passes, one per face, each drawing the whole scene (P1, P3)
    // -----------------------------------------------------------------------------------------
    fn render_shadows(&mut self, frame: &Frame, timings: &mut Timings) {
        let gl = &self.gl;
        let drawn = timings.time(frame.gpu, "shadow", || unsafe {
            let bias = RenderState::SCENE.with_polygon_offset(self.params.bias_slope, self.params.bias_constant);
            self.framebuffer.begin(bias);
            self.shadow_program.bind();
            if self.params.hardware_pcf {
                self.shadow_program.set_vec3("uLightPos", self.light);
                self.shadow_program.set_f32("uFar", self.shared_far());
                self.shadow_program.set_f32("uBiasSlope", self.params.bias_slope);
                self.shadow_program.set_f32("uBiasConstant", self.params.bias_constant);
            }
            let mut drawn = 0;
            for f in &self.faces {
                self.framebuffer.attach_2d(
                    glow::DEPTH_ATTACHMENT,
                    glow::TEXTURE_CUBE_MAP_POSITIVE_X + f.face as u32,
                    &self.cube,
                );
                gl.clear(glow::DEPTH_BUFFER_BIT);
                let vp = f.view_projection();
                self.shadow_program.set_mat4("uViewProjection", &vp);
                if self.params.cull_faces && frame.mesh.ranges.len() == self.object_bounds.len() {
                    for (i, b) in self.object_bounds.iter().enumerate() {
                        if touches_frustum(&vp, b) {
                            frame.mesh.draw_object(i);
                            drawn += 1;
                        }
                    }
                } else {
                    frame.mesh.draw();
                    drawn += self.object_bounds.len();
                }
            }
            drawn
        });
        self.drawn = drawn;
    }

    // -----------------------------------------------------------------------------------------
    // Main pass: samplerCubeShadow with each face's own near/far
    // -----------------------------------------------------------------------------------------
    /// Filtering across the cube's faces, so a PCF tap near a face edge reads its neighbour.
    fn main_state(&self) -> RenderState {
        RenderState::SCENE.with_seamless_cube_map()
    }

    fn bind_main(&self, _frame: &Frame, outputs: Outputs) -> &Program {
        let p = self.main_program.bind(outputs);
        p.set_texture("uShadowCube", &self.cube);
        p.set_vec3("uLightPos", self.light);
        let near_far: Vec<Vec2> = self.faces.iter().map(|f| Vec2::new(f.near, f.far)).collect();
        p.set_vec2_array("uFaceNearFar[0]", &near_far);
        if self.params.hardware_pcf {
            p.set_f32("uFar", self.shared_far());
        }
        p
    }

    // -----------------------------------------------------------------------------------------
    // Debug view: the six faces unrolled in a cross, linearised depth
    // -----------------------------------------------------------------------------------------
    fn debug_images(&self, _frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        Ok(vec![("cube_cross.png".into(), self.cube_cross())])
    }

    fn shadow_maps(&self) -> Vec<MapInfo> {
        vec![MapInfo::of("cube", &self.cube, self.cube.layers)]
    }

    fn report(&self) -> serde_json::Value {
        let faces: Vec<_> = self
            .faces
            .iter()
            .map(|f| {
                serde_json::json!({
                    "face": FACES[f.face].name,
                    "target": format!("GL_TEXTURE_CUBE_MAP_{}", ["POSITIVE_X", "NEGATIVE_X", "POSITIVE_Y", "NEGATIVE_Y", "POSITIVE_Z", "NEGATIVE_Z"][f.face]),
                    "near": f.near,
                    "far": f.far,
                    "view": mat4_json(&f.view),
                    "projection": mat4_json(&f.projection),
                })
            })
            .collect();
        serde_json::json!({
            "params": self.params,
            "light": { "kind": "point", "position": self.light.to_array(), "faces": faces },
            "objects_drawn_in_six_faces": self.drawn,
        })
    }

    fn shadow_floor(&self) -> Option<(i32, Vec<Mat4>)> {
        Some((self.cube.width, self.faces.iter().map(CubeFace::view_projection).collect()))
    }
}

/// Whether the box `b` may touch the frustum of `view_projection`: false only when all its
/// corners lie outside one and the same clip plane (conservative, as culling must be).
fn touches_frustum(view_projection: &Mat4, b: &crate::scene::Aabb) -> bool {
    let clip: Vec<glam::Vec4> = b.corners().iter().map(|c| *view_projection * c.extend(1.0)).collect();
    let outside = |f: &dyn Fn(&glam::Vec4) -> bool| clip.iter().all(f);
    !(outside(&|c| c.x < -c.w)
        || outside(&|c| c.x > c.w)
        || outside(&|c| c.y < -c.w)
        || outside(&|c| c.y > c.w)
        || outside(&|c| c.z < -c.w)
        || outside(&|c| c.z > c.w))
}

impl PointShadows {
    /// The cube map and the light it was rendered from (PCSS reads it raw: with
    /// `--hardware-pcf` every face holds distance / [`PointShadows::shared_far`]).
    pub fn cube(&self) -> (&Texture, Vec3) {
        (&self.cube, self.light)
    }

    /// The one far of stored distances (`--hardware-pcf`): the largest face far, times √3
    /// because a face's far is along its axis and its corners lie up to √3 times further.
    pub fn shared_far(&self) -> f32 {
        self.faces.iter().map(|f| f.far).fold(0.0, f32::max) * 3f32.sqrt()
    }

    /// The usual cross: +Y above +Z, then -X +Z +X -Z, -Y below. Each face is shown in GL's
    /// row order (t = 0 at the top), in which the cross's shared edges meet. Depth is the
    /// linear distance along each face's axis (with --hardware-pcf: the stored distance to the light), black at the nearest and white at the farthest
    /// texel drawn in any face; texels nothing was drawn into (still at the clear depth 1.0)
    /// are blue.
    fn cube_cross(&self) -> image::RgbaImage {
        let tile = self.cube.width.min(256) as u32;
        let step = (self.cube.width as u32 / tile).max(1);
        let w = self.cube.width as u32;
        let linear: Vec<Vec<Option<f32>>> = (0..6)
            .map(|f| {
                let depth = read_texture_depth(&self.gl, &self.cube, glow::TEXTURE_CUBE_MAP_POSITIVE_X + f as u32);
                let (n, far) = (self.faces[f].near, self.faces[f].far);
                let shared_far = self.shared_far();
                (0..tile * tile)
                    .map(|i| {
                        let d = depth[((i / tile) * step * w + (i % tile) * step) as usize];
                        let linear = if self.params.hardware_pcf {
                            d * shared_far
                        } else {
                            2.0 * far * n / (far + n - (2.0 * d - 1.0) * (far - n))
                        };
                        (d < 1.0).then_some(linear)
                    })
                    .collect()
            })
            .collect();
        let (lo, hi) =
            linear.iter().flatten().flatten().fold((f32::INFINITY, 0.0f32), |(a, b), &z| (a.min(z), b.max(z)));
        let mut tiles: Vec<Option<Tile>> = (0..12).map(|_| None).collect();
        for (f, cell) in [(0usize, 6usize), (1, 4), (2, 1), (3, 9), (4, 5), (5, 7)] {
            let image = image::RgbaImage::from_fn(tile, tile, |x, y| match linear[f][(y * tile + x) as usize] {
                None => image::Rgba([70, 90, 140, 255]),
                Some(z) => {
                    let g = ((z - lo) / (hi - lo).max(1e-6) * 255.0).clamp(0.0, 255.0) as u8;
                    image::Rgba([g, g, g, 255])
                }
            });
            tiles[cell] = Some(Tile { image, label: FACES[f].name.to_string() });
        }
        grid(tiles, 4, image::Rgba([40, 40, 48, 255]))
    }
}
