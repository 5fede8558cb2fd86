//! F. Pixelation and filtering: the section's rows of the lecture page and the experiments that judge them.

use super::{debug_image, shadow_passes_alone, stage, Finding, Lab, Section};
use crate::app::renderer::Renderer;
use crate::gl::Gpu;
use crate::techniques::{default_params, Technique, TechniqueBuild};
use glam::Vec3;
use image::RgbaImage;

use crate::scene::Light;
use crate::techniques::pcf::{Filter, Pcf, PcfParams};
use crate::techniques::{Frame, MainPass};

/// The section's points, in the lecture's order.
pub static SECTIONS: &[Section] = &[
    section!("F1", "Texels show, more on larger scenes", "Plain shadow mapping shows the map's texels as a staircase on shadow edges; the larger the scene, the larger the texels; worst when the shadow moves.", "cargo run --release --example compare -- --scenario aliasing --size 640x360", "lecture", [f1_texels_grow_with_the_scene], false),
    section!("F2", "Move the projection by whole texels", "For a directional light, when the camera moves, move the shadow projection only by whole texels: the staircase stays but stops crawling. It does not help a moving light.", "cargo run --release --example directional_shadows -- --axes any --snap --path orbit --frames 8", "directional_shadows", [f2_snapping], true),
    section!("F3", "Smooth the shadow", "The second fix: blur the shadow test's result (approximate soft shadows) to hide the texels.", "cargo run --release --example pcf -- --filter grid --kernel 5", "pcf", [f3_smoothing_widens_the_penumbra], true),
    section!("F4", "Filtering the depth map is pointless", "Blurring, linearly filtering or mipmapping the depth map itself and comparing against the interpolated depth gives artefacts and hides nothing.", "cargo run --release --example pcf -- --filter linear-depth --shadow-size 256 --size 640x360 --reference", "pcf", [f4_filtering_depth_is_pointless], false),
    section!("F5", "Hardware PCF reads 4 texels", "A shadow sampler with linear filtering (hardware PCF) blends the compares of the 4 neighbouring texels, and no more.", "cargo run --release --example pcf -- --filter hardware", "pcf", [f5_hardware_pcf_is_four_texels], true),
    section!("F6", "A shader blur is O(N²)", "A wider blur in the final shader reads an N x N grid of texels per pixel: a non-separable filter, N² reads.", "cargo run --release --example pcf -- --filter grid --kernel 9", "lecture", [f6_grid_cost], false),
    section!("F7", "Wanted: values that filter", "Wanted: a shadow map whose values make sense to interpolate. Then the texture toolbox applies (linear filtering, mipmaps, blur), and the blur can run once after the map is made instead of per pixel in the final shader (E4's and V9's pictures are such maps, blurred beforehand).", "cargo run --release --example vsm -- --blur 2", "lecture", [], true),
    section!("F8", "A texel as a distribution", "Read one texel as a distribution of occluder depths: lighting as a function of the receiver's depth z is a step at the occluder's z0, and a blend (1 - t)·F1 + t·F2 of two such functions is again a distribution.", "", "lecture", [f8_distributions], true),
];

/// F1: the staircase, worse on a larger scene: fitting the whole scene, a texel of the
/// street covers more screen pixels than one of the default stage (1024² map, 640x360).
pub fn f1_texels_grow_with_the_scene(lab: &Lab) -> anyhow::Result<Finding> {
    // Both scenes pictured from the very frames measured: the whole scene fitted, 1024².
    let density = |name: &str, label: &str| -> anyhow::Result<(RgbaImage, super::Density)> {
        let fit: super::Variant = (label, "directional_shadows:scene", &[]);
        let (image, d) = lab.density_views(&stage(name)?, None, (640, 360), &[fit], 1)?;
        Ok((image, d[0]))
    };
    let ((small_image, small), (large_image, large)) =
        (density("default", "the default stage")?, density("large", "the 1.2 km street")?);
    let tiles = [small_image, large_image].map(|image| Some(crate::report::Tile { image, label: String::new() }));
    Finding::judged(
        large.median > small.median,
        format!("median screen pixels per texel with the whole scene fitted: default stage {:.2}, the street {:.2} (holds if the larger scene's texels cover more pixels)", small.median, large.median),
    )
    .number("px per texel, default stage", small.median as f64)
    .number("px per texel, street", large.median as f64)
    .number("px per texel p95, default stage", small.p95 as f64)
    .number("px per texel p95, street", large.p95 as f64)
    .picture(
        "two_scenes.png",
        "screen pixels per texel (blue: sharp, red: blocky) with the whole scene fitted to one 1024² map, 640x360: the default stage beside the 1.2 km street, whose texels cover many more pixels",
        crate::report::grid(tiles.into(), 2, image::Rgba([20, 20, 24, 255])),
    )
    .scenario(lab, "aliasing.png", "long shadows far from the camera, the crop magnified (red: false shadow, blue: missing)", "aliasing")
}

/// F2: moving the projection by whole texels stops the shadows crawling as the camera
/// orbits (8 frames, 320x180, 512² map): per frame, the shadow factor seen from a fixed
/// observer changes nowhere with snapping and somewhere without.
pub fn f2_snapping(lab: &Lab) -> anyhow::Result<Finding> {
    use crate::techniques::directional_shadows::{
        Axes, DirectionalShadowParams, DirectionalShadows, Fit, FitParams, OrthoMapParams,
    };
    let shimmer = |snap| -> anyhow::Result<(Vec<f64>, usize)> {
        let d: DirectionalShadowParams = default_params();
        let p = DirectionalShadowParams {
            map: OrthoMapParams {
                fit: FitParams { fit: Fit::Visible, axes: Axes::Any, snap, ..d.map.fit.clone() },
                ..d.map.clone()
            },
            shadow_size: 512,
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
    .number("frames compared", snapped.len() as f64)
    .animation(
        "crawl.png",
        "animated, 8 frames looping: the camera orbits, a fixed observer watches the shadows (320x180), each view beside the window where the free shadow changes most from frame to frame, magnified 4x (outlined yellow): snapped, the staircase stays put; free, it crawls along the edge",
        crawl_frames(lab)?,
        250,
    ))
}

/// F2's animation: the fixed observer's view of both variants along the orbit, each beside the
/// window (a quarter of the view a side) where the free variant's frames differ most, found
/// from a first pass along the same orbit, magnified 4x.
fn crawl_frames(lab: &Lab) -> anyhow::Result<Vec<RgbaImage>> {
    const SIZE: (u32, u32) = (320, 180);
    let variants: [super::Variant; 2] = [
        ("snapped to whole texels", "directional_shadows:visible", &["--snap", "--shadow-size", "512"]),
        ("free", "directional_shadows:visible", &["--shadow-size", "512"]),
    ];
    let observer = |r: &Renderer| r.observer_lit().unwrap_or_else(|| r.main_pass.lit());
    let orbit = crate::scene::CameraPath::Orbit;
    let seen = std::cell::RefCell::new(Vec::new());
    lab.along_path(&stage("default")?, SIZE, orbit, 8, &variants[1..], |r| {
        seen.borrow_mut().push(observer(r));
        RgbaImage::new(1, 1)
    })?;
    // The first pass's grid is not a picture: its labels count neither as text shown nor as
    // the smallest text (which sets the page's zoom).
    crate::report::take_texts();
    crate::report::take_smallest_text();
    let seen = seen.into_inner();
    let mut change = vec![0.0f32; (SIZE.0 * SIZE.1) as usize];
    for pair in seen.windows(2) {
        for (i, (a, b)) in pair[0].pixels().zip(pair[1].pixels()).enumerate() {
            change[i] += (a[0] as f32 - b[0] as f32).abs();
        }
    }
    let region = crate::report::heaviest_window(&change, SIZE.0, SIZE.1, (SIZE.0 / 4, SIZE.1 / 4));
    lab.along_path(&stage("default")?, SIZE, orbit, 8, &variants, |r| {
        crate::report::view_with_inset(&observer(r), None, region, SIZE)
    })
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
    let mut f = Finding::judged(
        penumbra.windows(2).all(|w| w[1] > w[0]),
        format!("penumbra pixels for N = 1, 3, 5, 7, 9: {penumbra:?} (holds if it widens at every step)"),
    );
    for (n, p) in [1, 3, 5, 7, 9].iter().zip(&penumbra) {
        f = f.number(&format!("penumbra pixels, {n}x{n}"), *p as f64);
    }
    let sweep: Vec<(String, &str, Vec<String>)> = [1, 3, 5, 7, 9]
        .iter()
        .zip(&penumbra)
        .map(|(n, p)| {
            let flags = vec!["--kernel".to_string(), n.to_string(), "--shadow-size".into(), "256".into()];
            (format!("{n}x{n}: {p} px\nin penumbra"), "pcf:grid", flags)
        })
        .collect();
    Ok(f.picture(
        "penumbra.png",
        "one shadow edge of the default stage zoomed 8x, the 256² map, the grid N x N = 1, 3, 5, 7, 9: the wider the grid, the wider the penumbra (pixels in penumbra: the whole 320x180 view)",
        lab.edge_close_ups(&stage("default")?, (256, 144), 8.0, &sweep)?,
    ))
}

/// F4: filtering the depth map itself is worse than filtering the compare (640x360):
/// more mismatch and more false shadow than hardware PCF.
pub fn f4_filtering_depth_is_pointless(lab: &Lab) -> anyhow::Result<Finding> {
    let (image, m) = lab.error_views(
        &stage("default")?,
        None,
        (640, 360),
        // On the 256² map of F3 and F5, where the texels show at display size.
        &[
            ("nearest", "pcf:nearest", &["--shadow-size", "256"]),
            ("linear-depth (F4)", "pcf:linear-depth", &["--shadow-size", "256"]),
            ("linear-depth + mipmaps (F4)", "pcf:linear-depth", &["--shadow-size", "256", "--mipmaps"]),
            ("hardware PCF (F5)", "pcf:hardware", &["--shadow-size", "256"]),
        ],
        2,
    )?;
    let (linear, hardware) = (m[1], m[3]);
    Ok(Finding::judged(
        linear.mismatch_pct > hardware.mismatch_pct && linear.false_shadow_pct > hardware.false_shadow_pct,
        format!("mismatch against the ray-traced truth at 640x360, 256² map: linearly filtered depth {:.2}% (false shadow {:.2}%, missing {:.2}%), hardware PCF {:.2}% ({:.2}%, {:.2}%) (holds if filtering the depth is worse on both)", linear.mismatch_pct, linear.false_shadow_pct, linear.missing_shadow_pct, hardware.mismatch_pct, hardware.false_shadow_pct, hardware.missing_shadow_pct),
    )
    .number("mismatch %, linear depth", linear.mismatch_pct)
    .number("false shadow %, linear depth", linear.false_shadow_pct)
    .number("missing shadow %, linear depth", linear.missing_shadow_pct)
    .number("mismatch %, hardware PCF", hardware.mismatch_pct)
    .number("false shadow %, hardware PCF", hardware.false_shadow_pct)
    .number("missing shadow %, hardware PCF", hardware.missing_shadow_pct)
    .number("mismatch %, nearest", m[0].mismatch_pct)
    .number("false shadow %, nearest", m[0].false_shadow_pct)
    .number("missing shadow %, nearest", m[0].missing_shadow_pct)
    .number("mismatch %, linear depth + mipmaps", m[2].mismatch_pct)
    .number("false shadow %, linear depth + mipmaps", m[2].false_shadow_pct)
    .number("missing shadow %, linear depth + mipmaps", m[2].missing_shadow_pct)
    .picture(
        "linear_depth.png",
        "the error against the ray-traced truth on a 256² map: nearest, the depth map linearly filtered (and mipmapped) then compared once, against hardware PCF (the compares filtered); filtering the depth keeps the staircase and adds false shadow",
        image,
    )
    .picture(
        "filters.png",
        &format!(
            "the pcf example's own picture on the 256² map: one shadow edge zoomed, nearest (the staircase), the filtered depth with and without mipmaps, 2x2 hardware PCF and a {k}x{k} grid",
            k = default_params::<PcfParams>().kernel
        ),
        debug_image(&lab.entry("pcf:hardware", stage("default")?, None, (512, 288), &["--shadow-size", "256"])?, "filters.png")?,
    ))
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
    .number("fractional samples, GL_NEAREST", nearest.fractional as f64)
    .picture(
        "two_by_two.png",
        "one shadow edge zoomed 16x, the 256² map: one nearest compare a texel (the staircase), and GL_LINEAR on the shadow sampler (4 compares blended: a ramp one texel wide, no wider)",
        lab.edge_close_ups(&stage("default")?, (640, 360), 16.0, &[
            ("GL_NEAREST: one compare".to_string(), "pcf:nearest", vec!["--shadow-size".into(), "256".into()]),
            ("GL_LINEAR: 4 compares blended".to_string(), "pcf:hardware", vec!["--shadow-size".into(), "256".into()]),
        ])?,
    ))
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

// ---------------------------------------------------------------------------------------------
// The pcf example's measurements: each filter's cost on the frame it drew (F5, F6)
// ---------------------------------------------------------------------------------------------

/// The main-pass time of every filter, and of the grid for N = 1, 3, ..., 11 (F6's O(N²)), on
/// the example's frame with its flags.
pub fn pcf_example_measurements(frame: &Frame, light: Light, params: &PcfParams) -> anyhow::Result<serde_json::Value> {
    let configured = Pcf::new(frame.gpu, frame.scene, light, params.clone())?;
    let pass = MainPass::new(&frame.gpu.gl, frame.view.width, frame.view.height)?;
    let time = |filter, kernel, taps| -> anyhow::Result<f64> {
        let mut v = configured.variant(frame.gpu, frame.scene, filter, kernel, taps)?;
        Ok(pass.time_main(frame, &mut v, 7))
    };
    let per_filter: serde_json::Map<String, serde_json::Value> = [
        ("nearest", Filter::Nearest, 1),
        ("linear-depth", Filter::LinearDepth, 1),
        ("hardware", Filter::Hardware, 1),
        ("grid", Filter::Grid, params.kernel),
    ]
    .into_iter()
    .map(|(name, f, n)| Ok((name.to_string(), serde_json::json!(time(f, n, params.taps)?))))
    .collect::<anyhow::Result<_>>()?;
    let grid: Vec<_> = [1, 3, 5, 7, 9, 11]
        .into_iter()
        .map(|n| Ok(serde_json::json!({ "kernel": n, "main_ms": time(Filter::Grid, n, params.taps)? })))
        .collect::<anyhow::Result<_>>()?;
    Ok(serde_json::json!({
        "main_pass_ms_per_filter": per_filter,
        "grid_main_pass_ms": grid,
        "grid_taps": params.taps,
        "note": "median of 7 main passes at the example's --size, CPU time with glFinish around each",
    }))
}
