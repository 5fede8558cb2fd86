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
        let text_px = crate::report::take_smallest_text();
        let (file, caption) = (file.to_string(), caption.to_string());
        self.pictures.push(Picture { file, caption, image, text_px, frames: Vec::new(), frame_ms: 0 });
        self
    }

    /// Adds an animation (an animated PNG looping over `frames`, `frame_ms` each; browsers
    /// without APNG show the first frame), its text size as for [`Finding::picture`].
    /// The animation comes after its first frame as a still (`NAME-still.png`), for print.
    pub fn animation(mut self, file: &str, caption: &str, mut frames: Vec<RgbaImage>, frame_ms: u16) -> Finding {
        let text_px = crate::report::take_smallest_text();
        let image = frames.remove(0);
        let still = file.replace(".png", "-still.png");
        self.pictures.push(Picture {
            file: still,
            caption: "the animation's first frame, still".to_string(),
            image: image.clone(),
            text_px,
            frames: Vec::new(),
            frame_ms: 0,
        });
        let (file, caption) = (file.to_string(), caption.to_string());
        self.pictures.push(Picture { file, caption, image, text_px, frames, frame_ms });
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

    /// A scenario's grid (compare --scenario) at 640x360, halved to the page's column (1280
    /// pixels: each view 320 wide beside its crop, the crops magnified by an even factor so
    /// that they stay nearest-neighbour; labels 12 pixels tall).
    fn scenario_grid(&self, name: &str) -> anyhow::Result<RgbaImage> {
        let grid = scenarios::scenario(name)?.run(&self.gpu, (640, 360), 1, 2)?.grid;
        Ok(crate::report::shrink(&grid, 2))
    }

    /// The light that bleeds under the stacked occluders, made visible: for each registry
    /// entry, its view of the `bleeding` scenario (640x360) beside the scenario's region
    /// magnified, both painted with max(0, v − v_ref) × `gain` (dark none, heat up to red at
    /// 1 / gain) inside the ray-traced shadow, 3 pixels or more from its edge; the label gives
    /// the mean excess there in the region.
    fn excess_light(&self, entries: &[&str], gain: f32) -> anyhow::Result<RgbaImage> {
        let scenario = scenarios::scenario("bleeding")?;
        let mut tiles = Vec::new();
        for name in entries {
            let r = self.entry(name, scenario.scene()?, None, (640, 360), &[])?;
            let truth = r.reference(LightModel::Hard)?;
            let v = r.main_pass.visibility();
            let (w, h) = (r.view.width as u32, r.view.height as u32);
            // Inside the shadow only, 3 pixels or more from its edge: light there bled through
            // the occluders, where at the edge it is the blur's penumbra.
            let t = &truth.reference;
            let interior = |i: usize| {
                let (x, y) = ((i as u32 % w) as i32, (i as u32 / w) as i32);
                t[i] < 0.5
                    && (-3..=3).all(|dy| {
                        (-3..=3).all(|dx| {
                            let (nx, ny) = (x + dx, y + dy);
                            nx < 0
                                || ny < 0
                                || nx >= w as i32
                                || ny >= h as i32
                                || t[(ny as u32 * w + nx as u32) as usize] < 0.5
                        })
                    })
            };
            let excess: Vec<f32> =
                (0..v.len()).map(|i| if truth.mask[i] && interior(i) { (v[i] - t[i]).max(0.0) } else { 0.0 }).collect();
            let crop = scenario.crop(&r.view);
            let in_crop = |i: usize| {
                let (x, y) = ((i as u32) % w, (i as u32) / w);
                truth.mask[i] && x >= crop[0] && x < crop[0] + crop[2] && y >= crop[1] && y < crop[1] + crop[3]
            };
            let region: Vec<f32> = (0..excess.len()).filter(|&i| in_crop(i)).map(|i| excess[i]).collect();
            let mean = region.iter().sum::<f32>() / region.len().max(1) as f32;
            let lit = r.main_pass.lit();
            let picture = RgbaImage::from_fn(w, h, |x, y| {
                let e = excess[(y * w + x) as usize];
                // Below 1e-4 is rounding, not light: left dark.
                if e > 1e-4 {
                    crate::report::heat_color(e * gain)
                } else {
                    let p = lit.get_pixel(x, y).0;
                    image::Rgba([p[0] / 3, p[1] / 3, p[2] / 3, 255])
                }
            });
            tiles.push(Some(crate::report::Tile {
                image: crate::report::view_with_inset(&picture, None, crop, (w, h)),
                label: format!("{name}: light inside the shadow, x{gain}\nmean excess in the region {mean:.4}"),
            }));
        }
        Ok(crate::report::grid(tiles, 1, image::Rgba([20, 20, 24, 255])))
    }

    /// Each variant on `scene` (default light unless `light`) at `size`, a tile by `tile` (its
    /// image, the line under the label); `columns` a row.
    fn variant_grid(
        &self,
        scene: &Scene,
        light: Option<Light>,
        size: (u32, u32),
        variants: &[Variant],
        columns: usize,
        tile: impl Fn(&Renderer) -> anyhow::Result<(RgbaImage, String)>,
    ) -> anyhow::Result<RgbaImage> {
        let mut tiles = Vec::new();
        for (label, name, flags) in variants {
            let (image, line) = tile(&self.entry(name, scene.clone(), light, size, flags)?)?;
            tiles.push(Some(crate::report::Tile { image, label: format!("{label}\n{line}") }));
        }
        Ok(crate::report::grid(tiles, columns, image::Rgba([20, 20, 24, 255])))
    }

    /// Each variant's lit view with the error against the hard truth painted (false shadow
    /// red, missing blue), halved, beside the window where its errors are densest magnified
    /// 4x, labelled with the whole view's false and missing shadow (see [`Lab::variant_grid`]).
    pub fn error_views(
        &self,
        scene: &Scene,
        light: Option<Light>,
        size: (u32, u32),
        variants: &[Variant],
        columns: usize,
    ) -> anyhow::Result<RgbaImage> {
        self.variant_grid(scene, light, size, variants, columns, |r| {
            let truth = r.reference(LightModel::Hard)?;
            let v = r.main_pass.visibility();
            let o = crate::report::ErrorOverlay {
                visibility: &v,
                reference: &truth.reference,
                mask: &truth.mask,
                threshold: 0.5,
            };
            let (w, h) = size;
            let wrong: Vec<f32> = (0..v.len()).map(|i| if o.color(i).is_some() { 1.0 } else { 0.0 }).collect();
            let window = crate::report::heaviest_window(&wrong, w, h, (w / 8, h / 8));
            let image = crate::report::view_with_inset(&r.main_pass.lit(), Some(&o), window, (w / 2, h / 2));
            let m = truth.metrics;
            Ok((
                image,
                format!("false shadow {:.2}% (red), missing {:.2}% (blue)", m.false_shadow_pct, m.missing_shadow_pct),
            ))
        })
    }

    /// Each variant's screen pixels per shadow-map texel as a heat map (D3's effective
    /// resolution; blue sharp, red blocky), labelled with the median and the 95th percentile.
    pub fn density_views(
        &self,
        scene: &Scene,
        light: Option<Light>,
        size: (u32, u32),
        variants: &[Variant],
        columns: usize,
    ) -> anyhow::Result<RgbaImage> {
        self.variant_grid(scene, light, size, variants, columns, |r| {
            let (median, p95, per_pixel) = r.main_pass.texel_density().context("the technique measures no density")?;
            let image = crate::report::density_legend_image(&per_pixel, size.0, size.1);
            Ok((image, format!("screen px per texel: median {median:.2}, p95 {p95:.2}")))
        })
    }

    /// Close-ups of one shadow edge of `scene` (the one nearest the view's centre, zoomed
    /// `zoom` times, found on the first variant's frame), the same edge for every variant,
    /// each drawn at `size` and labelled; in one row.
    pub fn edge_close_ups(
        &self,
        scene: &Scene,
        size: (u32, u32),
        zoom: f32,
        variants: &[(String, &str, Vec<String>)],
    ) -> anyhow::Result<RgbaImage> {
        let mut seen_view = None;
        let mut tiles = Vec::new();
        for (label, name, flags) in variants {
            let flags: Vec<&str> = flags.iter().map(String::as_str).collect();
            let mut r = self.entry(name, scene.clone(), None, size, &flags)?;
            let zoomed = match seen_view {
                Some(v) => v,
                None => *seen_view.insert(r.main_pass.zoomed_on_shadow_edge(&r.view, zoom).context("no shadow edge")?),
            };
            let frame = crate::techniques::Frame { gpu: &r.gpu, scene: &r.scene, mesh: &r.mesh, view: &r.view };
            let seen = crate::techniques::Frame { view: &zoomed, ..frame };
            r.main_pass.render_seen_from(&frame, &seen, r.technique.as_mut());
            tiles.push(Some(crate::report::Tile { image: r.main_pass.lit(), label: label.clone() }));
        }
        Ok(crate::report::grid(tiles, variants.len(), image::Rgba([20, 20, 24, 255])))
    }

    /// An animation's frames: every variant on `scene` at `size` with the camera on `path`
    /// for `frames` frames, each frame the variants' `shot`s side by side, labelled.
    pub fn along_path(
        &self,
        scene: &Scene,
        size: (u32, u32),
        path: crate::scene::CameraPath,
        frames: u32,
        variants: &[Variant],
        shot: impl Fn(&Renderer) -> RgbaImage,
    ) -> anyhow::Result<Vec<RgbaImage>> {
        let mut renderers = Vec::new();
        for (_, name, flags) in variants {
            let e = entry(name).with_context(|| format!("no registry entry {name}"))?;
            let flags: Vec<String> = flags.iter().map(|s| s.to_string()).collect();
            let mut r =
                Renderer::new(self.gpu.clone(), scene.clone(), size, |gpu, scene| e.build(gpu, scene, None, &flags))?;
            r.set_path(path, frames)?;
            renderers.push(r);
        }
        let mut out = Vec::new();
        for i in 0..frames {
            let mut tiles = Vec::new();
            for (r, (label, ..)) in renderers.iter_mut().zip(variants) {
                r.render_frame();
                tiles.push(Some(crate::report::Tile {
                    image: shot(r),
                    label: format!("{label}\nframe {}/{frames}", i + 1),
                }));
            }
            out.push(crate::report::grid(tiles, variants.len(), image::Rgba([20, 20, 24, 255])));
        }
        Ok(out)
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
    let _ = crate::report::take_smallest_text();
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
