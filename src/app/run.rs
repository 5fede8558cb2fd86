//! The headless runner every example shares. `main::<T>()` is an example's whole `main`.

use std::collections::BTreeMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::rc::Rc;
use std::time::Instant;

use anyhow::Context as _;
use clap::{Args, FromArgMatches};
use serde_json::json;

use crate::gl::{Gpu, MeshBuffers, TimerQuery};
use crate::reference::metrics::{compare_ao, compare_visibility, error_image};
use crate::reference::{self, AoMetrics, CacheKey, LightModel, Receivers, Tracer, VisibilityMetrics};
use crate::report::{density_legend_image, gray_image, mat4_json, save_png, write_atomic, Timings};
use crate::scene::{Camera, CameraPath, Light, Scene};
use crate::techniques::{DepthFloor, Frame, LightKind, MainPass, Technique, TechniqueBuild, View};

use super::CommonArgs;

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
    pub frame_index: u32,
    pub timings: Timings,
    /// GL_TIME_ELAPSED per pass, shown beside the CPU times (llvmpipe under-reports them).
    pub gpu_timer: Timings,
    /// Timer results left out of `gpu_timer` as impossible (see [`record_gpu_time`]).
    pub gpu_timer_discarded: usize,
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
        let technique = build(&gpu, &scene)?;
        // serde_json writes a NaN or an infinity as null: a light matrix with one is unusable.
        let light = &technique.report()["light"];
        if has_null(light) {
            anyhow::bail!(
                "the light's matrices are not finite numbers ({}); check --light-pos or --light-dir",
                serde_json::to_string(light).unwrap_or_default()
            );
        }
        let main_pass = MainPass::new(&gpu.gl, w, h).map_err(anyhow::Error::msg)?;
        let floor = match technique.shadow_floor() {
            Some((size, _)) => Some(DepthFloor::new(&gpu.gl, size)?),
            None => None,
        };
        let mesh = scene.upload(&gpu.gl);
        let view = View::new(scene.camera, w, h);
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
            frame_index: 0,
            timings: Timings::default(),
            gpu_timer: Timings::default(),
            gpu_timer_discarded: 0,
            queries: [TimerQuery::new(&gpu.gl), TimerQuery::new(&gpu.gl)],
            gpu,
        })
    }

    /// Moves the camera along `path` over the frames and watches the shadows from a fixed
    /// observer (the starting camera) to measure shimmer.
    pub fn set_path(&mut self, path: CameraPath) -> anyhow::Result<()> {
        self.path = path;
        if path != CameraPath::None && self.observer.is_none() {
            let pass = MainPass::new(&self.gpu.gl, self.view.width, self.view.height).map_err(anyhow::Error::msg)?;
            self.observer = Some(Observer {
                pass,
                view: View::new(self.start, self.view.width, self.view.height),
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

    /// How many pixels each shimmer figure compared.
    pub fn shimmer_pixels(&self) -> Option<&[usize]> {
        self.observer.as_ref().map(|o| &o.compared[..])
    }

    /// Shadow pass(es), then the main pass, each timed between glFinish calls; then, untimed
    /// as part of the frame, the depth-only floor of the shadow pass and the observer's view.
    pub fn render_frame(&mut self) {
        self.view = View::new(self.path.at(&self.start, self.frame_index), self.view.width, self.view.height);
        self.frame_index += 1;
        let frame = Frame { gpu: &self.gpu, scene: &self.scene, mesh: &self.mesh, view: &self.view };
        let [shadow_query, main_query] = &self.queries;
        let start = Instant::now();
        shadow_query.begin();
        self.technique.render_shadows(&frame, &mut self.timings);
        shadow_query.end();
        let shadow_cpu = start.elapsed().as_secs_f64() * 1e3;
        main_query.begin();
        self.timings.time(&self.gpu, "main", || {
            let program = self.technique.bind_main(&frame);
            self.main_pass.draw(&frame, program, self.technique.main_mesh());
        });
        main_query.end();
        // The query ended after the main pass's own glFinish: finish again so its result is
        // available (without this llvmpipe reports none for the main pass).
        self.gpu.finish();
        let frame_cpu = start.elapsed().as_secs_f64() * 1e3;
        let (timer, discarded) = (&mut self.gpu_timer, &mut self.gpu_timer_discarded);
        record_gpu_time(timer, discarded, "shadow", shadow_query.millis(), shadow_cpu);
        record_gpu_time(timer, discarded, "main", main_query.millis(), frame_cpu - shadow_cpu);
        self.timings.record("frame", frame_cpu);
        if let (Some(floor), Some((_, views))) = (&self.floor, self.technique.shadow_floor()) {
            self.timings.time(&self.gpu, "shadow_floor", || floor.draw(&frame, &views));
        }
        if let Some(observer) = &mut self.observer {
            let frame = Frame { view: &observer.view, ..frame };
            let program = self.technique.bind_main(&frame);
            observer.pass.draw(&frame, program, self.technique.main_mesh());
            observer.measure();
        }
    }

    /// The ground truth for the pixels the main pass shaded this frame, and the technique's
    /// error against it.
    /// For an AO technique the ground truth is ray-traced AO at its radius (`model`'s
    /// samples, 64 for a hard model), scored by MAE and correlation.
    /// Refused when the technique's own values are not finite numbers: no score is computed
    /// from NaN.
    pub fn reference(&self, model: LightModel) -> anyhow::Result<ReferenceResult> {
        let start = Instant::now();
        let receivers = Receivers::from_pass(&self.main_pass, &self.view);
        let mask = receivers.mask();
        let visibility = self.main_pass.visibility();
        let non_finite = visibility.iter().zip(&mask).filter(|(v, &m)| m && !v.is_finite()).count();
        if non_finite > 0 {
            anyhow::bail!("the technique's shadow factor is not a finite number on {non_finite} pixels, so it is not scored against the ground truth");
        }
        let tracer = Tracer::new(&self.scene);
        let (reference, ao) = match (self.technique.info().light, self.technique.ao_radius()) {
            (LightKind::Ambient, Some(radius)) => {
                let samples = match model {
                    LightModel::Soft { samples, .. } => samples,
                    LightModel::Hard => 64,
                };
                let key = CacheKey::new(
                    &self.scene,
                    self.view.view_projection(),
                    self.view.width as usize,
                    self.view.height as usize,
                );
                let ao = reference::ambient_occlusion(&tracer, &receivers, radius, samples, Some(&key));
                let metrics = compare_ao(&visibility, &ao, &mask);
                (ao, Some(metrics))
            }
            _ => (reference::visibility(&tracer, &receivers, self.technique.light(), model), None),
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
        let metrics = if ao.is_some() { all_receivers } else { compare_visibility(&visibility, &reference, &facing) };
        Ok(ReferenceResult {
            model,
            reference,
            mask,
            metrics,
            all_receivers,
            ao,
            millis: start.elapsed().as_secs_f64() * 1e3,
        })
    }

    pub fn frame(&self) -> Frame<'_> {
        Frame { gpu: &self.gpu, scene: &self.scene, mesh: &self.mesh, view: &self.view }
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
    /// The score: receivers facing the light ([`FACING`]).
    pub metrics: VisibilityMetrics,
    /// The same over every receiver, edge-on and back-facing ones included.
    pub all_receivers: VisibilityMetrics,
    /// For AO techniques: the AO error against ray-traced AO.
    pub ao: Option<AoMetrics>,
    /// Time to build the BVH and trace, milliseconds.
    pub millis: f64,
}

impl ReferenceResult {
    pub fn to_json(&self) -> serde_json::Value {
        if let Some(ao) = &self.ao {
            let mut v = serde_json::to_value(ao).unwrap_or_default();
            v["model"] = json!("ray-traced AO, cosine-weighted, at the technique's radius");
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

/// An example's `main`: runs technique `T` with the process's arguments; on any error prints
/// one sentence and exits non-zero.
pub fn main<T: TechniqueBuild>() -> ExitCode {
    match run::<T>(std::env::args_os().collect()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", sentence(&e));
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes as one line.
pub fn sentence(e: &anyhow::Error) -> String {
    e.chain().map(|c| c.to_string()).collect::<Vec<_>>().join(": ")
}

/// The example's command line: the shared flags and the technique's own parameter struct.
pub fn command<T: TechniqueBuild>() -> clap::Command {
    let info = &T::INFO;
    let cmd = T::Params::augment_args(CommonArgs::augment_args(clap::Command::new(info.name)));
    // After the flattened structs: each sets its own doc comment as the command's about.
    cmd.about(format!("{}: {} (slides {})", info.name, info.summary, info.slides.join(", ")))
        .after_help("Writes NAME.png, visibility.png (white = lit), debug images and report.json into --out.")
}

/// Parses `args`, renders, writes the outputs. Help and flag errors exit through clap
/// (code 0 and 2); everything else comes back as an error sentence.
pub fn run<T: TechniqueBuild>(args: Vec<OsString>) -> anyhow::Result<ExitCode> {
    let matches = match command::<T>().try_get_matches_from(args) {
        Ok(m) => m,
        Err(e) => {
            let _ = e.print();
            return Ok(ExitCode::from(e.exit_code() as u8));
        }
    };
    let common = CommonArgs::from_arg_matches(&matches)?;
    let params = T::Params::from_arg_matches(&matches)?;
    let name = T::INFO.name;
    let out = common.out.clone().unwrap_or_else(|| PathBuf::from("out").join(name));

    // The scene first: a bad model is reported before any GL is touched.
    let scene = load_scene(&common)?;
    let light = choose_light::<T>(&common, &scene);
    if common.window {
        return super::viewer::run::<T>(common, matches, scene, light, out);
    }
    let gpu = Gpu::headless(common.backend, common.device)?;
    let params_for_build = params.clone();
    let mut renderer = Renderer::new(gpu, scene, common.size, move |gpu, scene| {
        Ok(Box::new(T::new(gpu, scene, light, params_for_build)?) as Box<dyn Technique>)
    })?;
    renderer.set_path(common.path)?;
    for _ in 0..common.frames {
        renderer.render_frame();
    }
    let count = write_outputs::<T>(&renderer, &common, &matches, &out)?;
    println!("{name}: wrote {count} files to {}", out.display());
    Ok(ExitCode::SUCCESS)
}

/// Writes NAME.png, visibility.png, the debug images, the reference's images and
/// report.json for the frame `renderer` last drew; returns how many files. Fails (after
/// writing) when the driver reported GL errors.
pub fn write_outputs<T: TechniqueBuild>(
    renderer: &Renderer,
    common: &CommonArgs,
    matches: &clap::ArgMatches,
    out: &Path,
) -> anyhow::Result<usize> {
    let name = T::INFO.name;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create the output directory {}", out.display()))?;
    let mut outputs = Vec::new();
    // report.json last, so its presence means the run finished: first remove any earlier one.
    remove_stale_report(out)?;
    let mut save = |file: &str, img: &image::RgbaImage| -> anyhow::Result<()> {
        save_png(&out.join(file), img)?;
        if !outputs.iter().any(|o| o == file) {
            outputs.push(file.to_string());
        }
        Ok(())
    };
    let mut lit = renderer.main_pass.lit();
    let mut ui_ms = None;
    if common.ui {
        let (img, ms) = with_panel::<T>(renderer, matches, lit)?;
        (lit, ui_ms) = (img, Some(ms));
    }
    save(&format!("{name}.png"), &lit)?;
    let (w, h) = (renderer.view.width as u32, renderer.view.height as u32);
    save("visibility.png", &gray_image(&renderer.main_pass.visibility(), w, h))?;
    for (file, img) in renderer.technique.debug_images(&renderer.frame()) {
        save(&file, &img)?;
    }
    let reference = common.reference_model().map(|model| renderer.reference(model)).transpose()?;
    if let Some(r) = &reference {
        save("reference.png", &gray_image(&r.reference, w, h))?;
        save("error.png", &error_image(&renderer.main_pass.visibility(), &r.reference, &r.mask, w, h))?;
    }
    let density = renderer.main_pass.texel_density();
    if let Some((_, _, per_pixel)) = &density {
        save("texel_density.png", &density_legend_image(per_pixel, w, h))?;
    }
    outputs.push("report.json".into());
    let measurements = renderer.technique.measurements(&renderer.frame());

    let errors = renderer.gpu.errors();
    let mut report = build_report(renderer, name, common, &outputs, &errors);
    if let Some((median, p95, _)) = density {
        report["texel_density"] =
            json!({ "unit": "screen pixels per shadow-map texel (lower is better)", "median": median, "p95": p95 });
    }
    if let Some(r) = &reference {
        report["reference"] = r.to_json();
    }
    if let Some(ms) = ui_ms {
        report["ui_ms"] = json!(ms);
    }
    if !measurements.is_null() {
        report["measurements"] = measurements;
    }
    if let Some(shimmer) = renderer.shimmer() {
        let max = shimmer.iter().copied().fold(0.0, f64::max);
        let mean = if shimmer.is_empty() { 0.0 } else { shimmer.iter().sum::<f64>() / shimmer.len() as f64 };
        let compared = renderer.shimmer_pixels().unwrap_or_default();
        report["shimmer"] = json!({ "path": common.path, "per_frame": shimmer, "mean": mean, "max": max,
            "pixels_compared": compared, "fewest_pixels_compared": compared.iter().min(),
            "definition": "fraction of the fixed observer's receiver pixels, inside the shadow map in both frames, whose shadow value changed since the previous frame" });
    }
    write_json(&out.join("report.json"), &report)?;
    if !errors.is_empty() {
        anyhow::bail!("the driver reported {} GL error(s), the first: {}", errors.len(), errors[0].message);
    }
    Ok(outputs.len())
}

/// `lit` with the technique's parameter panel painted over its left side (`--ui`).
pub fn with_panel<T: TechniqueBuild>(
    r: &Renderer,
    matches: &clap::ArgMatches,
    lit: image::RgbaImage,
) -> anyhow::Result<(image::RgbaImage, super::ui::UiCost)> {
    let params = T::Params::augment_args(clap::Command::new(T::INFO.name).no_binary_name(true));
    let mut panel = super::ui::ParamPanel::from_command(T::INFO.name, &params, matches);
    let timings = ["shadow", "prefilter", "gbuffer", "ssao", "blur", "main", "frame"]
        .iter()
        .filter_map(|p| r.timings.stats(p).map(|s| (p.to_string(), format!("{:.2} ms", s.median))))
        .collect();
    let maps = r.technique.report()["shadow_maps"].as_array().cloned().unwrap_or_default();
    let bytes: u64 = maps.iter().filter_map(|m| m["bytes"].as_u64()).sum();
    let info = super::ui::PanelInfo {
        slides: T::INFO.slides.join(" "),
        timings,
        memory: format!("{:.1} MB", bytes as f64 / (1024.0 * 1024.0)),
        renderer: r.gpu.info.renderer.clone(),
    };
    super::ui::paint_over(&r.gpu.gl, &lit, &mut panel, &info)
}

/// The scene named by `--scene`, with the camera flags applied.
pub fn load_scene(common: &CommonArgs) -> anyhow::Result<Scene> {
    let mut scene = Scene::load(&common.scene, common.load_options())?;
    let cam = &mut scene.camera;
    if let Some(eye) = common.eye {
        cam.eye = eye;
    }
    if let Some(target) = common.target {
        cam.target = target;
    }
    if let Some(fov) = common.fov {
        cam.fov_y_deg = fov;
    }
    if cam.eye.distance(cam.target) <= 1e-6 * cam.eye.abs().max_element().max(1.0) {
        anyhow::bail!("the camera cannot look from --eye towards --target: they are the same point");
    }
    // Straight down (a top view) or straight up: the usual up vector is the view direction
    // itself, so screen-up becomes -z (north on the ground) instead.
    let forward = (cam.target - cam.eye).normalize();
    if forward.cross(cam.up).length() < 1e-4 {
        cam.up = if forward.y < 0.0 { glam::Vec3::NEG_Z } else { glam::Vec3::Z };
    }
    let bounds = scene.bounds;
    scene.camera.fit_depth_range(&bounds);
    check_setup(&scene, common)?;
    Ok(scene)
}

/// How far from the scene (in scene radii) an eye or a point light may be: further, and a
/// float32 depth range no longer tells the scene's parts apart.
pub const MAX_DISTANCE_IN_RADII: f32 = 1e4;

/// One check, before any GL or BVH work, that the numbers the run will use are finite and
/// sane: the scene's bounds, the camera's matrices, the light flags. Names the flag at fault.
pub fn check_setup(scene: &Scene, common: &CommonArgs) -> anyhow::Result<()> {
    let b = &scene.bounds;
    let radius = b.size().length() * 0.5;
    if !(b.min.is_finite() && b.max.is_finite() && radius.is_finite()) {
        anyhow::bail!("the scene's bounds are not finite numbers ({:?} to {:?})", b.min, b.max);
    }
    // In f64: the distance of 1e30,1e30,1e30 overflows float32.
    let far = |p: glam::Vec3| (p.as_dvec3().distance(b.center().as_dvec3()) / (radius as f64).max(1e-30)) as f32;
    let cam = &scene.camera;
    let eye_source = if common.eye.is_some() { "--eye" } else { "the scene's default camera" };
    if far(cam.eye) > MAX_DISTANCE_IN_RADII {
        anyhow::bail!("{eye_source} at {} is {:.3e} scene radii from the scene (at most {MAX_DISTANCE_IN_RADII}): its depth range would lose the scene in float32", fmt_vec(cam.eye), far(cam.eye));
    }
    let aspect = common.size.0 as f32 / common.size.1 as f32;
    if !cam.view().is_finite() || !cam.projection(aspect).is_finite() || !(cam.near > 0.0 && cam.far > cam.near) {
        anyhow::bail!(
            "the camera's matrices are not finite numbers (eye {}, target {}, near {}, far {})",
            fmt_vec(cam.eye),
            fmt_vec(cam.target),
            cam.near,
            cam.far
        );
    }
    if let Some(p) = common.light_pos {
        if far(p) > MAX_DISTANCE_IN_RADII {
            anyhow::bail!("--light-pos {} is {:.3e} scene radii from the scene (at most {MAX_DISTANCE_IN_RADII}): its depth range would lose every shadow in float32; use --light-dir for a light that far", fmt_vec(p), far(p));
        }
    }
    Ok(())
}

fn fmt_vec(v: glam::Vec3) -> String {
    format!("{:?},{:?},{:?}", v.x, v.y, v.z)
}

pub fn choose_light<T: TechniqueBuild>(common: &CommonArgs, scene: &Scene) -> Light {
    match (common.light_pos, common.light_dir) {
        (Some(position), _) => Light::Point { position },
        (None, Some(direction)) => Light::Directional { direction },
        (None, None) => T::default_light(scene),
    }
}

fn build_report(
    r: &Renderer,
    name: &str,
    common: &CommonArgs,
    outputs: &[String],
    errors: &[crate::gl::DebugMessage],
) -> serde_json::Value {
    let info = r.technique.info();
    let cam = &r.view.camera;
    let technique = r.technique.report();
    let mut timing = r.timings.to_json();
    let ratio = match (r.timings.stats("shadow"), r.timings.stats("shadow_floor")) {
        (Some(s), Some(f)) if f.median > 0.0 => Some(s.median / f.median),
        _ => None,
    };
    if let (Some(ratio), Some(obj)) = (ratio, timing.as_object_mut()) {
        obj.insert("shadow_to_floor_ratio".into(), json!(ratio));
    }
    let gl = &r.gpu.info;
    let mut report = json!({
        "example": name,
        "technique": info.name,
        "slides": info.slides,
        "backend": common.backend,
        "gl": {
            "renderer": gl.renderer, "version": gl.version, "vendor": gl.vendor, "glsl": gl.glsl,
            "device": gl.device, "max_texture_size": gl.max_texture_size,
            "khr_debug": r.gpu.debug.khr_debug, "errors": errors.iter().map(|e| &e.message).collect::<Vec<_>>(),
        },
        "size": [r.view.width, r.view.height],
        "scene": {
            "name": r.scene.name,
            "spec": common.scene,
            "triangles": r.scene.triangle_count(),
            "bbox": { "min": r.scene.bounds.min.to_array(), "max": r.scene.bounds.max.to_array() },
            "transform": { "scale": r.scene.transform.scale, "translation": r.scene.transform.translation.to_array() },
            "import": r.scene.import,
        },
        "camera": {
            "eye": cam.eye.to_array(), "target": cam.target.to_array(), "up": cam.up.to_array(),
            "fov_y_deg": cam.fov_y_deg, "near": cam.near, "far": cam.far,
            "view": mat4_json(&r.view.view), "projection": mat4_json(&r.view.projection),
        },
        "frames": common.frames,
        "path": common.path,
        "timing_ms": timing,
        "gpu_timer_ms": r.gpu_timer.to_json(),
        "gpu_timer_discarded": r.gpu_timer_discarded,
        "gpu_timer_note": if gl.software { "llvmpipe: GL_TIME_ELAPSED under-reports; use timing_ms (CPU, glFinish around each pass)" } else { "GL_TIME_ELAPSED per pass" },
        "outputs": outputs,
    });
    // The technique's own parts: params, light, shadow_maps.
    if let (Some(obj), serde_json::Value::Object(t)) = (report.as_object_mut(), technique) {
        let ordered: BTreeMap<_, _> = t.into_iter().collect();
        obj.extend(ordered);
    }
    report
}

pub fn write_json(path: &Path, value: &serde_json::Value) -> anyhow::Result<()> {
    write_atomic(path, (serde_json::to_string_pretty(value)? + "\n").as_bytes())
}

/// Removes `report.json` left in `out` by an earlier run before anything else is written.
pub fn remove_stale_report(out: &Path) -> anyhow::Result<()> {
    match std::fs::remove_file(out.join("report.json")) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(e).with_context(|| format!("cannot replace {}", out.join("report.json").display()))
        }
        _ => Ok(()),
    }
}
