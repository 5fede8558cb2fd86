//! The lecture's claims as experiments: one function per slide point, each returning a
//! [`Finding`] — the numbers it measured, the verdict and the threshold that judged it, and
//! the pictures that show it. The `lecture` page calls these functions and the test suite
//! calls the same ones, so the page and the suite cannot disagree.
//!
//! A claim "holds" when the measurement passes the claim's own threshold, stated in
//! `judged_by`; a point that defines rather than claims is a [`Verdict::Definition`] and
//! shows its picture.

use std::any::Any;
use std::cell::RefCell;
use std::collections::HashMap;
use std::rc::Rc;

use anyhow::Context as _;
use glam::Vec3;
use image::RgbaImage;

use crate::context::Backend;
use crate::gl::Gpu;
use crate::projection::{cube, fit_point_faces};
use crate::reference::{LightModel, Receivers};
use crate::scene::{Camera, Light, LoadOptions, MeshBuilder, Scene};
use crate::techniques::vsm::{contact_region, region_error, stacked_region, RegionError};
use crate::techniques::{default_params, entry, Technique, TechniqueBuild};

use super::renderer::Renderer;
use super::scenarios;

/// What a slide point turned out to be.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Holds,
    DoesNotHold,
    /// A definition: shown, not judged.
    Definition,
}

impl Verdict {
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::DoesNotHold => "does not hold",
            Verdict::Definition => "definition",
        }
    }
}

/// One picture of a finding: its file name in the page's folder and its caption.
pub struct Picture {
    pub file: String,
    pub caption: String,
    pub image: RgbaImage,
}

/// What one experiment found.
pub struct Finding {
    pub verdict: Verdict,
    /// The number and the threshold the verdict was judged by, in one sentence.
    pub judged_by: String,
    /// Everything measured, in order: (what, value).
    pub numbers: Vec<(String, f64)>,
    pub pictures: Vec<Picture>,
    /// GL errors the experiment's frames raised (KHR_debug and glGetError).
    pub gl_errors: usize,
}

impl Finding {
    /// Judged: holds when `holds`, by the sentence `judged_by`.
    pub fn judged(holds: bool, judged_by: impl Into<String>) -> Finding {
        let verdict = if holds { Verdict::Holds } else { Verdict::DoesNotHold };
        Finding { verdict, judged_by: judged_by.into(), numbers: Vec::new(), pictures: Vec::new(), gl_errors: 0 }
    }

    pub fn definition(what: impl Into<String>) -> Finding {
        Finding { verdict: Verdict::Definition, ..Finding::judged(true, what) }
    }

    pub fn number(mut self, what: &str, value: f64) -> Finding {
        self.numbers.push((what.to_string(), value));
        self
    }

    pub fn picture(mut self, file: &str, caption: &str, image: RgbaImage) -> Finding {
        self.pictures.push(Picture { file: file.to_string(), caption: caption.to_string(), image });
        self
    }

    /// The number recorded as `what` (the tests read them; panics on a name never recorded).
    pub fn value(&self, what: &str) -> f64 {
        self.numbers.iter().find(|(w, _)| w == what).map(|n| n.1).unwrap_or_else(|| panic!("no number '{what}'"))
    }

    pub fn holds(&self) -> bool {
        self.verdict == Verdict::Holds
    }
}

/// Where the experiments run: one GL context for all of them, and what two claims measure
/// in common (a render both judge) kept for the second.
pub struct Lab {
    pub gpu: Rc<Gpu>,
    memo: RefCell<HashMap<&'static str, Rc<dyn Any>>>,
}

impl Lab {
    pub fn new(backend: Backend) -> anyhow::Result<Lab> {
        Ok(Lab { gpu: Rc::new(Gpu::headless(backend, None)?), memo: RefCell::default() })
    }

    /// GL errors raised so far on the lab's context.
    pub fn errors(&self) -> usize {
        self.gpu.errors().len()
    }

    /// `f`'s result, computed once per lab under `key`.
    fn memo<T: Clone + 'static>(&self, key: &'static str, f: impl FnOnce() -> anyhow::Result<T>) -> anyhow::Result<T> {
        if let Some(v) = self.memo.borrow().get(key).and_then(|v| v.downcast_ref::<T>()) {
            return Ok(v.clone());
        }
        let v = f()?;
        self.memo.borrow_mut().insert(key, Rc::new(v.clone()));
        Ok(v)
    }

    /// Registry entry `name` with `extra` flags on `scene` (its default light unless
    /// `light`), one frame at `size`.
    pub fn entry(
        &self,
        name: &str,
        scene: Scene,
        light: Option<Light>,
        size: (u32, u32),
        extra: &[&str],
    ) -> anyhow::Result<Renderer> {
        let e = entry(name).with_context(|| format!("no registry entry {name}"))?;
        let extra: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
        let mut r = Renderer::new(self.gpu.clone(), scene, size, |gpu, scene| e.build(gpu, scene, light, &extra))?;
        r.render_frame();
        Ok(r)
    }

    /// Technique `T` built from `params` on `scene` (its default light unless `light`), one
    /// frame at `size`.
    pub fn build<T: TechniqueBuild>(
        &self,
        scene: Scene,
        light: Option<Light>,
        size: (u32, u32),
        params: T::Params,
    ) -> anyhow::Result<Renderer> {
        let light = light.unwrap_or_else(|| T::default_light(&scene));
        let mut r = Renderer::new(self.gpu.clone(), scene, size, |gpu, scene| {
            Ok(Box::new(T::new(gpu, scene, light, params)?) as Box<dyn Technique>)
        })?;
        r.render_frame();
        Ok(r)
    }

    /// A scenario's grid (compare --scenario) at 640x360.
    fn scenario_grid(&self, name: &str) -> anyhow::Result<RgbaImage> {
        Ok(scenarios::scenario(name)?.run(&self.gpu, (640, 360), 1)?.grid)
    }
}

/// The stage called `name`.
pub fn stage(name: &str) -> anyhow::Result<Scene> {
    Ok(Scene::load(name, LoadOptions::default())?)
}

/// The debug image `file` of the technique `r` renders.
fn debug_image(r: &Renderer, file: &str) -> anyhow::Result<RgbaImage> {
    let images = r.technique.debug_images(&r.frame())?;
    images.into_iter().find(|(f, _)| f == file).map(|(_, i)| i).with_context(|| format!("no debug image {file}"))
}

/// The frame's error against the hard truth on the receivers `region` picks.
fn region_error_in(r: &Renderer, region: impl FnOnce(&Scene, &Receivers) -> Vec<bool>) -> anyhow::Result<RegionError> {
    let truth = r.reference(LightModel::Hard)?;
    let receivers = r.main_pass.receivers(&r.view);
    let region = region(&r.scene, &receivers);
    Ok(region_error(&r.main_pass.visibility(), &truth.reference, &region))
}

/// V9's region: the frame's error under the default stage's stacked occluders (refused when
/// they are not in the scene).
pub fn stacked_bleeding(r: &Renderer) -> anyhow::Result<RegionError> {
    let receivers = r.main_pass.receivers(&r.view);
    let region =
        stacked_region(&r.scene, &receivers, r.scene.light_dir).context("the scene has no stacked occluders")?;
    region_error_in(r, |_, _| region)
}

/// `technique`'s shadow passes alone, on `scene` seen by its camera at 320x180.
fn shadow_passes_alone(lab: &Lab, scene: &Scene, technique: &mut impl Technique) -> anyhow::Result<()> {
    on_stage(lab, scene, (320, 180), |frame| {
        technique.render_shadows(frame, &mut crate::report::Timings::default());
        Ok(())
    })
}

/// A technique's own passes, outside a [`Renderer`]: `scene` uploaded and seen by its camera
/// at `width`×`height`, for experiments that run the shadow passes alone and read the maps.
fn on_stage<R>(
    lab: &Lab,
    scene: &Scene,
    (width, height): (i32, i32),
    f: impl FnOnce(&crate::techniques::Frame) -> anyhow::Result<R>,
) -> anyhow::Result<R> {
    let view = crate::scene::View::new(scene.camera, width, height);
    let mesh = scene.upload(&lab.gpu.gl);
    f(&crate::techniques::Frame { gpu: &lab.gpu, scene, mesh: &mesh, view: &view })
}

/// Runs claim `f` in `lab` and counts the GL errors it raised.
pub fn run(lab: &Lab, f: fn(&Lab) -> anyhow::Result<Finding>) -> anyhow::Result<Finding> {
    let before = lab.errors();
    let mut finding = f(lab)?;
    finding.gl_errors = lab.errors() - before;
    Ok(finding)
}

// ---------------------------------------------------------------------------------------
// P. Point light: the cubemap's six projections.

/// P1–P3: the six faces, drawn into the GL targets in turn (definitions, shown).
pub fn point_faces(lab: &Lab) -> anyhow::Result<Finding> {
    let r = lab.entry("point_shadows", stage("default")?, None, (640, 360), &["--shadow-size", "256"])?;
    Ok(Finding::definition(
        "six perspective projections, one per face, drawn in six passes into GL_TEXTURE_CUBE_MAP_POSITIVE_X + i",
    )
    .number("faces", cube::FACES.len() as f64)
    .picture(
        "cube_cross.png",
        "the six faces of the cube shadow map, unfolded (+X, -X, +Y, -Y, +Z, -Z)",
        debug_image(&r, "cube_cross.png")?,
    )
    .picture("point_shadows.png", "the default stage lit by the point light", r.main_pass.lit()))
}

/// A direction's (face, s, t) through a face's view-projection: where that face's camera
/// puts it, in [0, 1]².
fn through_face(vp: glam::Mat4, d: Vec3) -> (f32, f32) {
    let c = vp.project_point3(d);
    (c.x * 0.5 + 0.5, c.y * 0.5 + 0.5)
}

/// P4: each face's camera must be turned to GL's table. Measured on the CPU for random
/// directions: the face camera's (s, t) against GL's cube lookup, for the project's face
/// cameras and for the unrotated ones (a look-at with up = +Y, +Z for the ±Y faces); and on
/// the GPU, the directions a cube map written through the project's cameras returns.
pub fn p4_face_rotation(lab: &Lab) -> anyhow::Result<Finding> {
    let proj = cube::face_projection(0.1, 10.0);
    let mut lcg = crate::scene::Lcg32(777);
    let mut rand = || lcg.uniform() * 2.0 - 1.0;
    let (mut worst_ours, mut wrong_naive, mut n) = (0.0f32, 0usize, 0usize);
    for _ in 0..6000 {
        let d = Vec3::new(rand(), rand(), rand()).normalize_or(Vec3::X);
        let (face, s, t) = cube::gl_cube_lookup(d);
        let ours = through_face(proj * cube::face_view(Vec3::ZERO, face), d);
        worst_ours = worst_ours.max((ours.0 - s).abs().max((ours.1 - t).abs()));
        let axis = cube::FACES[face].forward;
        let up = if axis.y.abs() > 0.5 { Vec3::Z } else { Vec3::Y };
        let naive = through_face(proj * glam::camera::rh::view::look_at_mat4(Vec3::ZERO, axis, up), d);
        if (naive.0 - s).abs().max((naive.1 - t).abs()) > 0.01 {
            wrong_naive += 1;
        }
        n += 1;
    }
    let gpu_worst = cube_directions_worst_error(&lab.gpu)?;
    let naive_pct = 100.0 * wrong_naive as f64 / n as f64;
    Ok(Finding::judged(
        worst_ours < 1e-4 && gpu_worst < 2.0 && naive_pct > 50.0,
        format!("with GL's rotations the face cameras put every direction where GL samples it (worst {worst_ours:.1e} in s, t on the CPU; {gpu_worst:.2} deg on the GPU, under a texel's 1.8 deg); unrotated, {naive_pct:.0}% of directions land elsewhere (holds if under 1e-4 and 2 deg, and over half wrong unrotated)"),
    )
    .number("worst (s, t) error, rotated", worst_ours as f64)
    .number("worst direction error on the GPU (deg)", gpu_worst as f64)
    .number("% of directions misplaced, unrotated", naive_pct))
}

/// Writes each texel's direction into a cube map through the face cameras and reads 1024
/// random directions back through GL's sampler: the worst angle between asked and stored.
pub fn cube_directions_worst_error(gpu: &Gpu) -> anyhow::Result<f32> {
    use crate::gl::{read_rgba_f32, Framebuffer, FullscreenTriangle, RenderState, Texture};
    let gl = &gpu.gl;
    const SIZE: i32 = 64;
    let light = Vec3::new(0.7, 2.0, -1.3);
    let faces = fit_point_faces(light, &[light + Vec3::splat(5.0)], 0.1);
    let cube = Texture::new_cube(gl, glow::RGBA32F, SIZE);
    let write = crate::shader::program(gl, "common/fullscreen.vert", "test/cube_direction.frag", &[])?;
    let triangle = FullscreenTriangle::new(gl);
    write.bind();
    write.set_vec3("uLightPos", light);
    for f in &faces {
        let fb = Framebuffer::builder(gl, SIZE, SIZE)
            .color_target(glow::TEXTURE_CUBE_MAP_POSITIVE_X + f.face as u32, &cube)
            .build()?;
        fb.begin(RenderState::FULLSCREEN);
        write.set_mat4("uInverseViewProjection", &f.view_projection().inverse());
        triangle.draw();
    }
    let target = Texture::new_2d(gl, glow::RGBA32F, 64, 1);
    let fb = Framebuffer::builder(gl, 64, 1).color(&target).build()?;
    let read = crate::shader::program(gl, "common/fullscreen.vert", "test/sample_cube.frag", &[])?;
    let mut lcg = crate::scene::Lcg32(12345);
    let mut rand = || lcg.uniform() * 2.0 - 1.0;
    let mut worst: f32 = 0.0;
    for batch in 0..16 {
        let dirs: Vec<Vec3> = (0..64)
            .map(|i| {
                if batch == 0 && i < 6 {
                    // Near each axis, where a wrong rotation shows first.
                    [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z][i] * 0.9 + Vec3::new(0.05, 0.08, 0.11)
                } else {
                    Vec3::new(rand(), rand(), rand()).normalize_or(Vec3::X)
                }
            })
            .collect();
        fb.begin(RenderState::FULLSCREEN.with_seamless_cube_map());
        read.bind();
        read.set_texture("uCube", &cube);
        read.set_vec3_array("uDirections[0]", &dirs);
        triangle.draw();
        let got = read_rgba_f32(gl, &fb, 0);
        for (i, d) in dirs.iter().enumerate() {
            let g = Vec3::new(got[i * 4], got[i * 4 + 1], got[i * 4 + 2]);
            worst = worst.max(d.normalize().dot(g.normalize()).clamp(-1.0, 1.0).acos().to_degrees());
        }
    }
    Ok(worst)
}

/// P5: with a 90° field of view and aspect 1, the six frusta tile the sphere of directions:
/// every direction falls inside exactly one face (away from the shared edges).
pub fn p5_faces_tile_the_sphere(_lab: &Lab) -> anyhow::Result<Finding> {
    let proj = cube::face_projection(0.1, 10.0);
    let vps: Vec<glam::Mat4> = (0..6).map(|f| proj * cube::face_view(Vec3::ZERO, f)).collect();
    let mut lcg = crate::scene::Lcg32(99);
    let mut rand = || lcg.uniform() * 2.0 - 1.0;
    let (mut once, mut n) = (0, 0);
    for _ in 0..20000 {
        let d = Vec3::new(rand(), rand(), rand()).normalize_or(Vec3::X);
        // Off the edges by 0.1°: there two faces share the direction.
        let sorted = {
            let mut a = d.abs().to_array();
            a.sort_by(f32::total_cmp);
            a
        };
        if sorted[2] - sorted[1] < 0.002 {
            continue;
        }
        let inside = vps
            .iter()
            .filter(|vp| {
                let c = **vp * d.extend(1.0);
                c.w > 0.0 && c.x.abs() <= c.w && c.y.abs() <= c.w
            })
            .count();
        once += usize::from(inside == 1);
        n += 1;
    }
    let pct = 100.0 * once as f64 / n as f64;
    Ok(Finding::judged(
        pct == 100.0,
        format!("{pct:.2}% of {n} random directions fall in exactly one face's frustum (holds at 100%)"),
    )
    .number("% of directions in exactly one face", pct))
}

/// The default stage's vertices, and the point light's position.
fn point_stage() -> anyhow::Result<(Vec<Vec3>, Vec3, crate::scene::Aabb)> {
    let scene = stage("default")?;
    let points: Vec<Vec3> = scene.meshes.iter().flat_map(|m| m.positions.iter().copied()).collect();
    Ok((points, scene.point_light, scene.bounds))
}

/// P6: far = max over the vertices of |(V − C)·D| clips nothing, and nothing looser is
/// needed: no vertex lies beyond a face's far plane, and some vertex lies within 1% of it.
pub fn p6_far_from_the_vertices(_lab: &Lab) -> anyhow::Result<Finding> {
    let (points, light, _) = point_stage()?;
    let faces = fit_point_faces(light, &points, 0.05);
    let (mut beyond, mut tight_faces) = (0, 0);
    for f in &faces {
        let d = cube::FACES[f.face].forward;
        let depths: Vec<f32> = points
            .iter()
            .filter(|p| {
                // Only what the face sees: inside its 90° frustum.
                let v = **p - light;
                let along = v.dot(d);
                along > 0.0 && (v - d * along).abs().max_element() <= along
            })
            .map(|p| (*p - light).dot(d))
            .collect();
        beyond += depths.iter().filter(|z| **z > f.far).count();
        if depths.iter().any(|z| *z > f.far * 0.99 / (1.0 + cube::FAR_MARGIN)) {
            tight_faces += 1;
        }
    }
    Ok(Finding::judged(
        beyond == 0 && tight_faces > 0,
        format!("{beyond} of {} vertices beyond their face's far plane; on {tight_faces} of 6 faces a vertex lies within 1% of it (holds with none beyond and at least one face tight)", points.len()),
    )
    .number("vertices beyond far", beyond as f64)
    .number("faces with a vertex within 1% of far", tight_faces as f64))
}

/// P7: the 8 corners of the bounding box bound the same maximum from above: far from the
/// corners is never below far from the vertices (and how much looser it is).
pub fn p7_far_from_the_box(_lab: &Lab) -> anyhow::Result<Finding> {
    let (points, light, bounds) = point_stage()?;
    let corners: Vec<Vec3> = (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 == 0 { bounds.min.x } else { bounds.max.x },
                if i & 2 == 0 { bounds.min.y } else { bounds.max.y },
                if i & 4 == 0 { bounds.min.z } else { bounds.max.z },
            )
        })
        .collect();
    let (from_vertices, from_box) = (fit_point_faces(light, &points, 0.05), fit_point_faces(light, &corners, 0.05));
    let ratios: Vec<f32> = from_vertices.iter().zip(&from_box).map(|(v, b)| b.far / v.far).collect();
    let lowest = ratios.iter().copied().fold(f32::INFINITY, f32::min);
    let highest = ratios.iter().copied().fold(0.0f32, f32::max);
    Ok(Finding::judged(
        lowest >= 1.0,
        format!("far from the 8 corners / far from the {} vertices, per face: {lowest:.2}x to {highest:.2}x (holds if never below 1: the box clips nothing, it only wastes depth range)", points.len()),
    )
    .number("smallest far ratio (box / vertices)", lowest as f64)
    .number("largest far ratio (box / vertices)", highest as f64))
}

// ---------------------------------------------------------------------------------------
// D. Directional light: the orthographic fit.

/// Median screen pixels per shadow-map texel and the missing shadow (% of receivers) of one
/// fit, 1280x720, 1024² map.
#[derive(Clone, Copy)]
struct FitScore {
    density: f32,
    missing_pct: f64,
}

fn fits(lab: &Lab) -> anyhow::Result<[FitScore; 3]> {
    use crate::techniques::directional_shadows::{Axes, DirectionalShadowParams, DirectionalShadows, Fit, FitParams};
    lab.memo("fits", || {
        let score = |fit, axes| -> anyhow::Result<FitScore> {
            let d: DirectionalShadowParams = default_params();
            let p = DirectionalShadowParams {
                fit: FitParams { fit, axes, snap: false, ..d.fit.clone() },
                shadow_size: 1024,
                ..d
            };
            let r = lab.build::<DirectionalShadows>(stage("default")?, None, (1280, 720), p)?;
            let density = r.main_pass.texel_density().context("texel density")?.0;
            Ok(FitScore { density, missing_pct: r.reference(LightModel::Hard)?.metrics.missing_shadow_pct })
        };
        Ok([score(Fit::Scene, Axes::Any)?, score(Fit::Visible, Axes::Any)?, score(Fit::Visible, Axes::Tight)?])
    })
}

/// D1, D2, D4: the orthographic light camera and the fit from the scene's bounding box
/// (definitions, shown: the light's view and the fits drawn over the stage).
pub fn d_light_camera(lab: &Lab) -> anyhow::Result<Finding> {
    let r = lab.entry("directional_shadows:visible", stage("default")?, None, (640, 360), &[])?;
    Ok(Finding::definition("one orthographic projection: a centre C and axes X, Y, Z with Z towards the light")
        .picture("shadow_map.png", "the light's view: the directional shadow map", debug_image(&r, "shadow_map.png")?)
        .picture(
            "fits.png",
            "the fits seen from the light: the scene's box (D4) against the visible receivers and their casters (D6)",
            debug_image(&r, "fits.png")?,
        ))
}

/// D3, D7: choosing X and Y along the minimum-area rectangle gives no fewer texels per
/// screen pixel than the fixed pair.
pub fn d7_tight_axes(lab: &Lab) -> anyhow::Result<Finding> {
    let [_, visible, tight] = fits(lab)?;
    Ok(Finding::judged(
        tight.density < visible.density,
        format!("median screen pixels per texel: visible fit with fixed axes {:.3}, with the tight axes {:.3} (holds if the tight axes give fewer pixels per texel: smaller texels)", visible.density, tight.density),
    )
    .number("px per texel, fixed axes", visible.density as f64)
    .number("px per texel, tight axes", tight.density as f64))
}

/// D5: the scene's bounding box is too conservative: fitting the visible receivers and
/// their casters gives smaller texels.
pub fn d5_scene_fit_is_conservative(lab: &Lab) -> anyhow::Result<Finding> {
    let [scene, visible, _] = fits(lab)?;
    let gain = scene.density / visible.density;
    Ok(Finding::judged(
        gain > 1.0,
        format!("median screen pixels per texel: scene box {:.3}, visible fit {:.3}, {gain:.2}x (holds if the box's texels are larger)", scene.density, visible.density),
    )
    .number("px per texel, scene box", scene.density as f64)
    .number("px per texel, visible fit", visible.density as f64))
}

/// D6: the fit to what the camera sees and what can shadow it loses no shadow: its missing
/// shadow against the ray-traced truth is no worse than the whole scene's fit.
pub fn d6_visible_fit_keeps_the_casters(lab: &Lab) -> anyhow::Result<Finding> {
    let [scene, visible, _] = fits(lab)?;
    Ok(Finding::judged(
        visible.missing_pct <= scene.missing_pct + 0.01,
        format!("missing shadow against the ray-traced truth: scene box {:.3}% of receivers, visible fit {:.3}% (holds if the visible fit misses no more, within 0.01 points)", scene.missing_pct, visible.missing_pct),
    )
    .number("missing shadow %, scene box", scene.missing_pct)
    .number("missing shadow %, visible fit", visible.missing_pct))
}

// ---------------------------------------------------------------------------------------
// F. Pixelation and filtering.

/// F1: the staircase, worse on a larger scene: fitting the whole scene, a texel of the
/// street covers more screen pixels than one of the default stage (1024² map, 640x360).
pub fn f1_texels_grow_with_the_scene(lab: &Lab) -> anyhow::Result<Finding> {
    let density = |name: &str| -> anyhow::Result<f32> {
        let r = lab.entry("directional_shadows:scene", stage(name)?, None, (640, 360), &[])?;
        Ok(r.main_pass.texel_density().context("texel density")?.0)
    };
    let (small, large) = (density("default")?, density("large")?);
    Ok(Finding::judged(
        large > small,
        format!("median screen pixels per texel with the whole scene fitted: default stage {small:.2}, the street {large:.2} (holds if the larger scene's texels cover more pixels)"),
    )
    .number("px per texel, default stage", small as f64)
    .number("px per texel, street", large as f64)
    .picture("aliasing.png", "compare --scenario aliasing: long shadows far from the camera, the crop magnified (red: false shadow, blue: missing)", lab.scenario_grid("aliasing")?))
}

/// F2: moving the projection by whole texels stops the shadows crawling as the camera
/// orbits (8 frames, 320x180, 512² map): per frame, the shadow factor seen from a fixed
/// observer changes nowhere with snapping and somewhere without.
pub fn f2_snapping(lab: &Lab) -> anyhow::Result<Finding> {
    use crate::techniques::directional_shadows::{Axes, DirectionalShadowParams, DirectionalShadows, Fit, FitParams};
    let shimmer = |snap| -> anyhow::Result<(Vec<f64>, usize)> {
        let d: DirectionalShadowParams = default_params();
        let p = DirectionalShadowParams {
            fit: FitParams { fit: Fit::Visible, axes: Axes::Any, snap, ..d.fit.clone() },
            shadow_size: 512,
            ..d
        };
        let light = DirectionalShadows::default_light(&stage("default")?);
        let mut r = Renderer::new(lab.gpu.clone(), stage("default")?, (320, 180), |gpu, scene| {
            Ok(Box::new(DirectionalShadows::new(gpu, scene, light, p)?) as Box<dyn Technique>)
        })?;
        r.set_path(crate::scene::CameraPath::Orbit, 8)?;
        for _ in 0..8 {
            r.render_frame();
        }
        let compared = r.shimmer_pixels().map_or(0, |c| c.iter().copied().min().unwrap_or(0));
        Ok((r.shimmer().unwrap_or_default().to_vec(), compared))
    };
    let ((snapped, n1), (free, n2)) = (shimmer(true)?, shimmer(false)?);
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    Ok(Finding::judged(
        snapped.len() == 7 && max(&snapped) == 0.0 && max(&free) > 0.0 && n1.min(n2) > 20_000,
        format!("largest per-frame change of the shadows over a 7-step orbit: {:.4} snapped, {:.4} free, over at least {} pixels (holds if snapped shadows never change and free ones do)", max(&snapped), max(&free), n1.min(n2)),
    )
    .number("largest shimmer, snapped", max(&snapped))
    .number("largest shimmer, free", max(&free))
    .number("frames compared", snapped.len() as f64))
}

/// F3: smoothing the shadow test hides the texels: a wider PCF grid widens the penumbra
/// (pixels strictly between lit and shadowed, 320x180) at every step N = 1, 3, 5, 7, 9.
pub fn f3_smoothing_widens_the_penumbra(lab: &Lab) -> anyhow::Result<Finding> {
    let mut penumbra = Vec::new();
    for n in [1, 3, 5, 7, 9] {
        let r = lab.entry(
            "pcf:grid",
            stage("default")?,
            None,
            (320, 180),
            &["--kernel", &n.to_string(), "--shadow-size", "256"],
        )?;
        penumbra.push(r.main_pass.visibility().iter().filter(|v| **v > 0.02 && **v < 0.98).count());
    }
    let r = lab.entry("pcf:hardware", stage("default")?, None, (640, 360), &[])?;
    let mut f = Finding::judged(
        penumbra.windows(2).all(|w| w[1] > w[0]),
        format!("penumbra pixels for N = 1, 3, 5, 7, 9: {penumbra:?} (holds if it widens at every step)"),
    );
    for (n, p) in [1, 3, 5, 7, 9].iter().zip(&penumbra) {
        f = f.number(&format!("penumbra pixels, {n}x{n}"), *p as f64);
    }
    Ok(f.picture(
        "filters.png",
        "one shadow edge zoomed: nearest (the staircase), the filtered depth, 2x2 hardware PCF and N x N grids",
        debug_image(&r, "filters.png")?,
    ))
}

/// F4: filtering the depth map itself is worse than filtering the compare (1280x720):
/// more mismatch and more false shadow than hardware PCF.
pub fn f4_filtering_depth_is_pointless(lab: &Lab) -> anyhow::Result<Finding> {
    let score = |name: &str| -> anyhow::Result<crate::reference::VisibilityMetrics> {
        Ok(lab.entry(name, stage("default")?, None, (1280, 720), &[])?.reference(LightModel::Hard)?.metrics)
    };
    let (linear, hardware) = (score("pcf:linear-depth")?, score("pcf:hardware")?);
    Ok(Finding::judged(
        linear.mismatch_pct > hardware.mismatch_pct && linear.false_shadow_pct > hardware.false_shadow_pct,
        format!("mismatch against the ray-traced truth: linearly filtered depth {:.3}% (false shadow {:.3}%), hardware PCF {:.3}% ({:.3}%) (holds if filtering the depth is worse on both)", linear.mismatch_pct, linear.false_shadow_pct, hardware.mismatch_pct, hardware.false_shadow_pct),
    )
    .number("mismatch %, linear depth", linear.mismatch_pct)
    .number("false shadow %, linear depth", linear.false_shadow_pct)
    .number("mismatch %, hardware PCF", hardware.mismatch_pct)
    .number("false shadow %, hardware PCF", hardware.false_shadow_pct))
}

/// What sampling the shadow sampler at points across depth edges gave: samples checked,
/// how many came out fractional, and the largest difference from the CPU's expectation.
#[derive(Clone, Copy, Debug)]
pub struct SamplerCheck {
    pub checked: usize,
    pub fractional: usize,
    pub worst: f32,
}

/// Samples the depth map `map` (side `n`, texels `depth`) through a sampler2DShadow at 64
/// points across each edge, with `filter`, and compares with the CPU: for GL_LINEAR the
/// bilinear blend of the 4 neighbouring compares, for GL_NEAREST the one nearest compare.
pub fn sample_shadow_sampler(
    gpu: &Gpu,
    map: &crate::gl::Texture,
    depth: &[f32],
    edges: &[(i64, i64)],
    filter: u32,
) -> anyhow::Result<SamplerCheck> {
    use crate::gl::{read_rgba_f32, Framebuffer, FullscreenTriangle, RenderState, Texture};
    let gl = &gpu.gl;
    let n = map.width as i64;
    let d = |i: i64, j: i64| depth[(j.clamp(0, n - 1) * n + i.clamp(0, n - 1)) as usize];
    let program = crate::shader::program(gl, "common/fullscreen.vert", "test/sample_shadow.frag", &[])?;
    let target = Texture::new_2d(gl, glow::RGBA32F, 64, 1);
    let fb = Framebuffer::builder(gl, 64, 1).color(&target).build()?;
    let triangle = FullscreenTriangle::new(gl);
    map.set_filter(filter, filter);
    let mut check = SamplerCheck { checked: 0, fractional: 0, worst: 0.0 };
    let nf = n as f32;
    for &(i, j) in edges {
        // The receiver's depth halfway between the edge's two sides.
        let reference = 0.5 * (d(i, j) + d(i + 1, j));
        let points: Vec<Vec3> = (0..64)
            .map(|k| {
                let u = (i as f32 - 0.5 + 3.0 * k as f32 / 64.0) / nf;
                let v = (j as f32 + 0.5 + [0.0, 0.3, 0.55, 0.8][k % 4]) / nf;
                Vec3::new(u, v, reference)
            })
            .collect();
        fb.begin(RenderState::FULLSCREEN);
        program.bind();
        program.set_texture("uMap", map);
        program.set_vec3_array("uPoints[0]", &points);
        triangle.draw();
        let got = read_rgba_f32(gl, &fb, 0);
        for (k, p) in points.iter().enumerate() {
            let value = got[k * 4];
            let cmp = |ti: i64, tj: i64| if p.z <= d(ti, tj) { 1.0 } else { 0.0 };
            let (x, y) = (p.x * nf - 0.5, p.y * nf - 0.5);
            let (i0, j0) = (x.floor() as i64, y.floor() as i64);
            let expected = if filter == glow::LINEAR {
                let (a, b) = (x - x.floor(), y - y.floor());
                (1.0 - a) * (1.0 - b) * cmp(i0, j0)
                    + a * (1.0 - b) * cmp(i0 + 1, j0)
                    + (1.0 - a) * b * cmp(i0, j0 + 1)
                    + a * b * cmp(i0 + 1, j0 + 1)
            } else {
                cmp((p.x * nf).floor() as i64, (p.y * nf).floor() as i64)
            };
            check.worst = check.worst.max((value - expected).abs());
            check.fractional += usize::from(value > 0.0 && value < 1.0);
            check.checked += 1;
        }
    }
    Ok(check)
}

/// F5: hardware PCF (a shadow sampler with GL_LINEAR) is the bilinear blend of the 4
/// neighbouring texels' compares, no more: sampled across depth edges of a 256² map, GL
/// agrees with that blend within 2/255, and with GL_NEAREST returns the one compare.
pub fn f5_hardware_pcf_is_four_texels(lab: &Lab) -> anyhow::Result<Finding> {
    use crate::techniques::pcf::{Filter, Pcf, PcfParams, Taps};
    let scene = stage("default")?;
    let p =
        PcfParams { filter: Filter::Hardware, kernel: 1, taps: Taps::Hardware, shadow_size: 256, ..default_params() };
    let mut pcf = Pcf::new(&lab.gpu, &scene, Pcf::default_light(&scene), p)?;
    shadow_passes_alone(lab, &scene, &mut pcf)?;
    let (map, _) = pcf.shadow_map();
    let n = map.width as i64;
    let depth = crate::gl::read_texture_depth(&lab.gpu.gl, map, glow::TEXTURE_2D);
    let d = |i: i64, j: i64| depth[(j.clamp(0, n - 1) * n + i.clamp(0, n - 1)) as usize];
    // Eight depth edges spread over the map.
    let edges: Vec<(i64, i64)> = (2..n - 3)
        .flat_map(|j| (2..n - 3).map(move |i| (i, j)))
        .filter(|&(i, j)| (d(i, j) - d(i + 1, j)).abs() > 0.02)
        .step_by(97)
        .take(8)
        .collect();
    let linear = sample_shadow_sampler(&lab.gpu, map, &depth, &edges, glow::LINEAR)?;
    let nearest = sample_shadow_sampler(&lab.gpu, map, &depth, &edges, glow::NEAREST)?;
    let tolerance = 2.0 / 255.0;
    Ok(Finding::judged(
        edges.len() >= 4 && linear.worst <= tolerance && nearest.worst <= tolerance && nearest.fractional == 0 && linear.fractional * 4 > linear.checked,
        format!("{} samples across {} depth edges: GL_LINEAR differs from the bilinear blend of 4 compares by {:.4} at most, {} fractional; GL_NEAREST from the one compare by {:.4}, {} fractional (holds within 2/255, with over a quarter blended)", linear.checked, edges.len(), linear.worst, linear.fractional, nearest.worst, nearest.fractional),
    )
    .number("samples", linear.checked as f64)
    .number("worst difference from the 4-texel blend", linear.worst as f64)
    .number("fractional samples, GL_LINEAR", linear.fractional as f64)
    .number("fractional samples, GL_NEAREST", nearest.fractional as f64))
}

/// F6: a blur in the final shader reads N² texels per pixel. Measured: the main pass's
/// median time over 5 frames for N = 1, 5, 9, 13 (1280x720; speed is shown, not judged:
/// the N² taps are the shader's construction).
pub fn f6_grid_cost(lab: &Lab) -> anyhow::Result<Finding> {
    let mut f =
        Finding::definition("an N x N grid of taps in the final shader: N² shadow-map reads per pixel, not separable");
    let mut series = Vec::new();
    for n in [1u32, 5, 9, 13] {
        let mut r = lab.entry("pcf:grid", stage("default")?, None, (1280, 720), &["--kernel", &n.to_string()])?;
        for _ in 0..4 {
            r.render_frame();
        }
        let ms = r.timings.stats("main").map_or(f64::NAN, |s| s.median);
        series.push(((n * n) as f64, ms));
        f = f.number(&format!("main pass ms, {n}x{n} ({} taps)", n * n), ms);
    }
    let path = std::env::temp_dir().join(format!("shadowlab-f6-{}.png", std::process::id()));
    crate::report::plot::lines_png(
        &path,
        "PCF grid in the final shader",
        "taps per pixel (N²)",
        "main pass, ms (median of 5)",
        &[crate::report::plot::Series {
            label: "pcf:grid, 1280x720".into(),
            points: series,
            color: (220, 90, 40),
            dashed: false,
        }],
    )?;
    let plot = image::open(&path)?.to_rgba8();
    let _ = std::fs::remove_file(&path);
    Ok(f.picture(
        "grid_cost.png",
        "main-pass time against taps per pixel (llvmpipe: a software rasteriser, not a GPU)",
        plot,
    ))
}

/// F7, F8: a filterable shadow map stores a description of the depth distribution; the
/// step function of one texel and a blend of two (definitions, plotted).
pub fn f8_distributions(_lab: &Lab) -> anyhow::Result<Finding> {
    use crate::report::plot::{lines_png, Series};
    let step = |z0: f64| {
        (0..=200)
            .map(move |i| {
                let z = i as f64 / 200.0;
                (z, if z <= z0 { 1.0 } else { 0.0 })
            })
            .collect::<Vec<_>>()
    };
    let (a, b, t) = (0.35, 0.7, 0.4);
    let blend: Vec<(f64, f64)> = step(a).iter().zip(step(b)).map(|(p, q)| (p.0, (1.0 - t) * p.1 + t * q.1)).collect();
    let path = std::env::temp_dir().join(format!("shadowlab-f8-{}.png", std::process::id()));
    lines_png(
        &path,
        "lighting as a function of the receiver's depth z",
        "receiver depth z",
        "lit fraction",
        &[
            Series {
                label: format!("F1: one occluder at z0 = {a}"),
                points: step(a),
                color: (40, 90, 240),
                dashed: true,
            },
            Series {
                label: format!("F2: one occluder at z0 = {b}"),
                points: step(b),
                color: (40, 170, 80),
                dashed: true,
            },
            Series { label: format!("(1 - t) F1 + t F2, t = {t}"), points: blend, color: (220, 60, 40), dashed: false },
        ],
    )?;
    let plot = image::open(&path)?.to_rgba8();
    let _ = std::fs::remove_file(&path);
    Ok(Finding::definition(
        "a texel read as a distribution of occluder depths; blends of distributions are distributions",
    )
    .picture(
        "distributions.png",
        "two texels' steps and their blend: what filtering a filterable map averages",
        plot,
    ))
}

// ---------------------------------------------------------------------------------------
// E. Exponential shadow maps.

/// E1–E3: the stored map is exp(C·z0) (read back, no blur, C = 40, 512² map).
pub fn e2_stored_exponential(lab: &Lab) -> anyhow::Result<Finding> {
    use crate::techniques::esm::{Esm, EsmParams};
    let scene = stage("default")?;
    let c = 40.0f32;
    let p = EsmParams { c, log_space: false, shadow_size: 512, blur: 0, ..default_params() };
    let mut esm = Esm::new(&lab.gpu, &scene, Esm::default_light(&scene), p)?;
    shadow_passes_alone(lab, &scene, &mut esm)?;
    let (map, depth) = esm.map_and_depth();
    let (mut written, mut worst) = (0, 0.0f32);
    for (m, d) in map.iter().zip(&depth) {
        let expected = (c * d).exp();
        worst = worst.max((m - expected).abs() / expected);
        written += usize::from(*d < 1.0);
    }
    let r = lab.entry("esm", stage("default")?, None, (640, 360), &[])?;
    Ok(Finding::judged(
        written > 10_000 && worst < 1e-5,
        format!("{written} texels written; the worst relative difference between a texel and exp(C z0) is {worst:.1e} (holds under 1e-5, float32's rounding)"),
    )
    .number("texels written", written as f64)
    .number("worst relative error against exp(C z0)", worst as f64)
    .picture("esm.png", "the default stage with ESM (C = 80, blurred)", r.main_pass.lit()))
}

/// Texels of a blurred ESM map (512²) of `frame`'s stage that are not finite numbers at
/// exponent `c`.
fn esm_non_finite(lab: &Lab, frame: &crate::techniques::Frame, c: f32, log_space: bool) -> anyhow::Result<usize> {
    use crate::techniques::esm::{Esm, EsmParams};
    let p = EsmParams { c, log_space, shadow_size: 512, ..default_params() };
    let mut esm = Esm::overflowing(&lab.gpu, frame.scene, Esm::default_light(frame.scene), p)?;
    esm.render_shadows(frame, &mut crate::report::Timings::default());
    Ok(esm.non_finite_texels())
}

/// E4: filterable, but C is bounded by float32: the blurred map stays finite up to C = 80
/// and overflows at C = 200, where storing C·z0 (log space) holds.
pub fn e4_precision_limit(lab: &Lab) -> anyhow::Result<Finding> {
    let (finite, plain, log) = on_stage(lab, &stage("default")?, (320, 180), |frame| {
        let finite: Vec<usize> =
            [10.0, 40.0, 80.0].iter().map(|&c| esm_non_finite(lab, frame, c, false)).collect::<anyhow::Result<_>>()?;
        Ok((finite, esm_non_finite(lab, frame, 200.0, false)?, esm_non_finite(lab, frame, 200.0, true)?))
    })?;
    let r = lab.entry("esm", stage("default")?, None, (640, 360), &[])?;
    Ok(Finding::judged(
        finite.iter().all(|n| *n == 0) && plain > 0 && log == 0,
        format!("non-finite texels of the blurred map: {:?} at C = 10, 40, 80; {plain} at C = 200 in float32, {log} in log space (holds if finite to 80 and overflowing at 200)", finite),
    )
    .number("non-finite texels, C = 80", finite[2] as f64)
    .number("non-finite texels, C = 200", plain as f64)
    .number("non-finite texels, C = 200, log space", log as f64)
    .picture("blur_compare.png", "filtering works: the blurred exponential map against the blurred depth compared (F4)", debug_image(&r, "blur_compare.png")?)
    .picture("precision.png", "the precision limit: C = 200 stored as exp(C z0) overflows float32; stored in log space it holds", debug_image(&r, "precision.png")?))
}

// ---------------------------------------------------------------------------------------
// V. Variance shadow maps.

/// The stored moments of a coarse VSM (128², no blur): a coarse map makes ¼|∇z|² stand far
/// above float32's resolution of z².
fn vsm_moments(lab: &Lab, moment_bias: bool) -> anyhow::Result<(Vec<[f32; 2]>, usize)> {
    use crate::techniques::vsm::{Vsm, VsmParams};
    let scene = stage("default")?;
    let p = VsmParams { moment_bias, blur: 0, bleed_reduction: 0.0, shadow_size: 128, ..default_params() };
    let mut vsm = Vsm::new(&lab.gpu, &scene, Vsm::default_light(&scene), p)?;
    shadow_passes_alone(lab, &scene, &mut vsm)?;
    Ok((vsm.moments(), vsm.map_size() as usize))
}

/// V1, V3: a texel stores (z, z²): read back without the moment bias, E[z²] = E[z]².
pub fn v3_one_texel_one_depth(lab: &Lab) -> anyhow::Result<Finding> {
    let (m, _) = vsm_moments(lab, false)?;
    let written: Vec<&[f32; 2]> = m.iter().filter(|t| t[0] < 1.0).collect();
    let worst = written.iter().map(|t| (t[1] - t[0] * t[0]).abs()).fold(0.0f32, f32::max);
    let r = lab.entry("vsm", stage("default")?, None, (640, 360), &[])?;
    Ok(Finding::judged(
        written.len() > 2_000 && worst <= 2e-7,
        format!("{} written texels: |E[z²] - E[z]²| at most {worst:.1e} (holds within 2e-7, float32's rounding of z² near 0.25)", written.len()),
    )
    .number("texels written", written.len() as f64)
    .number("worst |E[z²] - z²|", worst as f64)
    .picture("vsm.png", "the default stage with VSM (blurred moments, Chebyshev's bound)", r.main_pass.lit()))
}

/// V7's formula, read back: with the moment bias, on planar neighbourhoods of the sloped
/// ground, E[z²] − z² is ¼((∂z/∂x)² + (∂z/∂y)²), the gradient from the neighbouring texels.
/// Returns (texels checked, worst relative error).
pub fn v7_gradient_term(lab: &Lab) -> anyhow::Result<(usize, f32)> {
    let (m, n) = vsm_moments(lab, true)?;
    let z = |i: usize, j: usize| m[j * n + i][0];
    let (mut checked, mut worst) = (0, 0.0f32);
    for j in 4..n - 4 {
        for i in 4..n - 4 {
            let nb = [z(i - 1, j), z(i + 1, j), z(i, j - 1), z(i, j + 1), z(i, j)];
            // Planar and written: the second differences vanish.
            if nb.iter().any(|v| *v >= 1.0)
                || (z(i + 1, j) - 2.0 * z(i, j) + z(i - 1, j)).abs() > 1e-7
                || (z(i, j + 1) - 2.0 * z(i, j) + z(i, j - 1)).abs() > 1e-7
            {
                continue;
            }
            let (dx, dy) = ((z(i + 1, j) - z(i - 1, j)) * 0.5, (z(i, j + 1) - z(i, j - 1)) * 0.5);
            let expected = 0.25 * (dx * dx + dy * dy);
            // Well above the rounding of z² (ulp ≈ 3e-8 near 0.25).
            if expected < 2e-6 {
                continue;
            }
            let t = m[j * n + i];
            worst = worst.max(((t[1] - t[0] * t[0]) - expected).abs() / expected);
            checked += 1;
        }
    }
    Ok((checked, worst))
}

/// False shadow (% of receivers facing the light, 1280x720) of VSM with the moment bias off
/// and on, at blur 2 and without blur.
pub fn moment_bias_scores(lab: &Lab) -> anyhow::Result<[(f64, f64); 2]> {
    use crate::techniques::vsm::{Vsm, VsmParams};
    let fs = |moment_bias, blur| -> anyhow::Result<f64> {
        let p = VsmParams { moment_bias, blur, bleed_reduction: 0.0, ..default_params() };
        Ok(lab
            .build::<Vsm>(stage("default")?, None, (1280, 720), p)?
            .reference(LightModel::Hard)?
            .metrics
            .false_shadow_pct)
    };
    Ok([(fs(false, 2)?, fs(true, 2)?), (fs(false, 0)?, fs(true, 0)?)])
}

/// Acne: receivers darkened (shadow factor below 0.99) although the ray-traced truth lights
/// them and everything within 6 pixels, on smooth surfaces (normals within 11° over the 13×13
/// window) facing the light by N·L ≥ `facing`: away from every shadow edge and crease, where
/// only self-shadowing can darken them. Returns (such receivers, how many are darkened).
pub fn acne_pixels(r: &Renderer, facing: f32) -> anyhow::Result<(usize, usize)> {
    let (checked, mask) = acne_mask(r, facing)?;
    Ok((checked, mask.iter().filter(|a| **a).count()))
}

/// [`acne_pixels`]' receivers checked, and per pixel whether it is acne.
pub fn acne_mask(r: &Renderer, facing: f32) -> anyhow::Result<(usize, Vec<bool>)> {
    let truth = r.reference(LightModel::Hard)?;
    let (w, h) = (r.view.width as usize, r.view.height as usize);
    let (vis, normals) = (r.main_pass.visibility(), r.main_pass.normals());
    let receivers = r.main_pass.receivers(&r.view);
    let light = r.technique.light();
    const R: usize = 6;
    let (mut checked, mut acne) = (0, vec![false; w * h]);
    for y in R..h - R {
        for x in R..w - R {
            let i = y * w + x;
            let Some((p, _)) = receivers.points[i] else { continue };
            let window = |f: &dyn Fn(usize) -> bool| (y - R..=y + R).all(|yy| (x - R..=x + R).all(|xx| f(yy * w + xx)));
            if normals[i].dot(light.to_light(p)) < facing
                || !window(&|j| truth.mask[j] && truth.reference[j] == 1.0)
                || !window(&|j| normals[j].dot(normals[i]) > 0.98)
            {
                continue;
            }
            checked += 1;
            acne[i] = vis[i] < 0.99;
        }
    }
    Ok((checked, acne))
}

/// The lit frame with `mask`'s pixels red, cropped to `crop` (x, y, w, h) and magnified 2×,
/// nearest neighbour.
fn marked_crop(r: &Renderer, mask: &[bool], [x, y, cw, ch]: [u32; 4]) -> RgbaImage {
    let mut lit = r.main_pass.lit();
    let w = lit.width();
    for (i, _) in mask.iter().enumerate().filter(|(_, a)| **a) {
        lit.put_pixel(i as u32 % w, i as u32 / w, image::Rgba([230, 40, 40, 255]));
    }
    let crop = image::imageops::crop_imm(&lit, x, y, cw, ch).to_image();
    image::imageops::resize(&crop, cw * 2, ch * 2, image::imageops::FilterType::Nearest)
}

/// V7: the dFdx/dFdy moment bias "removes almost all shadow acne", judged where acne is
/// what goes wrong: the acne scenario's grazing light on the sphere and torus (640x360,
/// unblurred, VSM's variance floor at 1e-12 so that the floor does not hide the acne the
/// bias must remove), the acne pixels ([`acne_pixels`], N·L ≥ 0.05) without and with the
/// bias: at least 90% of them removed. The stored term is checked beside it.
pub fn v7_moment_bias(lab: &Lab) -> anyhow::Result<Finding> {
    use crate::techniques::vsm::{Vsm, VsmParams};
    let (checked, worst) = v7_gradient_term(lab)?;
    let acne = scenarios::scenario("acne")?;
    let mut tiles = Vec::new();
    let mut count = |moment_bias, min_variance: f32| -> anyhow::Result<(usize, usize)> {
        let p = VsmParams { moment_bias, blur: 0, min_variance, bleed_reduction: 0.0, ..default_params() };
        let r = lab.build::<Vsm>(acne.scene()?, None, (640, 360), p)?;
        let (checked, mask) = acne_mask(&r, 0.05)?;
        let n = mask.iter().filter(|a| **a).count();
        let bias = if moment_bias { "with" } else { "without" };
        let label = format!("VSM {bias} the moment bias, floor {min_variance:e}\n{n} acne pixels (red)");
        tiles.push(Some(crate::report::Tile { image: marked_crop(&r, &mask, acne.crop(&r.view)), label }));
        Ok((checked, n))
    };
    let ((n, off), (_, on)) = (count(false, 1e-12)?, count(true, 1e-12)?);
    let (_, floor) = count(false, 1e-7)?;
    let marked = crate::report::grid(tiles, 3, image::Rgba([20, 20, 24, 255]));
    let removed = if off > 0 { 100.0 * (1.0 - on as f64 / off as f64) } else { 0.0 };
    let grid = acne.run(&lab.gpu, (640, 360), 1)?.grid;
    let r = lab.entry("vsm", stage("default")?, None, (640, 360), &[])?;
    Ok(Finding::judged(
        off > 0 && removed >= 90.0 && checked > 500 && worst < 0.05,
        format!("under a grazing light, of {n} lit receivers away from every edge: {off} darkened (acne) without the bias, {on} with it, {removed:.0}% removed (the default variance floor 1e-7 alone leaves {floor}); the stored term matches ¼|∇z|² within {:.1}% on {checked} sloped texels (holds if there is acne and at least 90% of it is removed)", worst * 100.0),
    )
    .number("lit receivers checked", n as f64)
    .number("acne pixels, bias off, floor 1e-12", off as f64)
    .number("acne pixels, bias on, floor 1e-12", on as f64)
    .number("acne pixels, bias off, floor 1e-7", floor as f64)
    .number("% removed by the bias", removed)
    .picture("acne_marked.png", "the acne scenario's region, unblurred VSM: the receivers counted as acne in red", marked)
    .picture("moment_bias.png", "a curved receiver without and with the moment bias", debug_image(&r, "moment_bias.png")?)
    .picture("acne.png", "compare --scenario acne: a grazing light; the crops magnified (red: false shadow, blue: missing)", grid))
}

/// Under the stacked occluders, 1280x720: excess light (mean of how much brighter than the
/// truth) of VSM without and with the reduction A = 0.3, and the region's size.
fn vsm_bleeding(lab: &Lab) -> anyhow::Result<(RegionError, RegionError)> {
    use crate::techniques::vsm::{Vsm, VsmParams};
    lab.memo("vsm bleeding", || {
        let at = |a| -> anyhow::Result<RegionError> {
            let p = VsmParams { bleed_reduction: a, ..default_params() };
            stacked_bleeding(&lab.build::<Vsm>(stage("default")?, None, (1280, 720), p)?)
        };
        Ok((at(0.0)?, at(0.3)?))
    })
}

/// V8: VSM needs more memory than a depth map (two float32 moments against one 32-bit
/// depth) and bleeds light.
pub fn v8_memory_and_bleeding(lab: &Lab) -> anyhow::Result<Finding> {
    let r = lab.entry("vsm", stage("default")?, None, (320, 180), &["--shadow-size", "1024"])?;
    let depth = lab.entry("pcf:hardware", stage("default")?, None, (320, 180), &["--shadow-size", "1024"])?;
    let bytes = |r: &Renderer| crate::techniques::MapInfo::total_bytes(&r.technique.shadow_maps()) as f64;
    let (vsm, pcf) = (bytes(&r), bytes(&depth));
    let (off, _) = vsm_bleeding(lab)?;
    Ok(Finding::judged(
        vsm > pcf && off.excess_light > 0.005,
        format!("at 1024²: VSM's maps {:.0} MiB against a depth map's {:.0} MiB; under the stacked occluders VSM's excess light is {:.4} over {} px (holds if more memory and excess light above 0.005)", vsm / 1048576.0, pcf / 1048576.0, off.excess_light, off.pixels),
    )
    .number("VSM map bytes", vsm)
    .number("depth map bytes", pcf)
    .number("excess light under the stacked occluders", off.excess_light))
}

/// V9: light bleeding where σ² is large, and the reduction (A = 0.3) lowers it.
pub fn v9_bleeding_reduction(lab: &Lab) -> anyhow::Result<Finding> {
    let (off, on) = vsm_bleeding(lab)?;
    let r = lab.entry("vsm", stage("default")?, None, (640, 360), &[])?;
    Ok(Finding::judged(
        off.pixels > 1000 && off.excess_light > 0.005 && on.excess_light < off.excess_light && on.mae < off.mae,
        format!("under the stacked occluders ({} px): excess light {:.4} -> {:.4} and MAE {:.4} -> {:.4} with the reduction A = 0.3 (holds if bleeding shows, above 0.005, and the reduction lowers both)", off.pixels, off.excess_light, on.excess_light, off.mae, on.mae),
    )
    .number("excess light, A = 0", off.excess_light)
    .number("excess light, A = 0.3", on.excess_light)
    .number("MAE, A = 0", off.mae)
    .number("MAE, A = 0.3", on.mae)
    .picture("bleeding.png", "the stacked occluders: bleeding, and the reduction", debug_image(&r, "bleeding.png")?)
    .picture("bleeding_scenario.png", "compare --scenario bleeding: the crop magnified (blue: light where the truth is shadowed)", lab.scenario_grid("bleeding")?))
}

// ---------------------------------------------------------------------------------------
// C. Convolution shadow maps.

/// A thin wall on the ground lit from the side, seen from above: one shadow edge per row.
pub fn wall_scene() -> Scene {
    let meshes = vec![
        MeshBuilder::new("ground", Vec3::splat(0.7))
            .quad(Vec3::new(-10.0, 0.0, 10.0), Vec3::X * 20.0, -Vec3::Z * 20.0, 8)
            .finish(),
        MeshBuilder::new("wall", Vec3::splat(0.6)).cuboid(Vec3::new(0.0, 1.5, 0.0), Vec3::new(0.05, 1.5, 3.0)).finish(),
    ];
    let camera = Camera {
        eye: Vec3::new(3.0, 9.0, 0.0),
        target: Vec3::new(3.0, 0.0, 0.0),
        up: -Vec3::Z,
        fov_y_deg: 50.0,
        near: 0.1,
        far: 30.0,
    };
    Scene::new("wall", meshes, camera, Vec3::Y * 10.0, Vec3::new(1.0, -0.5, 0.0))
}

/// C2: the bare Fourier series rings across the umbra (Gibbs); damping removes it. Along
/// the middle row of the wall's shadow (960x540): the shadow factor's variation beyond the
/// monotone part, bare against damped.
pub fn c2_ringing(lab: &Lab) -> anyhow::Result<Finding> {
    let (w, h) = (960usize, 540usize);
    let excess = |attenuation: &str| -> anyhow::Result<(f32, f32, usize)> {
        let r = lab.entry(
            "convolution_shadows",
            wall_scene(),
            None,
            (w as u32, h as u32),
            &["--attenuation", attenuation, "--scale", "1", "--offset", "0", "--blur", "0"],
        )?;
        let truth = r.reference(LightModel::Hard)?;
        let vis = r.main_pass.visibility();
        let row = h / 2 * w;
        let umbra: Vec<usize> = (0..w).filter(|&x| truth.mask[row + x] && truth.reference[row + x] == 0.0).collect();
        anyhow::ensure!(umbra.len() > 200, "{} umbra pixels on the row", umbra.len());
        let profile: Vec<f32> = umbra[4..umbra.len() - 4].iter().map(|&x| vis[row + x]).collect();
        let variation: f32 = profile.windows(2).map(|p| (p[1] - p[0]).abs()).sum();
        let mean = profile.iter().sum::<f32>() / profile.len() as f32;
        Ok((variation - (profile[profile.len() - 1] - profile[0]).abs(), mean, profile.len()))
    };
    let (bare, bare_mean, n) = excess("0")?;
    let (damped, damped_mean, _) = excess("2")?;
    let r = lab.entry("convolution_shadows", stage("default")?, None, (640, 360), &[])?;
    Ok(Finding::judged(
        bare > 0.054 && damped < 0.01 && damped_mean > bare_mean,
        format!("across the wall's umbra ({n} px): the shadow factor's excess variation is {bare:.4} with the bare series, {damped:.4} damped; mean {bare_mean:.4} -> {damped_mean:.4} (holds if the bare series rings, excess variation above 0.054, and damping takes it under 0.01)"),
    )
    .number("excess variation, bare", bare as f64)
    .number("excess variation, damped", damped as f64)
    .number("mean shadow factor, bare", bare_mean as f64)
    .number("mean shadow factor, damped", damped_mean as f64)
    .picture("ringing.png", "the series against the exact step: the Gibbs phenomenon", debug_image(&r, "ringing.png")?))
}

// ---------------------------------------------------------------------------------------
// L. Large scenes.

/// Median and 95th-percentile screen pixels per texel of `psm` variant `variant` on the
/// street (640x360).
fn psm_density(
    lab: &Lab,
    scene: Scene,
    light: Option<Light>,
    variant: &str,
    shadow_size: u32,
) -> anyhow::Result<(f32, f32)> {
    let r =
        lab.entry(&format!("psm:{variant}"), scene, light, (640, 360), &["--shadow-size", &shadow_size.to_string()])?;
    let d = r.main_pass.texel_density().context("texel density")?;
    Ok((d.0, d.1))
}

/// L1: on the street even an 8192² map, fitted to what the camera sees, leaves texels
/// larger than a pixel in the near view: the 95th percentile of screen pixels per texel.
pub fn l1_8k_is_not_enough(lab: &Lab) -> anyhow::Result<Finding> {
    let (median, p95) = psm_density(lab, stage("large")?, None, "uniform", 8192)?;
    Ok(Finding::judged(
        p95 > 1.0,
        format!("an 8192² uniform map fitted to the street's visible region: median {median:.2}, 95th percentile {p95:.1} screen pixels per texel (holds if the 95th percentile is above 1: there a texel covers several pixels and the staircase shows)"),
    )
    .number("px per texel, median, 8192²", median as f64)
    .number("px per texel, p95, 8192²", p95 as f64))
}

/// L3: a perspective warp gives the texels to what is near the camera: on the street, in the
/// good view (the light from the side), PSM and LiSPSM beat the uniform map's median and
/// 95th-percentile pixels per texel (1024²).
pub fn l3_psm_puts_texels_near_the_camera(lab: &Lab) -> anyhow::Result<Finding> {
    let d = |v| psm_density(lab, stage("large")?, None, v, 1024);
    let (uniform, psm, lispsm) = (d("uniform")?, d("psm")?, d("lispsm")?);
    let r = lab.entry("psm:psm", stage("large")?, None, (640, 360), &[])?;
    Ok(Finding::judged(
        psm.0 < uniform.0 && psm.1 < uniform.1 && lispsm.0 < uniform.0 && lispsm.1 < uniform.1,
        format!("screen pixels per texel (median / p95): uniform {:.1} / {:.0}, PSM {:.2} / {:.1}, LiSPSM {:.2} / {:.1} (holds if both warps beat the uniform map on both)", uniform.0, uniform.1, psm.0, psm.1, lispsm.0, lispsm.1),
    )
    .number("px per texel median, uniform", uniform.0 as f64)
    .number("px per texel median, PSM", psm.0 as f64)
    .number("px per texel median, LiSPSM", lispsm.0 as f64)
    .picture("psm_variants.png", "the street: uniform, PSM and LiSPSM maps and what they give", debug_image(&r, "psm_variants.png")?))
}

/// L4's worst view on `scene` (the street): the light in front of the camera, 27° over the
/// horizon. Median screen pixels per texel of the uniform map, PSM and LiSPSM (1024²).
pub fn worst_view_density(lab: &Lab, scene: Scene) -> anyhow::Result<[f32; 3]> {
    let f = scene.camera.target - scene.camera.eye;
    let ahead = Vec3::new(f.x, 0.0, f.z).normalize();
    let worst = Light::Directional { direction: (-ahead * 0.89 - Vec3::Y * 0.45).normalize() };
    let d = |v| psm_density(lab, scene.clone(), Some(worst), v, 1024).map(|d| d.0);
    Ok([d("uniform")?, d("psm")?, d("lispsm")?])
}

/// L4: the camera looking towards the light, PSM barely helps: its gain over the uniform map
/// (median pixels per texel) stays under 2x (LiSPSM's shown beside it).
pub fn l4_psm_worst_case(lab: &Lab) -> anyhow::Result<Finding> {
    let [uniform, psm, lispsm] = worst_view_density(lab, stage("large")?)?;
    let (gain, lgain) = (uniform / psm, uniform / lispsm);
    Ok(Finding::judged(
        gain < 2.0,
        format!("camera looking towards the light: median screen pixels per texel uniform {uniform:.2}, PSM {psm:.2} ({gain:.2}x), LiSPSM {lispsm:.2} ({lgain:.2}x) (holds if PSM gains under 2x)"),
    )
    .number("PSM gain over uniform", gain as f64)
    .number("LiSPSM gain over uniform", lgain as f64)
    .picture("large.png", "compare --scenario large: L4's worst view (PSM's and LiSPSM's acne stripes on the walls)", lab.scenario_grid("large")?))
}

/// L5: several maps, the nearest objects in the first: four 1024² cascades against one 2048²
/// map (the same memory) on the street, median and p95 pixels per texel.
pub fn l5_cascades_beat_one_map(lab: &Lab) -> anyhow::Result<Finding> {
    let density = |cascades: u32, size: u32| -> anyhow::Result<(f32, f32)> {
        let r = lab.entry(
            "cascaded_shadows",
            stage("large")?,
            None,
            (640, 360),
            &["--cascades", &cascades.to_string(), "--shadow-size", &size.to_string()],
        )?;
        let d = r.main_pass.texel_density().context("texel density")?;
        Ok((d.0, d.1))
    };
    let (one, four) = (density(1, 2048)?, density(4, 1024)?);
    let r = lab.entry("cascaded_shadows", stage("large")?, None, (640, 360), &[])?;
    Ok(Finding::judged(
        four.0 < one.0 && four.1 < one.1,
        format!("screen pixels per texel (median / p95): one 2048² map {:.2} / {:.1}, four 1024² cascades {:.2} / {:.1} (holds if the cascades win on both at the same memory)", one.0, one.1, four.0, four.1),
    )
    .number("px per texel median, one 2048²", one.0 as f64)
    .number("px per texel median, four 1024²", four.0 as f64)
    .picture("cascades.png", "the street's cascades, coloured by cascade", debug_image(&r, "cascades.png")?))
}

/// A ground and a wall 1 km long seen along it: its shadow edge crosses every cascade.
pub fn long_wall_scene() -> Scene {
    let meshes = vec![
        MeshBuilder::new("ground", Vec3::splat(0.7))
            .quad(Vec3::new(-100.0, 0.0, 50.0), Vec3::X * 200.0, -Vec3::Z * 1150.0, 8)
            .finish(),
        MeshBuilder::new("wall", Vec3::splat(0.6))
            .cuboid(Vec3::new(0.15, 2.5, -500.0), Vec3::new(0.15, 2.5, 500.0))
            .finish(),
    ];
    let camera = Camera {
        eye: Vec3::new(-3.0, 2.0, 20.0),
        target: Vec3::new(-6.0, 0.0, -150.0),
        up: Vec3::Y,
        fov_y_deg: 50.0,
        near: 0.1,
        far: 1200.0,
    };
    Scene::new("wall", meshes, camera, Vec3::Y * 10.0, Vec3::new(-1.0, -1.0, 0.0))
}

/// Along the long wall's shadow edge (one pixel per row, 480x360, 4 cascades of 512²): the
/// largest step of the shadow factor between rows inside one cascade, the steps across
/// cascade transitions, and the rows on the edge.
pub fn cascade_steps(lab: &Lab, blend_band: f32) -> anyhow::Result<(f32, Vec<f32>, usize)> {
    use crate::techniques::cascaded_shadows::{CascadeParams, CascadedShadows};
    let (w, h) = (480usize, 360usize);
    let p =
        CascadeParams { cascades: 4, shadow_size: 512, shadow_distance: Some(300.0), blend_band, ..default_params() };
    let r = lab.build::<CascadedShadows>(long_wall_scene(), None, (w as u32, h as u32), p)?;
    let truth = r.reference(LightModel::Hard)?;
    let (vis, aux) = (r.main_pass.visibility(), r.main_pass.aux());
    let mut line = Vec::new();
    for y in 0..h {
        let row = |x: usize| y * w + x;
        if let Some(x) = (1..w).find(|&x| {
            truth.mask[row(x)]
                && truth.mask[row(x - 1)]
                && truth.reference[row(x - 1)] == 1.0
                && truth.reference[row(x)] == 0.0
        }) {
            // (shadow factor, cascade index, inside the shadow distance)
            line.push((vis[row(x)], aux[row(x)][2].round() as i32, aux[row(x)][1] > 0.5));
        }
    }
    let steps: Vec<(f32, bool)> =
        line.windows(2).filter(|p| p[0].2 && p[1].2).map(|p| ((p[1].0 - p[0].0).abs(), p[0].1 != p[1].1)).collect();
    let inside = steps.iter().filter(|s| !s.1).map(|s| s.0).fold(0.0f32, f32::max);
    Ok((inside, steps.iter().filter(|s| s.1).map(|s| s.0).collect(), line.len()))
}

/// L6: the transition between cascades needs care: without a blend band the shadow edge
/// jumps where the cascade changes; with a band of 0.2 no step across a transition exceeds
/// the steps inside a cascade. And the memory: the cascades' maps against one map's.
pub fn l6_cascade_transitions(lab: &Lab) -> anyhow::Result<Finding> {
    let (inside, across, rows) = cascade_steps(lab, 0.2)?;
    let (_, hard, _) = cascade_steps(lab, 0.0)?;
    let max = |v: &[f32]| v.iter().copied().fold(0.0f32, f32::max);
    let seamless = across.iter().all(|a| *a <= inside + 1.0 / 255.0);
    Ok(Finding::judged(
        rows > 60 && across.len() >= 2 && seamless && max(&across) < max(&hard),
        format!("along the wall's shadow edge ({rows} rows, {} transitions): the largest step across a transition is {:.3} with a blend band of 0.2 and {:.3} without; inside a cascade at most {inside:.3} (holds if the band leaves no step above those inside a cascade, and the hard switch steps higher)", across.len(), max(&across), max(&hard)),
    )
    .number("largest step across a transition, band 0.2", max(&across) as f64)
    .number("largest step across a transition, no band", max(&hard) as f64)
    .number("largest step inside a cascade", inside as f64))
}

// ---------------------------------------------------------------------------------------
// A. Ambient occlusion.

/// A1, A3, A4: what AO darkens, from screen-space AO, GTAO and baking against ray-traced AO
/// (definitions, shown).
pub fn a_ambient_occlusion(lab: &Lab) -> anyhow::Result<Finding> {
    Ok(Finding::definition("ambient light shadowed: corners, recesses and joints darken")
        .picture("ao.png", "compare --scenario ao: the niche and its floor; ray-traced AO first, then SSAO, GTAO and baked AO, the crops magnified (red: darker than the truth by 0.15, blue: lighter)", lab.scenario_grid("ao")?))
}

/// A2: baking each object alone ignores occlusion between objects: the ground beside a box,
/// baked per object, stays fully open; baked with the scene it darkens.
pub fn a2_baking_misses_other_objects(_lab: &Lab) -> anyhow::Result<Finding> {
    use crate::reference::bake::{bake_scene, texel_points, BakeMode, BakeParams};
    let ground = MeshBuilder::new("ground", Vec3::ONE)
        .quad(Vec3::new(-3.0, 0.0, 3.0), Vec3::X * 6.0, -Vec3::Z * 6.0, 24)
        .finish();
    let boxed = MeshBuilder::new("box", Vec3::ONE).block(0.0, 0.0, 0.0, Vec3::ONE).finish();
    let camera = Camera {
        eye: Vec3::new(0.0, 5.0, 10.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_deg: 45.0,
        near: 0.1,
        far: 50.0,
    };
    let s = Scene::new("bake test", vec![ground, boxed], camera, Vec3::Y * 5.0, -Vec3::Y);
    let params = BakeParams { radius: 0.5, samples: 64 };
    let (alone, _) = bake_scene(&s, BakeMode::PerObject, params);
    let (together, _) = bake_scene(&s, BakeMode::Scene, params);
    let points = texel_points(&s.meshes[0], alone[0].0);
    // Ground texels within 5 cm of the box's foot.
    let near: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].is_some_and(|p| (0.5..0.55).contains(&p.x.abs().max(p.z.abs()))))
        .collect();
    let mean = |v: &[f32]| near.iter().map(|&i| v[i]).sum::<f32>() / near.len().max(1) as f32;
    let (a, t) = (mean(&alone[0].1), mean(&together[0].1));
    let open = near.iter().all(|&i| alone[0].1[i] == 1.0);
    Ok(Finding::judged(
        near.len() > 50 && open && t < 0.8,
        format!("the ground within 5 cm of a box ({} texels): AO {a:.3} baked per object (every texel 1: the box unseen), {t:.3} baked with the scene (holds if per object sees nothing and the scene's bake darkens it below 0.8)", near.len()),
    )
    .number("ground AO beside the box, per object", a as f64)
    .number("ground AO beside the box, scene", t as f64))
}

/// The banding experiment of A8–A10 on a floor and a wall (320x180, N = 8, radius 1, no
/// range check): distinct values and neighbour differences without and with the rotation,
/// local variance before and after the blur.
#[derive(Clone, Copy, Debug)]
pub struct Banding {
    pub samples: usize,
    pub distinct_fixed: usize,
    pub distinct_rotated: usize,
    pub neighbours_differ_fixed: f32,
    pub neighbours_differ_rotated: f32,
    pub variance_noisy: f32,
    pub variance_blurred: f32,
}

fn floor_and_wall() -> Scene {
    let ground = MeshBuilder::new("ground", Vec3::splat(0.7))
        .quad(Vec3::new(-20.0, 0.0, 20.0), Vec3::X * 40.0, -Vec3::Z * 22.0, 8)
        .finish();
    let wall = MeshBuilder::new("wall", Vec3::splat(0.6))
        .quad(Vec3::new(-20.0, 0.0, -2.0), Vec3::X * 40.0, Vec3::Y * 10.0, 4)
        .finish();
    let camera = Camera {
        eye: Vec3::new(0.5, 2.5, 3.0),
        target: Vec3::new(0.0, 0.3, -2.0),
        up: Vec3::Y,
        fov_y_deg: 50.0,
        near: 0.1,
        far: 100.0,
    };
    Scene::new("floor and wall", vec![ground, wall], camera, Vec3::Y * 5.0, Vec3::new(-0.3, -1.0, -0.2))
}

pub fn banding(lab: &Lab) -> anyhow::Result<Banding> {
    use crate::techniques::ssao::{Blur, Rotation, Ssao, SsaoParams};
    const W: usize = 320;
    const H: usize = 180;
    lab.memo("banding", || {
        let scene = floor_and_wall();
        let n = 8;
        let (fixed, noisy, blurred) = on_stage(lab, &scene, (W as i32, H as i32), |frame| {
            let ao = |rotation, blur| -> anyhow::Result<Vec<f32>> {
                let p = SsaoParams { rotation, blur, samples: n, range_check: false, radius: 1.0, ..default_params() };
                let mut s = Ssao::new(&lab.gpu, &scene, Ssao::default_light(&scene), p)?;
                s.render_shadows(frame, &mut crate::report::Timings::default());
                Ok(s.ao_buffer())
            };
            Ok((ao(Rotation::Off, Blur::Off)?, ao(Rotation::Texture, Blur::Off)?, ao(Rotation::Texture, Blur::Box)?))
        })?;
        let distinct = |v: &[f32]| {
            let mut q: Vec<i64> = v.iter().map(|a| (*a as f64 * 1e5).round() as i64).collect();
            q.sort();
            q.dedup();
            q.len()
        };
        // Mean over 5×5 windows of the variance inside the window: noise, not the image's
        // slow change.
        let local_variance = |v: &[f32]| {
            let (mut total, mut count) = (0.0, 0);
            for y in 2..H - 2 {
                for x in 2..W - 2 {
                    let vals: Vec<f32> = (0..25).map(|k| v[(y + k / 5 - 2) * W + x + k % 5 - 2]).collect();
                    let mean = vals.iter().sum::<f32>() / 25.0;
                    total += vals.iter().map(|a| (a - mean).powi(2)).sum::<f32>() / 25.0;
                    count += 1;
                }
            }
            total / count as f32
        };
        // The fraction of horizontally or vertically adjacent pixels that differ: bands are
        // large flat areas, noise changes from pixel to pixel.
        let differs = |v: &[f32]| {
            let (mut d, mut n) = (0, 0);
            for y in 0..H - 1 {
                for x in 0..W - 1 {
                    let i = y * W + x;
                    for j in [i + 1, i + W] {
                        n += 1;
                        d += usize::from((v[i] - v[j]).abs() > 1e-5);
                    }
                }
            }
            d as f32 / n as f32
        };
        Ok(Banding {
            samples: n as usize,
            distinct_fixed: distinct(&fixed),
            distinct_rotated: distinct(&noisy),
            neighbours_differ_fixed: differs(&fixed),
            neighbours_differ_rotated: differs(&noisy),
            variance_noisy: local_variance(&noisy),
            variance_blurred: local_variance(&blurred),
        })
    })
}

/// `img` cropped to what differs from its top-left pixel (the sky, or unoccluded white) by
/// more than 12 of 255 in a channel, with a margin of 6 pixels: AO pictures of a whole stage
/// are mostly white.
pub fn crop_to_content(img: &RgbaImage) -> RgbaImage {
    let bg = *img.get_pixel(0, 0);
    let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0, 0);
    for (x, y, p) in img.enumerate_pixels() {
        if p.0.iter().zip(bg.0).take(3).any(|(a, b)| a.abs_diff(b) > 12) {
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
        }
    }
    if x0 > x1 {
        return img.clone();
    }
    let (x0, y0) = (x0.saturating_sub(6), y0.saturating_sub(6));
    let (x1, y1) = ((x1 + 6).min(img.width() - 1), (y1 + 6).min(img.height() - 1));
    image::imageops::crop_imm(img, x0, y0, x1 - x0 + 1, y1 - y0 + 1).to_image()
}

/// SSAO's three pictures of the slide (A10): banding, noise, blurred.
fn ssao_pictures(lab: &Lab, f: Finding, which: &[&str]) -> anyhow::Result<Finding> {
    let r = lab.entry("ssao:hemisphere", stage("default")?, None, (640, 360), &[])?;
    let mut f = f;
    for file in which {
        let caption = match *file {
            "banding.png" => "8 samples, one fixed set: banding",
            "noise.png" => "the set rotated per pixel: noise",
            _ => "rotated and blurred: acceptable",
        };
        f = f.picture(file, caption, crop_to_content(&debug_image(&r, file)?));
    }
    Ok(f)
}

/// A8: one fixed set of N points everywhere: K/N takes at most N + 1 values.
pub fn a8_banding(lab: &Lab) -> anyhow::Result<Finding> {
    let b = banding(lab)?;
    let f = Finding::judged(
        b.distinct_fixed <= b.samples + 1,
        format!(
            "N = {}: the unrotated AO takes {} distinct values over the image (holds if at most N + 1 = {})",
            b.samples,
            b.distinct_fixed,
            b.samples + 1
        ),
    )
    .number("distinct AO values, fixed set", b.distinct_fixed as f64)
    .number("N + 1", (b.samples + 1) as f64);
    ssao_pictures(lab, f, &["banding.png"])
}

/// A9: rotating the set per pixel trades the bands for noise: still at most N + 1 values,
/// but adjacent pixels differ over 4× as often.
pub fn a9_rotation_gives_noise(lab: &Lab) -> anyhow::Result<Finding> {
    let b = banding(lab)?;
    let f = Finding::judged(
        b.distinct_rotated <= b.samples + 1 && b.neighbours_differ_rotated > 4.0 * b.neighbours_differ_fixed,
        format!("adjacent pixels differ {:.1}% of the time rotated against {:.1}% with the fixed set ({} values, at most N + 1) (holds if over 4x as often)", 100.0 * b.neighbours_differ_rotated, 100.0 * b.neighbours_differ_fixed, b.distinct_rotated),
    )
    .number("% of neighbours differing, fixed", 100.0 * b.neighbours_differ_fixed as f64)
    .number("% of neighbours differing, rotated", 100.0 * b.neighbours_differ_rotated as f64);
    ssao_pictures(lab, f, &["noise.png"])
}

/// A10: the blur removes most of the noise: local variance at least halved.
pub fn a10_blur(lab: &Lab) -> anyhow::Result<Finding> {
    let b = banding(lab)?;
    let f = Finding::judged(
        b.variance_blurred < 0.5 * b.variance_noisy,
        format!(
            "mean 5x5 local variance {:.5} rotated, {:.5} rotated and blurred (holds if the blur at least halves it)",
            b.variance_noisy, b.variance_blurred
        ),
    )
    .number("local variance, rotated", b.variance_noisy as f64)
    .number("local variance, blurred", b.variance_blurred as f64);
    ssao_pictures(lab, f, &["banding.png", "noise.png", "blurred.png"])
}

/// AO error against ray-traced AO (MAE, correlation) on the default view, 640x360, of GTAO
/// and the two SSAO variants at GTAO's samples per pixel and radius.
fn ao_scores(lab: &Lab) -> anyhow::Result<[(f64, f64); 3]> {
    use crate::techniques::gtao::{Gtao, GtaoParams};
    use crate::techniques::ssao::{Ssao, SsaoParams, Variant};
    lab.memo("ao scores", || {
        let g: GtaoParams = default_params();
        let score = |r: Renderer| -> anyhow::Result<(f64, f64)> {
            let ao = r.reference(LightModel::Hard)?.ao.context("an AO reference")?;
            Ok((ao.mae, ao.correlation))
        };
        let gtao = score(lab.build::<Gtao>(stage("default")?, None, (640, 360), g.clone())?)?;
        let ssao = |variant| -> anyhow::Result<(f64, f64)> {
            let p = SsaoParams { variant, samples: g.samples_per_pixel(), radius: g.radius, ..default_params() };
            score(lab.build::<Ssao>(stage("default")?, None, (640, 360), p)?)
        };
        Ok([gtao, ssao(Variant::Hemisphere)?, ssao(Variant::Crytek)?])
    })
}

/// A5, A6: the hemisphere's occupied fraction, estimated by Monte Carlo against the depth
/// buffer, follows ray-traced AO: SSAO's correlation with it.
pub fn a5_hemisphere_estimate(lab: &Lab) -> anyhow::Result<Finding> {
    let [_, hemisphere, crytek] = ao_scores(lab)?;
    Ok(Finding::judged(
        hemisphere.1 > 0.5,
        format!("SSAO against ray-traced AO on the default view: hemisphere MAE {:.4}, correlation {:.3}; Crytek's sphere MAE {:.4}, correlation {:.3} (holds if the hemisphere estimate correlates above 0.5)", hemisphere.0, hemisphere.1, crytek.0, crytek.1),
    )
    .number("SSAO hemisphere MAE", hemisphere.0)
    .number("SSAO hemisphere correlation", hemisphere.1)
    .number("SSAO crytek correlation", crytek.1))
}

/// A7: the point set is a small texture whose texels hold the points: read back, it is the
/// seeded set, every point inside the unit hemisphere (definition, checked).
pub fn a7_kernel_texture(lab: &Lab) -> anyhow::Result<Finding> {
    use crate::techniques::ssao::{kernel, Ssao, SsaoParams, Variant};
    let scene = stage("default")?;
    let p: SsaoParams = default_params();
    let s = Ssao::new(&lab.gpu, &scene, Ssao::default_light(&scene), p.clone())?;
    let texels = crate::gl::read_texture_channels(&lab.gpu.gl, s.kernel_texture(), glow::RGBA, 4);
    let points: Vec<Vec3> = texels.chunks_exact(4).map(|t| Vec3::new(t[0], t[1], t[2])).collect();
    let same = points == kernel(p.samples as usize, p.variant, p.seed);
    let inside = points.iter().all(|q| q.length() <= 1.0 && (p.variant == Variant::Crytek || q.z >= 0.0));
    Ok(Finding::judged(
        same && inside,
        format!("the kernel texture read back holds the {} seeded points exactly, all in the unit hemisphere (holds if both)", points.len()),
    )
    .number("points in the texture", points.len() as f64))
}

// ---------------------------------------------------------------------------------------
// B. Beyond the lecture.

/// Under the stacked occluders at 1280x720: EVSM4's region error at VSM's bleeding
/// reduction A = 0 and 0.3.
fn evsm_bleeding(lab: &Lab) -> anyhow::Result<(RegionError, RegionError)> {
    use crate::techniques::evsm::{Evsm, EvsmParams};
    let at = |a| -> anyhow::Result<RegionError> {
        let p = EvsmParams { bleed_reduction: a, ..default_params() };
        stacked_bleeding(&lab.build::<Evsm>(stage("default")?, None, (1280, 720), p)?)
    };
    Ok((at(0.0)?, at(0.3)?))
}

/// B1: EVSM4 bleeds less than VSM under the stacked occluders, without and with the
/// reduction A = 0.3.
pub fn b1_evsm_bleeds_less(lab: &Lab) -> anyhow::Result<Finding> {
    let ((v0, v3), (e0, e3)) = (vsm_bleeding(lab)?, evsm_bleeding(lab)?);
    let r = lab.entry("evsm", stage("default")?, None, (640, 360), &[])?;
    Ok(Finding::judged(
        v0.pixels > 1000 && e0.excess_light < v0.excess_light && e3.excess_light < v3.excess_light,
        format!("excess light under the stacked occluders ({} px): VSM {:.4}, EVSM4 {:.4} at A = 0; {:.4} and {:.4} at A = 0.3 (holds if EVSM4 is lower at both)", v0.pixels, v0.excess_light, e0.excess_light, v3.excess_light, e3.excess_light),
    )
    .number("excess light VSM, A = 0", v0.excess_light)
    .number("excess light EVSM4, A = 0", e0.excess_light)
    .number("excess light VSM, A = 0.3", v3.excess_light)
    .number("excess light EVSM4, A = 0.3", e3.excess_light)
    .picture("overflow.png", "EVSM's exponent against float32: at the limit and past it", debug_image(&r, "overflow.png")?))
}

/// Mean excess light on receivers whose shadow ray meets its occluder within 15 cm (the
/// contacts), 1280x720, of registry entry `name` with `extra`.
fn contact_leak(lab: &Lab, name: &str, extra: &[&str]) -> anyhow::Result<RegionError> {
    let r = lab.entry(name, stage("default")?, None, (1280, 720), extra)?;
    region_error_in(&r, |scene, receivers| contact_region(scene, receivers, scene.light_dir, 0.15))
}

/// B1: EVSM4 leaks less light at contacts than ESM at the same blur (2 texels).
pub fn b1_evsm_leaks_less_at_contacts(lab: &Lab) -> anyhow::Result<Finding> {
    let esm = contact_leak(lab, "esm", &["--blur", "2"])?;
    let evsm = contact_leak(lab, "evsm", &["--blur", "2"])?;
    Ok(Finding::judged(
        esm.pixels > 1000 && evsm.excess_light < esm.excess_light,
        format!(
            "excess light at the contacts ({} px): ESM {:.4}, EVSM4 {:.4} at blur 2 (holds if EVSM4 is lower)",
            esm.pixels, esm.excess_light, evsm.excess_light
        ),
    )
    .number("contact excess light, ESM", esm.excess_light)
    .number("contact excess light, EVSM4", evsm.excess_light)
    .picture(
        "contact.png",
        "compare --scenario contact: the floating plate and the boxes' feet from a low camera",
        lab.scenario_grid("contact")?,
    ))
}

/// B1: EVSM2 takes VSM's memory, EVSM4 twice.
pub fn b1_evsm_memory(lab: &Lab) -> anyhow::Result<Finding> {
    let bytes = |name: &str| -> anyhow::Result<u64> {
        let r = lab.entry(name, stage("default")?, None, (160, 90), &[])?;
        Ok(crate::techniques::MapInfo::total_bytes(&r.technique.shadow_maps()))
    };
    let (vsm, evsm2, evsm4) = (bytes("vsm")?, bytes("evsm:2")?, bytes("evsm")?);
    Ok(Finding::judged(
        evsm2 == vsm && evsm4 == 2 * vsm,
        format!(
            "shadow maps with the blur's scratch: VSM {} MiB, EVSM2 {} MiB, EVSM4 {} MiB (holds if exactly 1x and 2x)",
            vsm >> 20,
            evsm2 >> 20,
            evsm4 >> 20
        ),
    )
    .number("VSM bytes", vsm as f64)
    .number("EVSM2 bytes", evsm2 as f64)
    .number("EVSM4 bytes", evsm4 as f64))
}

/// Excess light under the stacked occluders (1280x720) of MSM and of EVSM2.
fn msm_and_evsm2_bleeding(lab: &Lab) -> anyhow::Result<(RegionError, RegionError)> {
    lab.memo("msm bleeding", || {
        let at = |name: &str| stacked_bleeding(&lab.entry(name, stage("default")?, None, (1280, 720), &[])?);
        Ok((at("msm")?, at("evsm:2")?))
    })
}

/// B2: MSM bleeds less than VSM under the stacked occluders.
pub fn b2_msm_bleeds_less_than_vsm(lab: &Lab) -> anyhow::Result<Finding> {
    let ((vsm, _), (msm, _)) = (vsm_bleeding(lab)?, msm_and_evsm2_bleeding(lab)?);
    let cut = 100.0 * (1.0 - msm.excess_light / vsm.excess_light);
    let r = lab.entry("msm", stage("default")?, None, (640, 360), &[])?;
    Ok(Finding::judged(
        msm.excess_light < vsm.excess_light,
        format!("excess light under the stacked occluders: VSM {:.4}, MSM {:.4}, {cut:.0}% less (holds if lower; BEYOND says \"far less\": judge the size yourself)", vsm.excess_light, msm.excess_light),
    )
    .number("excess light VSM", vsm.excess_light)
    .number("excess light MSM", msm.excess_light)
    .picture("quantization.png", "MSM's moments at 32 bits, through the optimized 16-bit basis, and plain 16-bit", debug_image(&r, "quantization.png")?))
}

/// B2: MSM bleeds less than EVSM2 (at EVSM4's memory).
pub fn b2_msm_against_evsm2(lab: &Lab) -> anyhow::Result<Finding> {
    let (msm, evsm2) = msm_and_evsm2_bleeding(lab)?;
    Ok(Finding::judged(
        msm.excess_light < evsm2.excess_light,
        format!(
            "excess light under the stacked occluders: MSM {:.4}, EVSM2 {:.4} (holds if MSM is lower)",
            msm.excess_light, evsm2.excess_light
        ),
    )
    .number("excess light MSM", msm.excess_light)
    .number("excess light EVSM2", evsm2.excess_light))
}

/// PCSS's penumbra may be this many times wider or narrower than the soft reference's.
/// Measured (1024² map, defaults, the `gaps` stage): directional 2°: 1.25× at the 0.25 m gap,
/// 1.11× at 1 m; point light of radius 0.3: 1.44×, 1.21× (the averaged blocker depth
/// over-estimates the gap where the search also finds the plate's far side).
pub const PCSS_WIDTH_FACTOR: f32 = 1.6;

/// B3: contact hardening: the penumbra's 10–90% width at gaps 0.25 m and 1 m, PCSS beside
/// the soft reference, directional (2°) and point (R = 0.3).
pub fn b3_contact_hardening(lab: &Lab) -> anyhow::Result<Finding> {
    use crate::techniques::pcss::{contact_hardening, PcssParams};
    use crate::techniques::LightKind;
    let mut f = Finding::judged(true, String::new());
    let mut holds = true;
    let mut said = Vec::new();
    for (kind, params) in [
        (LightKind::Directional, default_params::<PcssParams>()),
        (LightKind::Point, PcssParams { light_size: 0.3, ..default_params() }),
    ] {
        let w = contact_hardening(&lab.gpu, &params, kind)?;
        let (pn, pf, rn, rf) = (
            w[0].pcss.unwrap_or(0.0),
            w[1].pcss.unwrap_or(0.0),
            w[0].reference.unwrap_or(0.0),
            w[1].reference.unwrap_or(0.0),
        );
        let near_truth = |p: f32, r: f32| p < r * PCSS_WIDTH_FACTOR && r < p * PCSS_WIDTH_FACTOR;
        holds &= rf > 2.0 * rn && pf > 2.0 * pn && near_truth(pn, rn) && near_truth(pf, rf);
        said.push(format!(
            "{kind:?}: {:.1} / {:.1} mm at {} m, {:.1} / {:.1} mm at {} m",
            pn * 1e3,
            rn * 1e3,
            w[0].gap,
            pf * 1e3,
            rf * 1e3,
            w[1].gap
        ));
        let k = format!("{kind:?}").to_lowercase();
        f = f
            .number(&format!("{k} PCSS width near (m)"), pn as f64)
            .number(&format!("{k} reference width near (m)"), rn as f64);
        f = f
            .number(&format!("{k} PCSS width far (m)"), pf as f64)
            .number(&format!("{k} reference width far (m)"), rf as f64);
    }
    let r = lab.entry("pcss", crate::scene::stages::gaps(), None, (640, 360), &[])?;
    f.verdict = if holds { Verdict::Holds } else { Verdict::DoesNotHold };
    f.judged_by = format!("10-90% penumbra width, PCSS / soft reference: {} (holds if both widen over 2x from the near gap to the far one and PCSS stays within {PCSS_WIDTH_FACTOR}x of the truth)", said.join("; "));
    Ok(f.picture(
        "pcss_contact.png",
        "the gaps stage: PCSS against the soft reference at the two gaps",
        debug_image(&r, "contact.png")?,
    ))
}

/// B3: PCSS's MAE against the 2° soft reference (640x360) below fixed-width PCF's at its best
/// width (N = 1, 3, …, 15).
pub fn b3_pcss_beats_fixed_pcf(lab: &Lab) -> anyhow::Result<Finding> {
    let model = LightModel::Soft { radius: 2.0, samples: 64 };
    let pcss =
        lab.entry("pcss", stage("default")?, None, (640, 360), &["--light-angle", "2"])?.reference(model)?.metrics.mae;
    let mut best = (f64::INFINITY, 0);
    let mut f = Finding::judged(true, String::new());
    for kernel in (1..=15).step_by(2) {
        let mae = lab
            .entry("pcf:grid", stage("default")?, None, (640, 360), &["--kernel", &kernel.to_string()])?
            .reference(model)?
            .metrics
            .mae;
        f = f.number(&format!("MAE, PCF {kernel}x{kernel}"), mae);
        if mae < best.0 {
            best = (mae, kernel);
        }
    }
    f.verdict = if pcss < best.0 { Verdict::Holds } else { Verdict::DoesNotHold };
    f.judged_by = format!("MAE against the 2 deg soft reference: PCSS {pcss:.5}, the best fixed PCF ({0}x{0}) {1:.5} (holds if PCSS is lower)", best.1, best.0);
    Ok(f.number("MAE, PCSS", pcss).picture(
        "soft.png",
        "compare --scenario soft: a 2 deg sun; PCSS, PCF, VSM, ESM and MSM against the soft reference",
        lab.scenario_grid("soft")?,
    ))
}

/// Mismatch (% of receivers) and median / p95 pixels per texel of 4 cascades of 1024² on
/// `scene` at 1280x720 with the split range and partition given.
pub fn cascade_score(lab: &Lab, scene: &str, split: &str, partition: &str) -> anyhow::Result<(f64, f32, f32)> {
    let r = lab.entry(
        "cascaded_shadows",
        stage(scene)?,
        None,
        (1280, 720),
        &["--cascades", "4", "--shadow-size", "1024", "--split-range", split, "--partition", partition],
    )?;
    let d = r.main_pass.texel_density().context("texel density")?;
    Ok((r.reference(LightModel::Hard)?.metrics.mismatch_pct, d.0, d.1))
}

/// B4: SDSM (cascades split between the nearest and farthest visible depth, tight
/// partitions) scores better than the practical split of [near, far] at the same memory: on
/// the default stage by mismatch, on the street by texel density.
pub fn b4_sdsm_beats_the_practical_split(lab: &Lab) -> anyhow::Result<Finding> {
    let (planes, ..) = cascade_score(lab, "default", "planes", "slice")?;
    let (sdsm, ..) = cascade_score(lab, "default", "depth", "tight")?;
    let (_, lp_median, lp_p95) = cascade_score(lab, "large", "planes", "slice")?;
    let (_, ls_median, ls_p95) = cascade_score(lab, "large", "depth", "tight")?;
    Ok(Finding::judged(
        sdsm < planes && ls_median < lp_median && ls_p95 < lp_p95,
        format!("default stage mismatch: practical split {planes:.3}%, SDSM {sdsm:.3}%; street px per texel (median / p95): practical {lp_median:.2} / {lp_p95:.1}, SDSM {ls_median:.2} / {ls_p95:.1} (holds if SDSM wins all three)"),
    )
    .number("mismatch %, practical split, default", planes)
    .number("mismatch %, SDSM, default", sdsm)
    .number("px per texel median, practical, street", lp_median as f64)
    .number("px per texel median, SDSM, street", ls_median as f64))
}

/// B5: GTAO's MAE below and correlation above both SSAO variants at equal samples per pixel
/// and radius, against ray-traced AO on the default view.
pub fn b5_gtao_beats_ssao(lab: &Lab) -> anyhow::Result<Finding> {
    let [g, h, c] = ao_scores(lab)?;
    let r = lab.entry("gtao", stage("default")?, None, (640, 360), &[])?;
    Ok(Finding::judged(
        g.0 < h.0 && g.0 < c.0 && g.1 > h.1 && g.1 > c.1,
        format!("against ray-traced AO: GTAO MAE {:.4}, correlation {:.3}; SSAO hemisphere {:.4}, {:.3}; SSAO crytek {:.4}, {:.3} (holds if GTAO is best on both)", g.0, g.1, h.0, h.1, c.0, c.1),
    )
    .number("MAE GTAO", g.0)
    .number("correlation GTAO", g.1)
    .number("MAE SSAO hemisphere", h.0)
    .number("MAE SSAO crytek", c.0)
    .picture("gtao_blurred.png", "GTAO on the default stage, blurred", crop_to_content(&debug_image(&r, "blurred.png")?)))
}
