//! The lab's pictures: the grids a section shows, each returned with what it measured, so
//! the numbers a section prints are the ones its picture's labels print (one number, one run).

use anyhow::Context as _;
use image::RgbaImage;

use super::{region_error, scenarios, stacked_region, Density, Lab, RegionError, Variant, SCENARIO_SIZE};
use crate::app::renderer::Renderer;
use crate::reference::{LightModel, VisibilityMetrics};
use crate::scene::{Light, Scene};
use crate::techniques::entry;

impl Lab {
    /// A scenario's grid (compare --scenario) at [`SCENARIO_SIZE`], halved to the page's
    /// column (1280 pixels: each view 320 wide beside its inset, magnified 8x so that it is
    /// still 4x, nearest neighbour, once halved; labels 12 pixels tall), and its rows.
    pub(super) fn scenario_grid(&self, name: &str) -> anyhow::Result<(RgbaImage, Vec<scenarios::ScenarioRow>)> {
        let zoom = 2 * crate::report::INSET_ZOOM;
        let result = scenarios::scenario(name)?.run(&self.gpu, SCENARIO_SIZE, 1, 2, zoom)?;
        Ok((crate::report::shrink(&result.grid, 2), result.rows))
    }

    /// V8, V9, B1 and B2's one experiment: the light that bleeds under the stacked occluders,
    /// measured and made visible. Each variant on the default stage seen from `compare
    /// --scenario bleeding`'s camera at [`SCENARIO_SIZE`]; on the receivers whose ray to the
    /// light crosses the occluders' box ([`stacked_region`]) the error against the ray-traced
    /// truth ([`RegionError`]: the numbers the sections print), and the picture: the view
    /// painted with max(0, v − v_ref) × `gain` there (dark none, heat up to red at 1 / gain;
    /// the filtered techniques' penumbra, brighter than the hard truth, counts too)
    /// beside the window of it where the first variant bleeds most, magnified 4x, the same
    /// window on every tile; each label prints its variant's mean excess.
    pub fn bleeding(&self, variants: &[Variant], gain: f32) -> anyhow::Result<(RgbaImage, Vec<RegionError>)> {
        let scene = scenarios::scenario("bleeding")?.scene()?;
        let (w, h) = SCENARIO_SIZE;
        let mut shots = Vec::new();
        for (label, name, flags) in variants {
            let r = self.entry(name, scene.clone(), None, (w, h), flags)?;
            let truth = r.reference(LightModel::Hard)?;
            let v = r.main_pass.visibility();
            let receivers = r.main_pass.receivers(&r.view);
            let region = stacked_region(&r.scene, &receivers, r.scene.light_dir).context("no stacked occluders")?;
            let excess: Vec<f32> =
                (0..v.len()).map(|i| if region[i] { (v[i] - truth.reference[i]).max(0.0) } else { 0.0 }).collect();
            let error = region_error(&v, &truth.reference, &region);
            shots.push((*label, r.main_pass.lit(), excess, region, error));
        }
        let (_, _, first, region, _) = shots.first().context("no variants")?;
        // The region's bounding rectangle, then its window where the first variant bleeds most.
        let (mut lo, mut hi) = ((w, h), (0, 0));
        for i in (0..region.len()).filter(|&i| region[i]) {
            let (x, y) = (i as u32 % w, i as u32 / w);
            (lo, hi) = ((lo.0.min(x), lo.1.min(y)), (hi.0.max(x + 1), hi.1.max(y + 1)));
        }
        let bounds =
            [lo.0.min(hi.0), lo.1.min(hi.1), hi.0.saturating_sub(lo.0).max(1), hi.1.saturating_sub(lo.1).max(1)];
        let window = crate::report::inset_window(first, w, h, bounds, crate::report::INSET_ZOOM);
        let mut tiles = Vec::new();
        let mut errors = Vec::new();
        for (label, lit, excess, _, error) in shots {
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
                image: crate::report::view_with_inset(&picture, None, window, (w, h)),
                label: format!(
                    "{label}, {w}x{h}, excess light x{gain}\nmean excess {:.4} over {} px",
                    error.excess_light, error.pixels
                ),
            }));
            errors.push(error);
        }
        Ok((crate::report::grid(tiles, 1, image::Rgba([20, 20, 24, 255])), errors))
    }

    /// Each variant on `scene` (default light unless `light`) at `size`, a tile by `tile` (its
    /// image, the line under the label, and what it measured); `columns` a row. The picture
    /// and the measurements come back together, so the numbers a section prints are those its
    /// picture's labels print.
    pub(super) fn variant_grid<T>(
        &self,
        scene: &Scene,
        light: Option<Light>,
        size: (u32, u32),
        variants: &[Variant],
        columns: usize,
        tile: impl Fn(&Renderer) -> anyhow::Result<(RgbaImage, String, T)>,
    ) -> anyhow::Result<(RgbaImage, Vec<T>)> {
        let mut tiles = Vec::new();
        let mut scores = Vec::new();
        for (label, name, flags) in variants {
            let (image, line, score) = tile(&self.entry(name, scene.clone(), light, size, flags)?)?;
            tiles.push(Some(crate::report::Tile { image, label: format!("{label}, {}x{}\n{line}", size.0, size.1) }));
            scores.push(score);
        }
        Ok((crate::report::grid(tiles, columns, image::Rgba([20, 20, 24, 255])), scores))
    }

    /// Each variant's lit view with the error against the hard truth painted (false shadow
    /// red, missing blue), halved, beside the window where its errors are densest magnified
    /// 4x, labelled with the whole view's false and missing shadow (see [`Lab::variant_grid`]);
    /// and those metrics.
    pub fn error_views(
        &self,
        scene: &Scene,
        light: Option<Light>,
        size: (u32, u32),
        variants: &[Variant],
        columns: usize,
    ) -> anyhow::Result<(RgbaImage, Vec<VisibilityMetrics>)> {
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
            let line =
                format!("false shadow {:.2}% (red), missing {:.2}% (blue)", m.false_shadow_pct, m.missing_shadow_pct);
            Ok((image, line, m))
        })
    }

    /// Each variant's screen pixels per shadow-map texel as a heat map (D3's effective
    /// resolution; blue sharp, red blocky), labelled with the median and the 95th percentile;
    /// and those two numbers per variant.
    pub fn density_views(
        &self,
        scene: &Scene,
        light: Option<Light>,
        size: (u32, u32),
        variants: &[Variant],
        columns: usize,
    ) -> anyhow::Result<(RgbaImage, Vec<Density>)> {
        self.variant_grid(scene, light, size, variants, columns, |r| {
            let (median, p95, per_pixel) = r.main_pass.texel_density().context("the technique measures no density")?;
            let image = crate::report::density_legend_image(&per_pixel, size.0, size.1);
            Ok((image, format!("screen px per texel: median {median:.2}, p95 {p95:.2}"), Density { median, p95 }))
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
