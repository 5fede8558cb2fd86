//! One technique drawing one scene: [`Renderer`] runs the frame loop (shadow passes, the
//! shared main pass, the fixed observer that measures shimmer), reads the frame back and
//! scores it against the ground truth ([`Renderer::reference`]).

use std::rc::Rc;
use std::time::Instant;

use serde_json::json;

use crate::gl::{Gpu, MeshBuffers, TimerQuery};
use crate::reference::metrics::{compare_ao, compare_visibility};
use crate::reference::{self, AoMetrics, CacheKey, LightModel, Tracer, VisibilityMetrics};
use crate::report::Timings;
use crate::scene::{Camera, CameraPath, CameraRange, Light, Scene, View};
use crate::techniques::{DepthFloor, Frame, LightKind, MainPass, Outputs, Technique};

/// One technique drawing one scene: the frame loop and its readbacks. Fields drop in order,
/// so every GL object goes before the context that owns it.
pub struct Renderer {
    pub technique: Box<dyn Technique>,
    pub main_pass: MainPass,
    floor: Option<DepthFloor>,
    observer: Option<Observer>,
    pub mesh: MeshBuffers,
    pub scene: Scene,
    pub view: View,
    /// The camera of frame 0; `--path` moves the camera from there.
    pub start: Camera,
    pub path: CameraPath,
    /// The camera's near and far planes.
    pub range: DepthRange,
    pub frame_index: u32,
    pub timings: Timings,
    /// `--timing frame`: the frame timed whole, one glFinish at its end and none between its
    /// passes (a glFinish between passes costs on llvmpipe, where a pass's threads drain
    /// before the next pass starts); `timing_ms` then has the frame and no passes.
    pub whole_frame: bool,
    /// GL_TIME_ELAPSED per pass, shown beside the CPU times (llvmpipe under-reports them).
    pub gpu_timer: Timings,
    /// Timer results left out of `gpu_timer` as impossible (see [`record_gpu_time`]).
    pub gpu_timer_discarded: usize,
    /// Rays per pixel of a hard model's AO reference (`--reference-samples`; 64 unless set).
    pub ao_samples: u32,
    /// The two timer queries (shadow passes, main pass), made once.
    queries: [TimerQuery; 2],
    pub gpu: Rc<Gpu>,
}

impl Renderer {
    pub fn new(
        gpu: impl Into<Rc<Gpu>>,
        scene: Scene,
        size: (u32, u32),
        build: impl FnOnce(&Gpu, &Scene) -> anyhow::Result<Box<dyn Technique>>,
    ) -> anyhow::Result<Renderer> {
        let gpu: Rc<Gpu> = gpu.into();
        let (w, h) = (size.0 as i32, size.1 as i32);
        if w > gpu.info.max_texture_size || h > gpu.info.max_texture_size {
            anyhow::bail!("--size {w}x{h} exceeds this driver's GL_MAX_TEXTURE_SIZE ({})", gpu.info.max_texture_size);
        }
        // Checked first, as the largest single cost of a big view: the main pass's five
        // targets (36 bytes a pixel) and what is read back and traced per pixel (lit colour,
        // visibility, receivers' points and normals, the reference and its mask): 128 bytes.
        crate::gl::reserve(
            w as u64 * h as u64 * BYTES_PER_PIXEL,
            &format!("--size {w}x{h}: the main pass's targets, readbacks and reference"),
        )?;
        let technique = build(&gpu, &scene)?;
        // serde_json writes a NaN or an infinity as null: a light matrix with one is unusable.
        let light = &technique.report()["light"];
        if has_null(light) {
            anyhow::bail!(
                "the light's matrices are not finite numbers ({}); check --light-pos or --light-dir",
                serde_json::to_string(light).unwrap_or_default()
            );
        }
        let main_pass = MainPass::new(&gpu.gl, w, h)?;
        let floor = match technique.shadow_floor() {
            Some((size, views)) => Some(DepthFloor::new(&gpu.gl, size, technique.shadow_floor_format(), views.len())?),
            None => None,
        };
        let mesh = scene.upload(&gpu.gl);
        let mut range = DepthRange::of(&scene);
        range.follow(&scene, scene.camera, w as f32 / h as f32);
        let view = View::new(range.apply(scene.camera), w, h);
        Ok(Renderer {
            technique,
            main_pass,
            floor,
            observer: None,
            mesh,
            start: scene.camera,
            scene,
            view,
            path: CameraPath::None,
            range,
            frame_index: 0,
            timings: Timings::default(),
            whole_frame: false,
            gpu_timer: Timings::default(),
            gpu_timer_discarded: 0,
            ao_samples: 64,
            queries: [TimerQuery::new(&gpu.gl), TimerQuery::new(&gpu.gl)],
            gpu,
        })
    }

    /// Moves the camera along `path` over `frames` frames and watches the shadows from a
    /// fixed observer (the starting camera) to measure shimmer. The camera's near and far
    /// are fitted once to hold what every frame of the path sees.
    pub fn set_path(&mut self, path: CameraPath, frames: u32) -> anyhow::Result<()> {
        self.path = path;
        let (w, h) = (self.view.width, self.view.height);
        // Up to 64 of the frames, evenly, the last one included.
        let step = (frames / 64).max(1);
        let cameras: Vec<Camera> = (0..frames)
            .step_by(step as usize)
            .chain([frames.saturating_sub(1)])
            .map(|i| path.at(&self.start, i))
            .collect();
        self.range.hold(&self.scene, cameras, w as f32 / h as f32);
        if path != CameraPath::None && self.observer.is_none() {
            let pass = MainPass::new(&self.gpu.gl, w, h)?;
            self.observer = Some(Observer {
                pass,
                view: View::new(self.range.apply(self.start), w, h),
                previous: None,
                shimmer: Vec::new(),
                compared: Vec::new(),
            });
        }
        Ok(())
    }

    /// The shimmer of each frame after the first (see [`Observer`]).
    pub fn shimmer(&self) -> Option<&[f64]> {
        self.observer.as_ref().map(|o| &o.shimmer[..])
    }

    /// What the fixed observer saw this frame (lit), when the camera follows a path.
    pub fn observer_lit(&self) -> Option<image::RgbaImage> {
        self.observer.as_ref().map(|o| o.pass.lit())
    }

    /// How many pixels each shimmer figure compared.
    pub fn shimmer_pixels(&self) -> Option<&[usize]> {
        self.observer.as_ref().map(|o| &o.compared[..])
    }

    /// Shadow pass(es), then the lean main pass (the lit image alone), each timed between
    /// glFinish calls: the frame an application renders. Then, untimed, the analysis main
    /// pass over the same state (the shadow factor, normals and measures every readback and
    /// the ground truth use), the depth-only floor of the shadow pass and the observer's view.
    pub fn render_frame(&mut self) {
        self.render_frame_with(true);
    }

    /// [`Renderer::render_frame`]; with `analyse` false only the timed passes (the frame an
    /// application renders): no analysis pass, floor or observer. compare times five frames
    /// and scores the last, so only the last needs them.
    pub fn render_frame_with(&mut self, analyse: bool) {
        let (w, h) = (self.view.width, self.view.height);
        let camera = self.path.at(&self.start, self.frame_index);
        // A camera moved by hand (the viewer) keeps its planes while they still fit.
        if self.path == CameraPath::None {
            self.range.follow(&self.scene, camera, w as f32 / h as f32);
        }
        self.view = View::new(self.range.apply(camera), w, h);
        self.frame_index += 1;
        if self.whole_frame {
            let frame = Frame { gpu: &self.gpu, scene: &self.scene, mesh: &self.mesh, view: &self.view };
            self.gpu.finish();
            let start = Instant::now();
            self.technique.render_shadows(&frame, &mut Timings::unseparated());
            self.main_pass.draw(&frame, self.technique.as_ref(), Outputs::Lean);
            self.gpu.finish();
            self.timings.record("frame", start.elapsed().as_secs_f64() * 1e3);
        } else {
            self.render_passes_timed();
        }
        if !analyse {
            return;
        }
        let frame = Frame { gpu: &self.gpu, scene: &self.scene, mesh: &self.mesh, view: &self.view };
        self.timings.time(&self.gpu, "analysis", || {
            self.main_pass.draw(&frame, self.technique.as_ref(), Outputs::Analysis);
        });
        if let (Some(floor), Some((_, views))) = (&self.floor, self.technique.shadow_floor()) {
            self.timings.time(&self.gpu, "shadow_floor", || floor.draw(&frame, &views));
        }
        if let Some(observer) = &mut self.observer {
            let frame = Frame { view: &observer.view, ..frame };
            observer.pass.draw(&frame, self.technique.as_ref(), Outputs::Analysis);
            observer.measure();
        }
    }

    /// The shadow pass(es) and the analysis pass alone, untimed, for the camera as it is: what
    /// scoring a setting needs (compare --tune's search renders each setting once).
    pub fn render_untimed(&mut self) {
        let frame = Frame { gpu: &self.gpu, scene: &self.scene, mesh: &self.mesh, view: &self.view };
        self.technique.render_shadows(&frame, &mut Timings::unseparated());
        self.main_pass.draw(&frame, self.technique.as_ref(), Outputs::Analysis);
    }

    /// The shadow pass(es) and the lean main pass, each between glFinish calls, with the GPU
    /// timer's figure beside each.
    fn render_passes_timed(&mut self) {
        let frame = Frame { gpu: &self.gpu, scene: &self.scene, mesh: &self.mesh, view: &self.view };
        let [shadow_query, main_query] = &self.queries;
        let start = Instant::now();
        let timed_before = self.timings.count();
        shadow_query.begin();
        self.technique.render_shadows(&frame, &mut self.timings);
        shadow_query.end();
        let anything_before_main = self.timings.count() > timed_before;
        let shadow_cpu = start.elapsed().as_secs_f64() * 1e3;
        main_query.begin();
        self.timings.time(&self.gpu, "main", || {
            self.main_pass.draw(&frame, self.technique.as_ref(), Outputs::Lean);
        });
        main_query.end();
        // The query ended after the main pass's own glFinish: finish again so its result is
        // available (without this llvmpipe reports none for the main pass).
        self.gpu.finish();
        let frame_cpu = start.elapsed().as_secs_f64() * 1e3;
        let (timer, discarded) = (&mut self.gpu_timer, &mut self.gpu_timer_discarded);
        // The pass before the main pass is the shadow pass, an AO technique's screen pass, or
        // nothing at all (baked AO): the GPU timer names what ran there, if anything did.
        if anything_before_main {
            let before =
                if self.technique.info().light == crate::techniques::LightKind::Ambient { "ao" } else { "shadow" };
            record_gpu_time(timer, discarded, before, shadow_query.millis(), shadow_cpu);
        }
        record_gpu_time(timer, discarded, "main", main_query.millis(), frame_cpu - shadow_cpu);
        self.timings.record("frame", frame_cpu);
    }

    /// The ground truth for the pixels the main pass shaded this frame, and the technique's
    /// error against it.
    /// For an AO technique the ground truth is ray-traced AO at its radius (`model`'s
    /// samples, 64 for a hard model), scored by MAE and correlation.
    /// Refused when the technique's own values are not finite numbers: no score is computed
    /// from NaN.
    /// Refuses a soft reference of another light than the one the technique assumes (checked
    /// before any work, so that a refused run has written and traced nothing).
    pub fn check_reference_model(&self, model: LightModel) -> anyhow::Result<()> {
        if let (LightModel::Soft { radius, .. }, Some(extent)) = (model, self.technique.light_extent()) {
            if (radius - extent).abs() > 1e-4 * extent {
                anyhow::bail!("{} assumes a light of radius {extent} but --reference-soft traces one of {radius}: score it against the same light (--light-size for a point light, --light-angle for a directional one)", self.technique.info().name);
            }
        }
        Ok(())
    }

    /// A trace is reused when this thread traced the same scene, receivers, light and model
    /// before ([`TraceCache`]): compare's entries and the lecture's claims share them.
    pub fn reference(&self, model: LightModel) -> anyhow::Result<ReferenceResult> {
        let start = Instant::now();
        let receivers = self.main_pass.receivers(&self.view);
        let mask = receivers.mask();
        let visibility = self.main_pass.visibility();
        let non_finite = visibility.iter().zip(&mask).filter(|(v, &m)| m && !v.is_finite()).count();
        if non_finite > 0 {
            anyhow::bail!("the technique's shadow factor is not a finite number on {non_finite} pixels, so it is not scored against the ground truth");
        }
        self.check_reference_model(model)?;
        // The BVH only when a trace runs (a cached one needs none).
        let tracer = || Tracer::new(&self.scene);
        let (reference, ao) = match (self.technique.info().light, self.technique.ao_radius()) {
            (LightKind::Ambient, Some(radius)) => {
                let samples = match model {
                    LightModel::Soft { samples, .. } => samples,
                    LightModel::Hard => self.ao_samples,
                };
                let key = CacheKey::new(
                    &self.scene,
                    self.view.view_projection(),
                    self.view.width as usize,
                    self.view.height as usize,
                );
                let ao = reference::ambient_occlusion(&tracer(), &receivers, radius, samples, Some(&key));
                let metrics = compare_ao(&visibility, &ao, &mask);
                (ao, Some((metrics, samples)))
            }
            _ => {
                let light = self.technique.light();
                let key = TraceCache::key(&self.scene, &receivers, light, model);
                let traced = TRACES.with_borrow_mut(|cache| {
                    let traced =
                        cache.get(key).unwrap_or_else(|| reference::visibility(&tracer(), &receivers, light, model));
                    cache.put(key, &traced);
                    traced
                });
                (traced, None)
            }
        };
        // The score counts what a viewer can see: receivers whose shading depends on
        // visibility. Faces edge-on to the light or turned away from it (N·L ≤ FACING) shade
        // the same lit or shadowed; they are scored apart, in `all_receivers`.
        let light = self.technique.light();
        let facing: Vec<bool> = receivers
            .points
            .iter()
            .zip(&mask)
            .map(|(p, &m)| m && p.is_some_and(|(p, n)| n.dot(light.to_light(p)) > FACING))
            .collect();
        let all_receivers = compare_visibility(&visibility, &reference, &mask);
        let scored = if ao.is_some() { mask.clone() } else { facing };
        let metrics = if ao.is_some() { all_receivers } else { compare_visibility(&visibility, &reference, &scored) };
        Ok(ReferenceResult {
            model,
            reference,
            mask,
            scored,
            metrics,
            all_receivers,
            ao: ao.map(|(metrics, _)| metrics),
            ao_rays_per_pixel: ao.map(|(_, samples)| samples),
            millis: start.elapsed().as_secs_f64() * 1e3,
        })
    }

    pub fn frame(&self) -> Frame<'_> {
        Frame { gpu: &self.gpu, scene: &self.scene, mesh: &self.mesh, view: &self.view }
    }
}

/// Ray-traced visibility already computed on this thread, by a hash of all it depends on
/// (the scene's triangles, the receivers, the light and the light model): a pure function's
/// memo. A few entries: a compare run has a hard and a soft reference per light. compare's
/// 35 entries traced two light setups 35 times; with the memo the run took 62 → 38 s here,
/// the same scores to the last digit.
#[derive(Default)]
struct TraceCache {
    entries: Vec<(u64, Vec<f32>)>,
}

thread_local! {
    static TRACES: std::cell::RefCell<TraceCache> = std::cell::RefCell::new(TraceCache::default());
}

impl TraceCache {
    const CAPACITY: usize = 4;

    fn key(scene: &Scene, receivers: &reference::Receivers, light: Light, model: LightModel) -> u64 {
        use std::hash::Hasher;
        let mut h = std::collections::hash_map::DefaultHasher::new();
        for t in scene.triangles() {
            t.iter().flat_map(|p| p.to_array()).for_each(|v| h.write_u32(v.to_bits()));
        }
        receivers.fingerprint(&mut h);
        h.write(format!("{light:?} {model:?}").as_bytes());
        h.finish()
    }

    fn get(&self, key: u64) -> Option<Vec<f32>> {
        self.entries.iter().find(|(k, _)| *k == key).map(|(_, v)| v.clone())
    }

    fn put(&mut self, key: u64, traced: &[f32]) {
        if self.entries.iter().any(|(k, _)| *k == key) {
            return;
        }
        if self.entries.len() == Self::CAPACITY {
            self.entries.remove(0);
        }
        self.entries.push((key, traced.to_vec()));
    }
}

/// The main camera's near and far planes: fitted to the triangles it sees
/// (projection::camera) and kept while they still fit, pinned by the flags, or the scene
/// bounds' where it sees nothing.
#[derive(Clone, Copy, Debug)]
pub struct DepthRange {
    pub source: CameraRange,
    pub near: f32,
    pub far: f32,
    /// The camera [`DepthRange::follow`] last checked: a camera that has not moved is not
    /// clipped against the scene again.
    followed: Option<Camera>,
}

impl DepthRange {
    /// The scene's planes as loaded (pinned by the flags, or from its bounds until fitted).
    fn of(scene: &Scene) -> DepthRange {
        let source =
            if scene.camera_range == CameraRange::Pinned { CameraRange::Pinned } else { CameraRange::SceneBounds };
        DepthRange { source, near: scene.camera.near, far: scene.camera.far, followed: None }
    }

    /// Refits, unless pinned or the planes still fit, to hold what `cameras` see of `scene`.
    fn hold(&mut self, scene: &Scene, cameras: impl IntoIterator<Item = Camera>, aspect: f32) {
        use crate::projection::camera::{near_far, still_fits, visible_range};
        if self.source == CameraRange::Pinned {
            return;
        }
        let seen = cameras.into_iter().filter_map(|c| visible_range(&c, aspect, scene.triangles()));
        let Some((lo, hi)) = seen.reduce(|a, b| (a.0.min(b.0), a.1.max(b.1))) else { return };
        if self.source == CameraRange::Visible && still_fits(self.near, self.far, lo, hi) {
            return;
        }
        (self.near, self.far) = near_far(lo, hi);
        self.source = CameraRange::Visible;
    }

    /// [`DepthRange::hold`] for a camera moved by hand, each time it has moved.
    fn follow(&mut self, scene: &Scene, camera: Camera, aspect: f32) {
        if self.followed != Some(camera) {
            self.hold(scene, [camera], aspect);
            self.followed = Some(camera);
        }
    }

    fn apply(&self, camera: Camera) -> Camera {
        Camera { near: self.near, far: self.far, ..camera }
    }
}

/// The passes [`Renderer::render_frame`] runs after the timed frame, for the readbacks and
/// the report: not part of the frame's time.
pub const OUTSIDE_FRAME: [&str; 2] = ["analysis", "shadow_floor"];

impl Renderer {
    /// report.json's `timed_passes`: which recorded passes make up the timed frame, and
    /// which ran outside it.
    pub fn timed_passes(&self) -> serde_json::Value {
        let passes: Vec<&str> = self.timings.passes().collect();
        let inside: Vec<&str> =
            passes.iter().copied().filter(|p| *p != "frame" && !OUTSIDE_FRAME.contains(p)).collect();
        let outside: Vec<&str> = passes.iter().copied().filter(|p| OUTSIDE_FRAME.contains(p)).collect();
        json!({
            "frame": if self.whole_frame { json!("timed whole (--timing frame): one glFinish at its end, its passes not apart") } else { json!(inside) },
            "outside_frame": outside,
            "main": "the lean main pass: the lit colour and depth only, as an application renders it",
            "analysis": "the same main pass again, untimed, also writing the shadow factor, normals and measures the readbacks use",
        })
    }
}

/// Keeps a GL_TIME_ELAPSED result only if it can be true: finite, and no longer than the CPU
/// time around the same passes (glFinish bounds both); counts the others. llvmpipe's first
/// query has returned the machine's uptime.
fn record_gpu_time(timer: &mut Timings, discarded: &mut usize, pass: &str, gpu_ms: Option<f64>, cpu_ms: f64) {
    match gpu_ms {
        Some(ms) if ms >= 0.0 && ms <= cpu_ms * 1.5 + 1.0 => timer.record(pass, ms),
        _ => *discarded += 1,
    }
}

fn has_null(v: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Null => true,
        serde_json::Value::Array(a) => a.iter().any(has_null),
        serde_json::Value::Object(o) => o.values().any(has_null),
        _ => false,
    }
}

/// What one pixel of the view costs in targets, readbacks and reference arrays.
const BYTES_PER_PIXEL: u64 = 128;

/// N·L above which a receiver's shading depends on its visibility (diffuse and specular are
/// max(N·L, 0)-weighted): at 0.01 a shadow changes the direct light by 1%, under one 8-bit step
/// for most albedos.
pub const FACING: f32 = 0.01;

/// The ground truth of one frame and the technique's error against it.
pub struct ReferenceResult {
    pub model: LightModel,
    /// Reference visibility per pixel, top row first (1 = lit).
    pub reference: Vec<f32>,
    /// The receiver pixels (where the main pass drew something).
    pub mask: Vec<bool>,
    /// The receivers the score counts: for a shadow, those whose shading depends on
    /// visibility (facing the light, [`FACING`]); for AO every receiver.
    pub scored: Vec<bool>,
    /// The score: receivers facing the light ([`FACING`]).
    pub metrics: VisibilityMetrics,
    /// The same over every receiver, edge-on and back-facing ones included.
    pub all_receivers: VisibilityMetrics,
    /// For AO techniques: the AO error against ray-traced AO.
    pub ao: Option<AoMetrics>,
    /// For AO techniques: the rays each pixel of the AO reference traced (`--reference-samples`).
    pub ao_rays_per_pixel: Option<u32>,
    /// Time to build the BVH and trace, milliseconds.
    pub millis: f64,
}

impl ReferenceResult {
    pub fn to_json(&self) -> serde_json::Value {
        if let Some(ao) = &self.ao {
            let mut v = serde_json::to_value(ao).unwrap_or_default();
            v["model"] = json!("ray-traced AO, cosine-weighted, at the technique's radius");
            v["rays_per_pixel"] = json!(self.ao_rays_per_pixel);
            v["trace_ms"] = json!(self.millis);
            return v;
        }
        let mut v = serde_json::to_value(self.metrics).unwrap_or_default();
        v["rule"] = json!(format!("receivers whose shading depends on visibility: N·L > {FACING} with N the shading normal; all_receivers counts faces edge-on to the light and turned away too"));
        v["all_receivers"] = serde_json::to_value(self.all_receivers).unwrap_or_default();
        v["model"] = serde_json::to_value(self.model).unwrap_or_default();
        v["trace_ms"] = json!(self.millis);
        v["ray_offset"] =
            json!("1e-4 x scene diagonal + 4 float-depth steps at the pixel's distance, along the normal");
        v
    }
}

/// A second, fixed camera that watches the shadows while the main camera moves (F1, F2).
/// Shimmer of a frame = the fraction of the observer's receiver pixels, inside the shadow
/// map in this frame and the last, whose shadow value changed since the last frame. A static
/// scene under a static light should not change at all; what does is texel crawl.
struct Observer {
    pass: MainPass,
    view: View,
    previous: Option<(Vec<f32>, Vec<bool>)>,
    shimmer: Vec<f64>,
    /// The pixels each shimmer figure was taken over: 0% over no pixel means nothing.
    compared: Vec<usize>,
}

impl Observer {
    fn measure(&mut self) {
        let (vis, aux, depth) = (self.pass.visibility(), self.pass.aux(), self.pass.depth());
        let covered: Vec<bool> = aux.iter().zip(&depth).map(|(a, d)| *d < 1.0 && a[1] > 0.5).collect();
        if let Some((prev_vis, prev_covered)) = &self.previous {
            let (mut n, mut changed) = (0usize, 0usize);
            for i in 0..vis.len() {
                if covered[i] && prev_covered[i] {
                    n += 1;
                    if (vis[i] - prev_vis[i]).abs() > 0.5 / 255.0 {
                        changed += 1;
                    }
                }
            }
            self.shimmer.push(if n == 0 { 0.0 } else { changed as f64 / n as f64 });
            self.compared.push(n);
        }
        self.previous = Some((vis, covered));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Mat4, Vec3};

    fn receivers(shift: f32) -> reference::Receivers {
        let depth = vec![0.5, 0.6, 1.0, 0.7];
        let normals = vec![Vec3::Y; 4];
        let vp = glam::camera::rh::proj::opengl::perspective(1.0, 1.0, 0.1, 10.0)
            * Mat4::from_translation(Vec3::new(shift, 0.0, -3.0));
        reference::Receivers::from_depth(&depth, &normals, 2, 2, vp, Vec3::ZERO, 0.1)
    }

    /// A trace is reused only for the very inputs it was traced from: the same scene,
    /// receivers, light and model give the same key, a change in any one of them another;
    /// the memo keeps the last CAPACITY traces.
    #[test]
    fn a_trace_is_reused_only_for_the_same_inputs() {
        let scene = crate::scene::stages::default_stage();
        let light = Light::Directional { direction: Vec3::new(-0.4, -1.0, -0.3) };
        let key = |s: &Scene, r: &reference::Receivers, l: Light, m: LightModel| TraceCache::key(s, r, l, m);
        let base = key(&scene, &receivers(0.0), light, LightModel::Hard);
        assert_eq!(base, key(&scene, &receivers(0.0), light, LightModel::Hard));
        let other_light = Light::Directional { direction: Vec3::new(-0.4, -1.0, -0.31) };
        let soft = LightModel::Soft { radius: 2.0, samples: 16 };
        let others = [
            key(&scene, &receivers(0.001), light, LightModel::Hard),
            key(&scene, &receivers(0.0), other_light, LightModel::Hard),
            key(&scene, &receivers(0.0), light, soft),
            key(&crate::scene::stages::gaps(), &receivers(0.0), light, LightModel::Hard),
        ];
        assert!(others.iter().all(|k| *k != base), "{base} {others:?}");
        let mut cache = TraceCache::default();
        for k in 0..=TraceCache::CAPACITY as u64 {
            cache.put(k, &[k as f32]);
        }
        assert_eq!(cache.get(0), None, "the oldest trace goes first");
        assert_eq!(cache.get(TraceCache::CAPACITY as u64), Some(vec![TraceCache::CAPACITY as f32]));
    }
}
