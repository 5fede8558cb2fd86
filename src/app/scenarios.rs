//! `compare --scenario NAME`: the views where the techniques differ. At the default stage's
//! full view most differences are a fraction of a percent of the pixels and invisible in a
//! grid; each scenario stages one lecture point — a scene, a camera, a light and a region of
//! interest — and shows every tile beside a magnified crop of that region (nearest neighbour,
//! at least 4×) with the error painted over it: red where the technique shadows what the
//! ground truth lights (false shadow), blue where it lights what the truth shadows (missing).
//! Each scenario writes `SCENARIO/grid.png`, `report.md` and `report.json`, scored on the
//! region.

use std::path::Path;
use std::rc::Rc;

use anyhow::Context as _;
use glam::{Vec3, Vec4Swizzles};
use image::{Rgba, RgbaImage};
use serde_json::json;

use crate::gl::Gpu;
use crate::reference::LightModel;
use crate::report::{gray_image, grid, save_png, view_with_inset, write_atomic, ErrorOverlay, Tile};
use crate::scene::{LoadOptions, Scene, View};
use crate::techniques::entry;

use super::output::write_json;
use super::renderer::{ReferenceResult, Renderer};

/// compare's flags (by id, space-separated) a scenario refuses as idle: it stages its own scenes, views, lights and
/// techniques.
pub const STAGED_FLAGS: &str = "scene techniques light tune tune_budget shadow_size soft_angle no_soft \
    eye target fov camera_near camera_far light_pos light_dir reference reference_soft \
    reference_samples path raw no_ground crease ui window timing";

/// Where a scenario looks closely.
#[derive(Clone, Copy, Debug)]
pub enum Region {
    /// A world-space box (min, max); the crop is its projection.
    World(Vec3, Vec3),
    /// A rectangle of the image, as fractions of its width and height (x0, y0, x1, y1; y down).
    Screen([f32; 4]),
}

/// The ground truth a scenario scores against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Truth {
    Hard,
    /// An area light of this radius (degrees for the directional light).
    Soft(f32),
    /// Ray-traced AO at each technique's radius.
    Ao,
}

/// One named setup.
pub struct Scenario {
    pub name: &'static str,
    /// What it shows, with the slide ids.
    pub about: &'static str,
    pub scene: &'static str,
    pub eye: Vec3,
    pub target: Vec3,
    pub fov: f32,
    /// The directional light's direction (None: the scene's own).
    pub light_dir: Option<Vec3>,
    pub region: Region,
    pub truth: Truth,
    /// The tiles: (label, registry entry, extra flags).
    pub techniques: &'static [(&'static str, &'static str, &'static [&'static str])],
    /// The smallest spread of region MAE between the best and the worst technique that shows a
    /// difference (the test's margin, from measurement).
    pub margin: f64,
    /// What `about` claims, as (better, worse) tile labels by region MAE: checked on every run
    /// (report.md says which hold) and by the scenario test at 640x360.
    pub expects: &'static [(&'static str, &'static str)],
}

/// Every scenario, in lecture order.
pub static SCENARIOS: &[Scenario] = &[
    Scenario {
        name: "acne",
        about: "a grazing light on the sphere and the torus: without a depth bias the receivers shadow themselves (F-series bias, V7)",
        scene: "default",
        eye: Vec3::new(3.6, 1.4, 3.4),
        target: Vec3::new(1.4, 0.5, 0.8),
        fov: 40.0,
        light_dir: Some(Vec3::new(-1.0, -0.16, -0.35)),
        region: Region::World(Vec3::new(-0.3, 0.0, -0.7), Vec3::new(3.4, 1.7, 2.2)),
        truth: Truth::Hard,
        techniques: &[
            ("no bias", "directional_shadows:visible", &["--bias-slope", "0", "--bias-constant", "0"]),
            ("glPolygonOffset 2, 4", "directional_shadows:visible", &[]),
            ("pcf 5x5 without plane bias", "pcf:grid", &["--plane-bias", "false"]),
            ("pcf 5x5 plane bias", "pcf:grid", &[]),
            ("vsm without the moment bias", "vsm", &["--moment-bias", "false"]),
            ("vsm", "vsm", &[]),
        ],
        // Measured at 640x360, spread of region MAE 0.332: no bias 0.338 against polygon offset 0.006.
        margin: 0.25,
        expects: &[("glPolygonOffset 2, 4", "no bias"), ("pcf 5x5 plane bias", "pcf 5x5 without plane bias")],
    },
    Scenario {
        name: "contact",
        about: "the floating plate 5 cm over the ground from a low camera: a large bias detaches its shadow (peter-panning); ESM and convolution maps leak light near contacts (E4, C2)",
        scene: "default",
        eye: Vec3::new(1.2, 0.55, 5.2),
        target: Vec3::new(0.0, 0.05, 2.9),
        fov: 40.0,
        light_dir: None,
        region: Region::World(Vec3::new(-0.9, 0.0, 2.1), Vec3::new(0.9, 0.15, 3.7)),
        truth: Truth::Hard,
        techniques: &[
            ("polygon offset 2, 4", "directional_shadows:visible", &[]),
            ("offset 20, 20000: peter-panning", "directional_shadows:visible", &["--bias-slope", "20", "--bias-constant", "20000"]),
            ("esm", "esm", &[]),
            ("convolution", "convolution_shadows", &[]),
            ("vsm", "vsm", &[]),
            ("evsm", "evsm", &[]),
        ],
        // Measured at 640x360, spread of region MAE 0.049: convolution 0.052 against polygon offset 0.003.
        margin: 0.037,
        expects: &[("polygon offset 2, 4", "offset 20, 20000: peter-panning"), ("polygon offset 2, 4", "esm"), ("polygon offset 2, 4", "convolution")],
    },
    Scenario {
        name: "bleeding",
        about: "the stacked occluders: under two casters at different depths VSM's bound lets light through (V9); EVSM and MSM bleed less (B1, B2)",
        scene: "default",
        eye: Vec3::new(-1.6, 1.2, 0.2),
        target: Vec3::new(-4.0, 0.0, -2.4),
        fov: 45.0,
        light_dir: None,
        // The ground under both plates' shadows (the upper's offset by the light to -x, -z).
        region: Region::World(Vec3::new(-5.2, 0.0, -3.6), Vec3::new(-3.0, 0.02, -1.5)),
        truth: Truth::Hard,
        techniques: &[
            ("vsm", "vsm", &[]),
            ("vsm, reduction 0.3", "vsm:bleed-reduction", &[]),
            ("evsm2", "evsm:2", &[]),
            ("evsm4", "evsm", &[]),
            ("msm", "msm", &[]),
            ("esm", "esm", &[]),
        ],
        // Measured at 640x360, spread of region MAE 0.0014: VSM 0.0058 against VSM with reduction 0.0044 (EVSM4 0.0054, MSM 0.0055).
        margin: 0.001,
        expects: &[("evsm4", "vsm"), ("msm", "vsm"), ("vsm, reduction 0.3", "vsm")],
    },
    Scenario {
        name: "aliasing",
        about: "long, thin shadows seen from near the ground looking far: the box fitted to the scene wastes texels, the visible fit spends them where the camera looks and its tight axes more so; the cascades' 2x2 PCF softens the edges, fewer pixels wrong at a higher MAE (F1, D4-D7, L5)",
        scene: "default",
        eye: Vec3::new(5.5, 0.5, 6.0),
        target: Vec3::new(0.5, 0.0, 2.0),
        fov: 40.0,
        light_dir: None,
        region: Region::World(Vec3::new(-0.4, 0.0, 1.5), Vec3::new(1.6, 0.1, 3.2)),
        truth: Truth::Hard,
        techniques: &[
            ("fit to the scene", "directional_shadows:scene", &["--shadow-size", "512"]),
            ("fit to the visible", "directional_shadows:visible", &["--shadow-size", "512"]),
            ("visible, tight axes", "directional_shadows:visible+tight", &["--shadow-size", "512"]),
            ("cascades", "cascaded_shadows", &["--shadow-size", "512"]),
        ],
        // Measured at 640x360 on the receivers whose shading depends on visibility, spread of
        // region MAE 0.0037: cascades 0.0095 (their 2x2 PCF's soft edge) against the tight
        // visible fit 0.0058 (scene fit 0.0079). Counting the faces edge-on to the light too, as
        // the region did until 12-22, it was 0.0070.
        margin: 0.0027,
        expects: &[("fit to the visible", "fit to the scene"), ("visible, tight axes", "fit to the visible")],
    },
    Scenario {
        name: "large",
        about: "the 1.2 km street with the camera looking down its length towards the light, 27 degrees over the horizon (L4's worst view): one uniform map against PSM, LiSPSM and the cascades on the near street; SDSM's tight cascades beat the uniform map there (L1-L6, B4)",
        scene: "large",
        eye: Vec3::new(0.0, 1.7, 0.0),
        target: Vec3::new(0.0, 1.2, -60.0),
        fov: 60.0,
        // Travelling towards +z, against the camera's gaze (-z): the light is ahead. Until 12-22
        // it travelled towards -z, the light behind the camera, not the view the sentence names.
        light_dir: Some(Vec3::new(0.0, -0.45, 0.89)),
        region: Region::Screen([0.08, 0.52, 0.45, 0.68]),
        truth: Truth::Hard,
        techniques: &[
            ("uniform", "psm:uniform", &[]),
            ("psm", "psm:psm", &[]),
            ("lispsm", "psm:lispsm", &[]),
            ("cascades", "cascaded_shadows", &[]),
            ("cascades, sdsm", "cascaded_shadows:sdsm", &[]),
        ],
        // Measured at 640x360 on the receivers whose shading depends on visibility, spread of
        // region MAE 0.0046: PSM 0.0082 against SDSM 0.0036 (uniform 0.0062, LiSPSM 0.0064,
        // cascades 0.0066). The walls along the street are edge-on to this light (N·L = 0):
        // they shade the same lit or shadowed and are not scored.
        margin: 0.0034,
        expects: &[("cascades, sdsm", "uniform")],
    },
    Scenario {
        name: "soft",
        about: "a 2-degree sun: the ray-traced penumbra is narrow at the boxes' feet and wide under the floating plates; PCSS follows it, fixed filters blur every edge alike (B3, F6, V, E)",
        scene: "default",
        eye: Vec3::new(-0.2, 2.6, 5.2),
        target: Vec3::new(-2.0, 0.3, 1.6),
        fov: 45.0,
        light_dir: None,
        region: Region::World(Vec3::new(-3.8, 0.0, 0.3), Vec3::new(-0.6, 0.1, 3.6)),
        truth: Truth::Soft(2.0),
        techniques: &[
            ("pcss", "pcss", &["--light-angle", "2"]),
            ("pcf 2x2", "pcf:hardware", &[]),
            ("pcf 5x5", "pcf:grid", &[]),
            ("vsm", "vsm", &[]),
            ("esm", "esm", &[]),
            ("msm", "msm", &[]),
        ],
        // Measured at 640x360, spread of region MAE 0.0044: 5x5 PCF 0.0068 against PCSS 0.0024.
        margin: 0.0033,
        expects: &[("pcss", "pcf 2x2"), ("pcss", "pcf 5x5"), ("pcss", "vsm"), ("pcss", "esm"), ("pcss", "msm")],
    },
    Scenario {
        name: "ao",
        about: "the niche and its floor: screen-space AO sees only the depth buffer, GTAO integrates the horizons and beats both SSAO variants, baking traces the scene and beats GTAO (A1-A10, B5)",
        scene: "default",
        eye: Vec3::new(-2.2, 1.3, 4.6),
        target: Vec3::new(-4.6, 0.5, 3.6),
        fov: 45.0,
        light_dir: None,
        region: Region::World(Vec3::new(-5.3, 0.0, 2.8), Vec3::new(-3.9, 1.5, 4.4)),
        truth: Truth::Ao,
        techniques: &[
            ("ssao hemisphere", "ssao:hemisphere", &[]),
            ("ssao crytek", "ssao:crytek", &[]),
            ("gtao", "gtao", &[]),
            ("baked", "ao_bake", &["--samples", "16"]),
        ],
        // Measured at 640x360, spread of region MAE 0.083: SSAO crytek 0.121 against baked 0.038 (GTAO 0.078).
        margin: 0.063,
        expects: &[("gtao", "ssao hemisphere"), ("gtao", "ssao crytek"), ("baked", "gtao")],
    },
];

/// The scenario called `name`, or the sentence listing them.
pub fn scenario(name: &str) -> anyhow::Result<&'static Scenario> {
    SCENARIOS.iter().find(|s| s.name == name).ok_or_else(|| {
        let names: Vec<_> = SCENARIOS.iter().map(|s| s.name).collect();
        anyhow::anyhow!("unknown scenario '{name}': use default, all or one of {}", names.join(", "))
    })
}

/// What one technique measured in a scenario.
pub struct ScenarioRow {
    pub label: &'static str,
    pub entry: &'static str,
    /// Over the region's receivers: MAE and the % on the wrong side of 0.5.
    pub region_mae: f64,
    pub region_mismatch_pct: f64,
    /// Over the whole view, the comparison's score: mismatch % for shadows, AO MAE for AO.
    pub whole_view: f64,
    pub gl_errors: usize,
}

/// A scenario's results: the rows, the crop rectangle (pixels: x, y, w, h), the window of it
/// the insets magnify, and the pictures.
pub struct ScenarioResult {
    pub rows: Vec<ScenarioRow>,
    pub crop: [u32; 4],
    pub inset: [u32; 4],
    pub region_pixels: usize,
    pub grid: RgbaImage,
}

impl Scenario {
    /// `expects` judged on `rows`: per pair, the sentence with the run's numbers and whether
    /// it holds (a label missing from the rows does not).
    pub fn checked(&self, rows: &[ScenarioRow]) -> Vec<(String, bool)> {
        let mae = |label: &str| rows.iter().find(|r| r.label == label).map(|r| r.region_mae);
        self.expects
            .iter()
            .map(|&(better, worse)| match (mae(better), mae(worse)) {
                (Some(b), Some(w)) => (format!("{better} below {worse} in region MAE ({b:.4} < {w:.4})"), b < w),
                _ => (format!("{better} below {worse}: a tile the scenario does not have"), false),
            })
            .collect()
    }

    /// The scene with the scenario's camera and light.
    pub fn scene(&self) -> anyhow::Result<Scene> {
        let mut scene = Scene::load(self.scene, LoadOptions::default())?;
        scene.camera.eye = self.eye;
        scene.camera.target = self.target;
        scene.camera.fov_y_deg = self.fov;
        if let Some(d) = self.light_dir {
            scene.light_dir = d.normalize();
        }
        let bounds = scene.bounds;
        scene.camera.fit_depth_range(&bounds);
        Ok(scene)
    }

    /// The region as a pixel rectangle (x, y, w, h) of a `view`, clipped to it, at least 8
    /// pixels a side.
    pub fn crop(&self, view: &View) -> [u32; 4] {
        let (w, h) = (view.width as f32, view.height as f32);
        let [x0, y0, x1, y1] = match self.region {
            Region::Screen(f) => [f[0] * w, f[1] * h, f[2] * w, f[3] * h],
            Region::World(lo, hi) => {
                let vp = view.view_projection();
                let mut r = [f32::INFINITY, f32::INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY];
                for i in 0..8 {
                    let c = Vec3::new(
                        if i & 1 == 0 { lo.x } else { hi.x },
                        if i & 2 == 0 { lo.y } else { hi.y },
                        if i & 4 == 0 { lo.z } else { hi.z },
                    );
                    let clip = vp * c.extend(1.0);
                    if clip.w <= 0.0 {
                        continue;
                    }
                    let ndc = clip.xy() / clip.w;
                    let (px, py) = ((ndc.x * 0.5 + 0.5) * w, (0.5 - ndc.y * 0.5) * h);
                    r = [r[0].min(px), r[1].min(py), r[2].max(px), r[3].max(py)];
                }
                r
            }
        };
        // A view narrower than the crop's 8 pixels (refused by `run`) clamps into what exists.
        let clamp = |v: f32, hi: f32| v.clamp(0.0, hi.max(0.0));
        let (x0, y0, x1, y1) = (clamp(x0, w - 8.0), clamp(y0, h - 8.0), clamp(x1, w), clamp(y1, h));
        [x0 as u32, y0 as u32, ((x1 - x0).max(8.0)) as u32, ((y1 - y0).max(8.0)) as u32]
    }

    /// How far a pixel must be from the truth to be painted: across 0.5 for a shadow (lit
    /// against shadowed); for AO a difference of 0.15, which the composite shows plainly.
    pub fn overlay_threshold(&self) -> f32 {
        if matches!(self.truth, Truth::Ao) {
            0.15
        } else {
            0.5
        }
    }

    /// The errors of `visibility` against `truth` as the tiles paint them, on the scored
    /// receivers.
    fn overlay<'a>(&self, visibility: &'a [f32], truth: &'a ReferenceResult) -> ErrorOverlay<'a> {
        ErrorOverlay {
            visibility,
            reference: &truth.reference,
            mask: &truth.scored,
            threshold: self.overlay_threshold(),
        }
    }

    fn model(&self) -> LightModel {
        match self.truth {
            Truth::Soft(radius) => LightModel::Soft { radius, samples: 64 },
            Truth::Hard | Truth::Ao => LightModel::Hard,
        }
    }

    /// The default stage as a scenario: its own camera and light, the whole view the region.
    /// The scoreboard's first stage, where the goldens also look.
    pub fn default_stage() -> anyhow::Result<Scenario> {
        let camera = Scene::load("default", LoadOptions::default())?.camera;
        Ok(Scenario {
            name: "default",
            about: "the default stage, its own camera and light; the region is the whole view",
            scene: "default",
            eye: camera.eye,
            target: camera.target,
            fov: camera.fov_y_deg,
            light_dir: None,
            region: Region::Screen([0.0, 0.0, 1.0, 1.0]),
            truth: Truth::Hard,
            techniques: &[],
            margin: 0.0,
            expects: &[],
        })
    }

    /// Renders registry entry `name` with `flags` on the scenario's `scene` at `size`
    /// (`frames` frames) and scores it against the truth on the region: the renderer (for
    /// its pictures), the truth and the score.
    pub fn score(
        &self,
        gpu: &Rc<Gpu>,
        scene: &Scene,
        size: (u32, u32),
        frames: u32,
        name: &str,
        flags: &[String],
    ) -> anyhow::Result<(Renderer, ReferenceResult, RegionScore)> {
        let e = entry(name).with_context(|| format!("scenario {}: no registry entry {name}", self.name))?;
        let errors_before = gpu.errors().len();
        let mut r = Renderer::new(gpu.clone(), scene.clone(), size, |gpu, scene| e.build(gpu, scene, None, flags))?;
        for _ in 0..frames.max(1) {
            r.render_frame();
        }
        let truth = r.reference(self.model())?;
        let crop = self.crop(&r.view);
        let visibility = r.main_pass.visibility();
        let w = size.0 as usize;
        let in_crop = |i: usize| {
            let (x, y) = ((i % w) as u32, (i / w) as u32);
            x >= crop[0] && x < crop[0] + crop[2] && y >= crop[1] && y < crop[1] + crop[3]
        };
        // The receivers whose shading depends on visibility, as the whole-view score counts
        // them: a face edge-on to the light (the street's walls, parallel to its light)
        // shades the same lit or shadowed, and its shadow-map test is a coin toss (the map
        // sees the wall as a line); the ray tracer's, too.
        let region: Vec<usize> = (0..visibility.len()).filter(|&i| truth.scored[i] && in_crop(i)).collect();
        let n = region.len().max(1) as f64;
        let error = |i: &usize| (visibility[*i] - truth.reference[*i]).abs();
        let score = RegionScore {
            mae: region.iter().map(|i| error(i) as f64).sum::<f64>() / n,
            mismatch_pct: 100.0 * region.iter().filter(|i| error(i) > 0.5).count() as f64 / n,
            whole_view: truth.ao.map_or(truth.metrics.mismatch_pct, |a| a.mae),
            crop,
            region_pixels: region.len(),
            gl_errors: gpu.errors().len() - errors_before,
        };
        Ok((r, truth, score))
    }

    /// Renders every technique of the scenario at `size` (`frames` frames each), scores it
    /// against the truth on the region and lays out the grid, `columns` tiles a row, each view
    /// beside its inset magnified `zoom` times (at least [`crate::report::INSET_ZOOM`]): the
    /// region itself when it is that small, else its window where the tiles are most often
    /// wrong, the same window on every tile.
    pub fn run(
        &self,
        gpu: &Rc<Gpu>,
        size: (u32, u32),
        frames: u32,
        columns: usize,
        zoom: u32,
    ) -> anyhow::Result<ScenarioResult> {
        check_size(size)?;
        let scene = self.scene()?;
        let (w, h) = size;
        let mut rows = Vec::new();
        // Each tile's frame and its own truth (AO's is traced at the technique's radius).
        let mut shots = Vec::new();
        let (mut crop, mut region_pixels) = ([0, 0, w, h], 0);
        for &(label, name, flags) in self.techniques {
            let flags: Vec<String> = flags.iter().map(|f| f.to_string()).collect();
            let (r, truth, score) = self
                .score(gpu, &scene, size, frames, name, &flags)
                .with_context(|| format!("scenario {}: {label}", self.name))?;
            (crop, region_pixels) = (score.crop, score.region_pixels);
            shots.push((r.main_pass.lit(), r.main_pass.visibility(), truth));
            rows.push(ScenarioRow {
                label,
                entry: name,
                region_mae: score.mae,
                region_mismatch_pct: score.mismatch_pct,
                whole_view: score.whole_view,
                gl_errors: score.gl_errors,
            });
        }
        // Where the tiles are wrong most often: the inset for a region larger than it.
        let wrong: Vec<f32> = (0..(w * h) as usize)
            .map(|i| shots.iter().filter(|(_, v, t)| self.overlay(v, t).color(i).is_some()).count() as f32)
            .collect();
        let inset = crate::report::inset_window(&wrong, w, h, crop, zoom.max(crate::report::INSET_ZOOM));
        let (_, _, truth) = shots.first().context("a scenario without techniques")?;
        let label = match self.truth {
            Truth::Hard => "ray-traced reference".to_string(),
            Truth::Soft(r) => format!("ray-traced reference, a {r} deg sun"),
            Truth::Ao => "ray-traced AO".to_string(),
        };
        let mut tiles = vec![Some(Tile {
            image: view_with_inset(&gray_image(&truth.reference, w, h), None, inset, (w, h)),
            label,
        })];
        for ((lit, visibility, truth), row) in shots.iter().zip(&rows) {
            let metric = if matches!(self.truth, Truth::Ao) {
                format!("region AO MAE {:.3}", row.region_mae)
            } else {
                format!("region MAE {:.3}, {:.1}% wrong", row.region_mae, row.region_mismatch_pct)
            };
            tiles.push(Some(Tile {
                image: view_with_inset(lit, Some(&self.overlay(visibility, truth)), inset, (w, h)),
                label: format!("{} ({})\n{metric}", row.label, row.entry),
            }));
        }
        Ok(ScenarioResult { rows, crop, inset, region_pixels, grid: grid(tiles, columns, Rgba([20, 20, 24, 255])) })
    }
}

/// The smallest view a scenario renders: its crop is at least 8 pixels a side, and at 64x36
/// every scenario's region still holds receivers (`compare --scenario all --size 64x36`).
pub const MIN_SIZE: (u32, u32) = (64, 36);

/// Refuses a view smaller than [`MIN_SIZE`], in one sentence.
pub fn check_size(size: (u32, u32)) -> anyhow::Result<()> {
    let (min_w, min_h) = MIN_SIZE;
    anyhow::ensure!(
        size.0 >= min_w && size.1 >= min_h,
        "--size {}x{} is too small for a scenario: its region is a crop of at least 8 pixels a side, magnified beside the view; give at least {min_w}x{min_h}",
        size.0,
        size.1
    );
    Ok(())
}

/// One entry's score on a stage, over the region's receivers whose shading depends on
/// visibility (every receiver for AO): MAE and the % on the wrong side of 0.5; and over the
/// whole view, the comparison's score (mismatch % for a shadow, AO MAE for AO).
pub struct RegionScore {
    pub mae: f64,
    pub mismatch_pct: f64,
    pub whole_view: f64,
    /// The region's pixel rectangle (x, y, w, h) and its scored receivers.
    pub crop: [u32; 4],
    pub region_pixels: usize,
    pub gl_errors: usize,
}

/// Runs `names` (a scenario or "all") into `out/NAME/`.
pub fn run_named(gpu: &Rc<Gpu>, name: &str, size: (u32, u32), frames: u32, out: &Path) -> anyhow::Result<()> {
    let list: Vec<&Scenario> = if name == "all" { SCENARIOS.iter().collect() } else { vec![scenario(name)?] };
    // Each scenario's report.json is written last; those of an earlier run go first, so that
    // a run stopped halfway leaves none beside this run's pictures.
    for s in &list {
        super::output::remove_stale_report(&out.join(s.name))?;
    }
    for s in list {
        let result = s.run(gpu, size, frames, 2, crate::report::INSET_ZOOM)?;
        let dir = out.join(s.name);
        std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        save_png(&dir.join("grid.png"), &result.grid)?;
        let (legend, whole) = if matches!(s.truth, Truth::Ao) {
            (
                "Red in the crops: AO darker than the truth by more than 0.15; blue: lighter by more than 0.15.",
                "whole view AO MAE",
            )
        } else {
            ("Red in the crops: false shadow; blue: missing shadow.", "whole view % wrong")
        };
        let mut md = format!(
            "# Scenario `{}`\n\n{}\n\nRegion of interest: {} receiver pixels in the crop (x {}, y {}, {}x{}) at {}x{}; each tile's inset magnifies {} (x {}, y {}, {}x{}), {}x nearest neighbour. {legend}\n\n| tile | entry | region MAE | region % wrong | {whole} |\n|---|---|---|---|---|\n",
            s.name, s.about, result.region_pixels, result.crop[0], result.crop[1], result.crop[2], result.crop[3], size.0, size.1,
            if result.inset == result.crop { "the whole crop" } else { "the crop's window where the tiles are most often wrong" },
            result.inset[0], result.inset[1], result.inset[2], result.inset[3],
            crate::report::inset_zoom(result.inset, size)
        );
        for r in &result.rows {
            md += &format!(
                "| {} | {} | {:.4} | {:.2} | {:.3} |\n",
                r.label, r.entry, r.region_mae, r.region_mismatch_pct, r.whole_view
            );
        }
        let checked = s.checked(&result.rows);
        if !checked.is_empty() {
            md += "\nWhat the sentence above claims, checked on this run's table:\n\n";
            for (sentence, holds) in &checked {
                md += &format!("- {sentence}: {}\n", if *holds { "holds" } else { "**does not hold**" });
            }
        }
        for (sentence, _) in checked.iter().filter(|c| !c.1) {
            eprintln!(
                "compare --scenario {}: the scenario's sentence claims {sentence}, which does not hold on this run",
                s.name
            );
        }
        write_atomic(&dir.join("report.md"), md.as_bytes())?;
        let rows: Vec<_> = result
            .rows
            .iter()
            .map(|r| json!({ "label": r.label, "entry": r.entry, "region_mae": r.region_mae, "region_mismatch_pct": r.region_mismatch_pct, "whole_view": r.whole_view, "gl_errors": r.gl_errors }))
            .collect();
        write_json(
            &dir.join("report.json"),
            &json!({
                "example": "compare",
                "scenario": s.name,
                "about": s.about,
                "size": [size.0, size.1],
                "crop": result.crop,
                "inset": result.inset,
                "region_pixels": result.region_pixels,
                "techniques": rows,
                "expects": checked.iter().map(|(sentence, holds)| json!({ "claim": sentence, "holds": holds })).collect::<Vec<_>>(),
                "outputs": ["grid.png", "report.md", "report.json"],
            }),
        )?;
        println!("compare --scenario {}: wrote grid.png, report.md, report.json to {}", s.name, dir.display());
    }
    Ok(())
}
