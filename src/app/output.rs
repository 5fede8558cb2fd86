//! What an example writes: `NAME.png`, `visibility.png`, the debug images, the reference's
//! images and `report.json` (last, so its presence means the run finished).

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context as _;
use serde_json::json;

use crate::reference::metrics::error_image;
use crate::report::{density_legend_image, gray_image, mat4_json, save_png, write_atomic};
use crate::techniques::{params_command, MapInfo, TechniqueBuild};

use super::renderer::Renderer;
use super::CommonArgs;

/// Writes NAME.png, visibility.png, the debug images, the reference's images and
/// report.json (with `measurements`, the example's experiments) for the frame `renderer` last
/// drew; returns how many files. Fails (after writing) when the driver reported GL errors.
pub fn write_outputs<T: TechniqueBuild>(
    renderer: &Renderer,
    common: &CommonArgs,
    matches: &clap::ArgMatches,
    out: &Path,
    measurements: serde_json::Value,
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
    for (file, img) in renderer.technique.debug_images(&renderer.frame()).context("the debug pictures")? {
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
    // Files an example's experiment wrote beside its measurements (the bias sweep's plot).
    for file in measurements["files"].as_array().into_iter().flatten().filter_map(|f| f.as_str()) {
        outputs.push(file.to_string());
    }
    outputs.push("report.json".into());

    let errors = renderer.gpu.errors();
    let mut report = build_report(renderer, name, common, &outputs, &errors);
    // Beside `params`: each number's range, step and unit, as the flag checks them.
    report["param_ranges"] = crate::params::ranges_json(&params_command::<T>());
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
    if let Some(lost) = super::lost_shadows::check(renderer, reference.as_ref()) {
        eprintln!("warning: {}", lost.sentence());
        report["lost_shadows"] = json!({ "sentence": lost.sentence(), "found": lost });
    }
    if let Some(shimmer) = renderer.shimmer() {
        let max = shimmer.iter().copied().fold(0.0, f64::max);
        let mean = if shimmer.is_empty() { 0.0 } else { shimmer.iter().sum::<f64>() / shimmer.len() as f64 };
        let compared = renderer.shimmer_pixels().unwrap_or_default();
        report["shimmer"] = json!({ "path": common.path, "per_frame": shimmer, "mean": mean, "max": max,
            "pixels_compared": compared, "fewest_pixels_compared": compared.iter().min(),
            "definition": "fraction of the fixed observer's receiver pixels, inside the shadow map in both frames, whose shadow value changed since the previous frame" });
    }
    report["memory"] = json!({
        "estimate_mib": crate::gl::reserved() as f64 / MIB,
        "peak_resident_mib": crate::gl::peak_resident().map(|b| b as f64 / MIB),
        "note": "estimate: what the run reserved against its memory budget before allocating (maps, targets, scratch, readbacks); peak: the process's VmHWM, the driver and the program included",
    });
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
    let mut panel = super::ui::ParamPanel::from_command(T::INFO.name, &params_command::<T>(), matches);
    let timings = ["shadow", "prefilter", "gbuffer", "ssao", "blur", "main", "frame"]
        .iter()
        .filter_map(|p| r.timings.stats(p).map(|s| (p.to_string(), format!("{:.2} ms", s.median))))
        .collect();
    let bytes = MapInfo::total_bytes(&r.technique.shadow_maps());
    let info = super::ui::PanelInfo {
        slides: T::INFO.slides.join(" "),
        timings,
        memory: format!("{:.1} MB", bytes as f64 / (1024.0 * 1024.0)),
        renderer: r.gpu.info.renderer.clone(),
    };
    super::ui::paint_over(&r.gpu.gl, &lit, &mut panel, &info)
}

/// Bytes in a MiB, for the memory figures.
const MIB: f64 = (1u64 << 20) as f64;

fn build_report(
    r: &Renderer,
    name: &str,
    common: &CommonArgs,
    outputs: &[String],
    errors: &[crate::gl::DebugMessage],
) -> serde_json::Value {
    let info = r.technique.info();
    let cam = &r.view.camera;
    let mut technique = r.technique.report();
    technique["shadow_maps"] = serde_json::to_value(r.technique.shadow_maps()).unwrap_or_default();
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
            "fov_y_deg": cam.fov_y_deg, "near": cam.near, "far": cam.far, "range": r.range.source,
            "view": mat4_json(&r.view.view), "projection": mat4_json(&r.view.projection),
        },
        "frames": common.frames,
        "path": common.path,
        "timing": common.timing,
        "timing_ms": timing,
        "timed_passes": r.timed_passes(),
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
    remove_stale(out, "report.json")
}

/// Removes the file whose presence says a run into `out` finished (`report.json`, bench's
/// `bench.json`, the lecture's `index.html`), left by an earlier run, before this run writes
/// anything: killed halfway, this run then leaves no finished-looking folder behind.
pub fn remove_stale(out: &Path, marker: &str) -> anyhow::Result<()> {
    match std::fs::remove_file(out.join(marker)) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(e).with_context(|| format!("cannot replace {}", out.join(marker).display()))
        }
        _ => Ok(()),
    }
}
