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
use crate::reference::{self, LightModel, Receivers, Tracer};
use crate::scene::{Aabb, Light, LoadOptions, Scene};
use crate::techniques::{entry, Technique, TechniqueBuild};

use super::renderer::Renderer;
use super::scenarios;

pub type Claim = fn(&Lab) -> anyhow::Result<Finding>;

/// One slide point.
pub struct Section {
    pub id: &'static str,
    pub title: &'static str,
    /// The point, in the project's words.
    pub words: &'static str,
    /// Where to see the technique itself (an example's command line), if anywhere.
    pub see: &'static str,
    /// The test that calls the same experiment.
    pub test: &'static str,
    /// The experiments that judge or show it; none for a definition another section shows.
    pub claims: &'static [Claim],
    /// Cheap enough for `--quick` (seconds, not tens of seconds).
    pub quick: bool,
}

macro_rules! section {
    ($id:literal, $title:literal, $words:literal, $see:literal, $test:literal, [$($claim:expr),*], $quick:literal) => {
        Section { id: $id, title: $title, words: $words, see: $see, test: $test, claims: &[$($claim),*], quick: $quick }
    };
}

// One module per section of docs/LECTURE.md (and BEYOND.md), each with the section's rows of
// the page and the experiments that judge them; the shared lab is below.
pub mod ambient_occlusion;
pub mod beyond;
pub mod bias;
pub mod convolution;
pub mod directional_light;
pub mod esm;
pub mod filtering;
pub mod large_scenes;
pub mod pictures;
pub mod point_light;
pub mod vsm;

/// Every point, in the lecture's order, then BEYOND.md's.
pub fn sections() -> impl Iterator<Item = &'static Section> {
    [
        point_light::SECTIONS,
        directional_light::SECTIONS,
        filtering::SECTIONS,
        esm::SECTIONS,
        vsm::SECTIONS,
        convolution::SECTIONS,
        large_scenes::SECTIONS,
        ambient_occlusion::SECTIONS,
        beyond::SECTIONS,
        bias::SECTIONS,
    ]
    .into_iter()
    .flatten()
}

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

/// One picture of a finding: its file name in the page's folder, its caption, and the
/// height of the smallest text drawn into it (pixels), which the page shows at 11 CSS pixels
/// or more. An animation's frames follow the first in `frames`, `frame_ms` apart.
pub struct Picture {
    pub file: String,
    pub caption: String,
    pub image: RgbaImage,
    pub text_px: Option<u32>,
    pub frames: Vec<RgbaImage>,
    pub frame_ms: u16,
    /// The labels drawn into it (as [`crate::report::take_texts`] collected them).
    pub texts: Vec<String>,
    /// The names of the variants it shows (a scenario's rows, "pcf 5x5 plane bias"): a label
    /// that starts with one prints that variant's settings, which tests/scenarios.rs holds to
    /// the flags it runs with, not a figure of the run.
    pub variants: Vec<String>,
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

    /// Adds `image` as a picture. Its text size is the smallest text noted since the last
    /// picture was added ([`crate::report::note_text`]), so a picture's image is built just
    /// before it is added.
    pub fn picture(mut self, file: &str, caption: &str, image: RgbaImage) -> Finding {
        let (text_px, texts) = (crate::report::take_smallest_text(), crate::report::take_texts());
        let (file, caption) = (file.to_string(), caption.to_string());
        let variants = Vec::new();
        self.pictures.push(Picture { file, caption, image, text_px, frames: Vec::new(), frame_ms: 0, texts, variants });
        self
    }

    /// Adds an animation (an animated PNG looping over `frames`, `frame_ms` each; browsers
    /// without APNG show the first frame), its text size as for [`Finding::picture`].
    /// The animation comes after its first frame as a still (`NAME-still.png`), for print.
    pub fn animation(mut self, file: &str, caption: &str, mut frames: Vec<RgbaImage>, frame_ms: u16) -> Finding {
        let (text_px, texts) = (crate::report::take_smallest_text(), crate::report::take_texts());
        let image = frames.remove(0);
        let still = file.replace(".png", "-still.png");
        self.pictures.push(Picture {
            file: still,
            caption: "the animation's first frame, still".to_string(),
            image: image.clone(),
            text_px,
            frames: Vec::new(),
            frame_ms: 0,
            texts: texts.clone(),
            variants: Vec::new(),
        });
        let (file, caption) = (file.to_string(), caption.to_string());
        let variants = Vec::new();
        self.pictures.push(Picture { file, caption, image, text_px, frames, frame_ms, texts, variants });
        self
    }

    /// Adds `compare --scenario name`'s grid as a picture (its caption told the size) and its
    /// scores as numbers: what each tile's label prints.
    pub fn scenario(self, lab: &Lab, file: &str, caption: &str, name: &str) -> anyhow::Result<Finding> {
        let (image, rows) = lab.scenario_grid(name)?;
        let (w, h) = SCENARIO_SIZE;
        let scenario = scenarios::scenario(name)?;
        let ao = scenario.truth == scenarios::Truth::Ao;
        let mut f =
            self.picture(file, &format!("{caption} ({w}x{h}; compare --scenario {name} --size {w}x{h})"), image);
        if let Some(p) = f.pictures.last_mut() {
            p.variants = scenario.techniques.iter().map(|t| t.0.to_string()).collect();
        }
        for r in rows {
            f = f.number(&format!("{name}: region MAE, {}", r.label), r.region_mae);
            if !ao {
                f = f.number(&format!("{name}: region % wrong, {}", r.label), r.region_mismatch_pct);
            }
        }
        Ok(f)
    }

    /// The number recorded as `what` (the tests read them; panics on a name never recorded).
    pub fn value(&self, what: &str) -> f64 {
        self.numbers.iter().find(|(w, _)| w == what).map(|n| n.1).unwrap_or_else(|| panic!("no number '{what}'"))
    }

    pub fn holds(&self) -> bool {
        self.verdict == Verdict::Holds
    }
}

/// The view the page's scenario grids, and [`Lab::bleeding`] in the bleeding scenario's
/// view, are measured at.
pub const SCENARIO_SIZE: (u32, u32) = (640, 360);

/// Screen pixels per shadow-map texel over a view's receivers: the median and the 95th
/// percentile (D3's effective resolution).
#[derive(Clone, Copy, Debug)]
pub struct Density {
    pub median: f32,
    pub p95: f32,
}

/// One variant of a picture's row: its label, the registry entry and its flags.
pub type Variant<'a> = (&'a str, &'a str, &'a [&'a str]);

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
}

/// `img` magnified `k` times, nearest neighbour.
pub fn magnified(img: &RgbaImage, k: u32) -> RgbaImage {
    image::imageops::resize(img, img.width() * k, img.height() * k, image::imageops::FilterType::Nearest)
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

/// The error under the stacked occluders ([`RegionError`]) of each technique in `variants`
/// (its key in the result, the technique), drawn into `frame`'s view under `light`, against
/// the ray-traced truth: what the vsm, evsm and msm examples report for V8, V9, B1 and B2, so
/// that each section's printed command gives its figures; a sentence where the scene has no
/// stacked occluders.
pub fn stacked_bleeding_of(
    frame: &crate::techniques::Frame,
    light: Light,
    variants: Vec<(String, Box<dyn Technique>)>,
) -> anyhow::Result<serde_json::Value> {
    let Light::Directional { direction } = light else { return Ok("a point light: no stacked-occluder region".into()) };
    let pass = crate::techniques::MainPass::new(&frame.gpu.gl, frame.view.width, frame.view.height)?;
    let mut truth: Option<(Vec<f32>, Vec<bool>)> = None;
    let mut rows = serde_json::Map::new();
    for (key, mut technique) in variants {
        pass.render(frame, technique.as_mut());
        if truth.is_none() {
            let receivers = pass.receivers(frame.view);
            let Some(region) = stacked_region(frame.scene, &receivers, direction).filter(|r| r.iter().any(|&x| x))
            else {
                return Ok("this scene has no stacked_occluders".into());
            };
            truth =
                Some((reference::visibility(&Tracer::new(frame.scene), &receivers, light, LightModel::Hard), region));
        }
        let (reference, region) = truth.as_ref().context("no truth")?;
        rows.insert(key, serde_json::to_value(region_error(&pass.visibility(), reference, region))?);
    }
    Ok(serde_json::Value::Object(rows))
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
    // Text drawn before this claim belongs to none of its pictures.
    let _ = (crate::report::take_smallest_text(), crate::report::take_texts());
    let mut finding = f(lab)?;
    finding.gl_errors = lab.errors() - before;
    Ok(finding)
}

// ---------------------------------------------------------------------------------------------
// The examples' measurements: experiments across variants live here, with their sections
// ---------------------------------------------------------------------------------------------

/// report.json's `measurements` for the example of technique `T` run with `params`: the
/// experiments across variants of the technique come from its section's claims (PCF's filter
/// costs, ESM's E4, VSM's V7 and V9, PSM's two views, the AO sample sweeps, EVSM's float32
/// limit, PCSS's contact hardening); the technique's own `measurements` measure the frame it
/// drew.
pub fn example_measurements<T: TechniqueBuild>(
    r: &Renderer,
    params: &T::Params,
    out: &std::path::Path,
) -> anyhow::Result<serde_json::Value> {
    use crate::techniques::{esm::EsmParams, evsm::EvsmParams, gtao::GtaoParams, pcf::PcfParams};
    use crate::techniques::{pcss::PcssParams, psm::PsmParams, ssao::SsaoParams, vsm::VsmParams};
    let (frame, light, params) = (r.frame(), r.technique.light(), params as &dyn Any);
    if let Some(p) = params.downcast_ref::<PcfParams>() {
        filtering::pcf_example_measurements(&frame, light, p)
    } else if let Some(p) = params.downcast_ref::<EsmParams>() {
        esm::esm_example_measurements(&frame, light, p)
    } else if let Some(p) = params.downcast_ref::<VsmParams>() {
        vsm::vsm_example_measurements(&frame, light, p)
    } else if let Some(p) = params.downcast_ref::<PsmParams>() {
        large_scenes::psm_example_measurements(&frame, light, p)
    } else if let Some(p) = params.downcast_ref::<SsaoParams>() {
        ambient_occlusion::ssao_example_measurements(&frame, light, p)
    } else if let Some(p) = params.downcast_ref::<GtaoParams>() {
        ambient_occlusion::gtao_example_measurements(&frame, light, p)
    } else if let Some(p) = params.downcast_ref::<EvsmParams>() {
        beyond::evsm_example_measurements(&frame, light, p)
    } else if let Some(p) = params.downcast_ref::<PcssParams>() {
        beyond::pcss_example_measurements(r, p)
    } else if let Some(p) = params.downcast_ref::<crate::techniques::msm::MsmParams>() {
        beyond::msm_example_measurements(r, p)
    } else if let Some(p) = params.downcast_ref::<crate::techniques::bias::BiasMethodParams>() {
        bias::example_measurements(r, p, out)
    } else {
        r.technique.measurements(&frame, &r.main_pass)
    }
}

// ---------------------------------------------------------------------------------------------
// Regions of the default stage where the filtered techniques differ (V9, B1)
// ---------------------------------------------------------------------------------------------

/// The receivers whose ray towards the light crosses the box of the scene's
/// `stacked_occluders`: the region where V9's light bleeding shows.
pub fn stacked_region(scene: &Scene, receivers: &Receivers, direction: Vec3) -> Option<Vec<bool>> {
    let mesh = scene.meshes.iter().find(|m| m.name == "stacked_occluders")?;
    let b = Aabb::from_points(mesh.positions.iter().copied());
    let to_light = -direction.normalize();
    Some(
        receivers
            .points
            .iter()
            .map(|p| p.is_some_and(|(p, _)| p.y < b.min.y && ray_hits_box(p, to_light, &b)))
            .collect(),
    )
}

/// Contact shadows: the receivers facing the light whose ray towards it (the light travels
/// along `direction`) meets an occluder within `reach` scene units, as the ray tracer finds
/// it: where the gap between occluder and receiver is small, the exponential techniques leak
/// (E4). Faces turned away from the light are left out: they shadow themselves.
pub fn contact_region(scene: &Scene, receivers: &Receivers, direction: Vec3, reach: f32) -> Vec<bool> {
    let tracer = Tracer::new(scene);
    let to_light = -direction.normalize();
    (0..receivers.points.len())
        .map(|i| {
            receivers.points[i].is_some_and(|(p, n)| {
                if n.dot(to_light) <= 0.01 {
                    return false;
                }
                let origin = p + n * reference::ray_offset(&tracer, receivers, i);
                tracer.occluded(origin, to_light, reach)
            })
        })
        .collect()
}

fn ray_hits_box(origin: Vec3, dir: Vec3, b: &Aabb) -> bool {
    let inv = dir.recip();
    let (t0, t1) = ((b.min - origin) * inv, (b.max - origin) * inv);
    let (near, far) = (t0.min(t1).max_element(), t0.max(t1).min_element());
    far >= near.max(0.0)
}

/// Error inside a region: MAE, and the light that bleeds in (mean of max(0, v − v_ref)).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct RegionError {
    pub pixels: usize,
    pub mae: f64,
    pub excess_light: f64,
}

pub fn region_error(v: &[f32], truth: &[f32], region: &[bool]) -> RegionError {
    let idx: Vec<usize> = (0..v.len()).filter(|&i| region[i]).collect();
    let n = idx.len().max(1) as f64;
    RegionError {
        pixels: idx.len(),
        mae: idx.iter().map(|&i| (v[i] - truth[i]).abs() as f64).sum::<f64>() / n,
        excess_light: idx.iter().map(|&i| (v[i] - truth[i]).max(0.0) as f64).sum::<f64>() / n,
    }
}
