//! The egui panel: every parameter of the technique's struct as a widget, generated from the
//! very clap command that drives `--help` and report.json (nothing is written again per
//! technique), with the frame's pass times and the shadow maps' memory. `--ui` paints it into
//! the headless image (egui_glow's painter draws into whatever framebuffer is bound).

use clap::ArgAction;
use glow::HasContext;

use crate::gl::{read_rgba8, Framebuffer, Gl, RenderState, Texture};

/// What kind of widget a parameter gets.
#[derive(Clone, Debug, PartialEq)]
pub enum FieldKind {
    /// A switch (`--snap`).
    Flag,
    /// One of a list (`--fit scene|visible`, `--plane-bias true|false`).
    Choice(Vec<String>),
    /// A number with its declared range: a slider over it (an optional one, such as a fixed
    /// near plane, also gets a checkbox: unticked leaves it to the technique).
    Number { range: crate::params::Range, optional: bool },
    /// Free text checked by the flag's own parser (vectors, names).
    Value,
}

/// One parameter: its flag, help text, widget and current value as it would be typed.
#[derive(Clone, Debug)]
pub struct ParamField {
    pub id: String,
    pub long: String,
    pub help: String,
    pub kind: FieldKind,
    pub value: String,
}

/// The technique's parameters as widgets.
#[derive(Clone, Debug)]
pub struct ParamPanel {
    pub title: String,
    pub fields: Vec<ParamField>,
}

impl ParamPanel {
    /// The panel of `params` (a command holding only the technique's own flags), with the
    /// values `matches` gave them (or their defaults).
    pub fn from_command(title: &str, params: &clap::Command, matches: &clap::ArgMatches) -> ParamPanel {
        let fields = params
            .get_arguments()
            .filter_map(|arg| {
                let long = arg.get_long()?.to_string();
                let id = arg.get_id().to_string();
                let help = arg.get_help().map(|h| h.to_string()).unwrap_or_default();
                let raw = || {
                    matches
                        .try_get_raw(&id)
                        .ok()
                        .flatten()
                        .and_then(|mut v| v.next())
                        .map(|v| v.to_string_lossy().into_owned())
                };
                let (kind, value) = match arg.get_action() {
                    ArgAction::SetTrue => (
                        FieldKind::Flag,
                        matches.try_get_one::<bool>(&id).ok().flatten().copied().unwrap_or(false).to_string(),
                    ),
                    _ => {
                        let choices: Vec<String> =
                            arg.get_possible_values().iter().map(|p| p.get_name().to_string()).collect();
                        let kind = match crate::params::range_of(arg) {
                            Some(range) => FieldKind::Number { range, optional: arg.get_default_values().is_empty() },
                            None if choices.is_empty() => FieldKind::Value,
                            None => FieldKind::Choice(choices),
                        };
                        (kind, raw().unwrap_or_default())
                    }
                };
                Some(ParamField { id, long, help, kind, value })
            })
            .collect();
        ParamPanel { title: title.to_string(), fields }
    }

    /// The flags that reproduce the panel's values, for the technique's own parser.
    pub fn args(&self) -> Vec<String> {
        let mut out = Vec::new();
        for f in &self.fields {
            match f.kind {
                FieldKind::Flag if f.value == "true" => out.push(format!("--{}", f.long)),
                FieldKind::Flag => {}
                _ if f.value.is_empty() => {}
                _ => {
                    out.push(format!("--{}", f.long));
                    out.push(f.value.clone());
                }
            }
        }
        out
    }

    /// Draws the widgets; true when a value changed.
    pub fn show(&mut self, ui: &mut egui::Ui) -> bool {
        let mut changed = false;
        for f in &mut self.fields {
            ui.add_space(2.0);
            match &f.kind {
                FieldKind::Flag => {
                    let mut on = f.value == "true";
                    if ui.checkbox(&mut on, f.long.as_str()).on_hover_text(&f.help).changed() {
                        f.value = on.to_string();
                        changed = true;
                    }
                }
                FieldKind::Choice(choices) => {
                    ui.horizontal(|ui| {
                        ui.label(f.long.as_str()).on_hover_text(&f.help);
                        egui::ComboBox::from_id_salt(&f.id).selected_text(f.value.as_str()).show_ui(ui, |ui| {
                            for c in choices {
                                if ui.selectable_value(&mut f.value, c.clone(), c.as_str()).changed() {
                                    changed = true;
                                }
                            }
                        });
                    });
                }
                FieldKind::Number { range, optional } => {
                    ui.horizontal(|ui| {
                        ui.label(f.long.as_str()).on_hover_text(&f.help);
                        changed |= number_slider(ui, &mut f.value, range, *optional);
                    });
                }
                FieldKind::Value => {
                    ui.horizontal(|ui| {
                        ui.label(f.long.as_str()).on_hover_text(&f.help);
                        if ui.add(egui::TextEdit::singleline(&mut f.value).desired_width(70.0)).changed() {
                            changed = true;
                        }
                    });
                }
            }
        }
        changed
    }
}

/// A slider over `range` editing `value` (the flag's text); an optional number also gets a
/// checkbox, unticked leaving it to the technique (an empty value). True when it changed.
fn number_slider(ui: &mut egui::Ui, value: &mut String, range: &crate::params::Range, optional: bool) -> bool {
    ui.spacing_mut().slider_width = 90.0;
    let mut set = !value.is_empty();
    if optional && ui.checkbox(&mut set, "").changed() && !set {
        value.clear();
        return true;
    }
    if !set && optional {
        return false;
    }
    let parsed = value.parse::<f64>().ok();
    let mut x = parsed.unwrap_or(if range.logarithmic { (range.max * range.min.max(1e-6)).sqrt() } else { range.min });
    let response = if range.whole {
        // Slide over the allowed values' index: min, min + step, … (odd kernels stay odd).
        let step = range.step.max(1.0);
        let mut k = ((x - range.min) / step).round() as u64;
        let last = ((range.max - range.min) / step) as u64;
        let r = ui.add(egui::Slider::new(&mut k, 0..=last).logarithmic(range.logarithmic).show_value(false));
        x = range.min + k as f64 * step;
        ui.label(format!("{x}"));
        r
    } else {
        // A log slider cannot reach 0, and an excluded minimum is never offered.
        let smallest = if range.min > 0.0 { range.min } else { (range.max * 1e-12).max(1e-9) };
        let mut slider = egui::Slider::new(&mut x, range.min..=range.max)
            .logarithmic(range.logarithmic)
            .smallest_positive(smallest)
            .custom_formatter(|v, _| crate::params::number(v));
        if range.step > 0.0 {
            slider = slider.step_by(range.step);
        }
        let r = ui.add(slider);
        if range.min_exclusive && x <= range.min {
            x = range.min + smallest;
        }
        // An excluded maximum (a fraction below 1) stops one step short of it.
        if range.max_exclusive && x >= range.max {
            x = range.max - range.step.max(smallest);
        }
        r
    };
    if response.changed() || parsed.is_none() {
        *value = if range.whole { format!("{}", x as u64) } else { format!("{}", x as f32) };
        return true;
    }
    false
}

/// Everything the panel shows besides the parameters.
pub struct PanelInfo {
    pub slides: String,
    /// (pass, "median ms") rows.
    pub timings: Vec<(String, String)>,
    pub memory: String,
    pub renderer: String,
}

/// What one steady UI frame costs: egui's layout and tessellation on the CPU, and the whole
/// with painting (glFinish after).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct UiCost {
    pub layout_ms: f64,
    pub total_ms: f64,
}

/// The panel's width in points (= pixels here).
pub const PANEL_WIDTH: f32 = 250.0;

/// Lays the panel out with egui for a `size` screen; returns what to paint.
pub fn panel_output(
    ctx: &egui::Context,
    size: (u32, u32),
    panel: &mut ParamPanel,
    info: &PanelInfo,
) -> egui::FullOutput {
    let input = egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(size.0 as f32, size.1 as f32))),
        ..Default::default()
    };
    ctx.run_ui(input, |ui| {
        egui::Panel::left("shadowlab").exact_size(PANEL_WIDTH).resizable(false).show(ui, |ui| {
            ui.heading(panel.title.as_str());
            ui.label(format!("slides {}", info.slides));
            ui.separator();
            egui::ScrollArea::vertical().show(ui, |ui| {
                panel.show(ui);
                ui.separator();
                ui.label("frame (CPU, glFinish)");
                for (pass, ms) in &info.timings {
                    ui.label(format!("  {pass}: {ms}"));
                }
                ui.separator();
                ui.label(format!("shadow maps: {}", info.memory));
                ui.label(info.renderer.as_str());
            });
        });
    })
}

/// `image` with the panel painted over its left side: the image goes into an RGBA8 target,
/// egui_glow paints into that framebuffer, and the result is read back. Also the UI's own
/// cost in milliseconds: a steady frame's layout, tessellation and painting (glFinish after).
pub fn paint_over(
    gl: &Gl,
    image: &image::RgbaImage,
    panel: &mut ParamPanel,
    info: &PanelInfo,
) -> anyhow::Result<(image::RgbaImage, UiCost)> {
    let (w, h) = image.dimensions();
    let texture = Texture::new_2d(gl, glow::RGBA8, w as i32, h as i32);
    // Upload bottom row first: GL's row 0 is the bottom.
    let flipped = image::imageops::flip_vertical(image);
    unsafe {
        gl.bind_texture(glow::TEXTURE_2D, Some(texture.raw));
        gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 1);
        gl.tex_sub_image_2d(
            glow::TEXTURE_2D,
            0,
            0,
            0,
            w as i32,
            h as i32,
            glow::RGBA,
            glow::UNSIGNED_BYTE,
            glow::PixelUnpackData::Slice(Some(flipped.as_raw())),
        );
        gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 4);
    }
    let framebuffer = Framebuffer::builder(gl, w as i32, h as i32).color(&texture).build()?;
    framebuffer.begin(RenderState::FULLSCREEN);
    let ctx = egui::Context::default();
    // Two passes: the first lays out and measures, the second draws with the sizes known;
    // the font atlas arrives in the first pass's texture changes, so both are applied.
    let first = panel_output(&ctx, (w, h), panel, info);
    let mut painter = egui_glow::Painter::new(gl.clone(), "", None, false)
        .map_err(|e| anyhow::anyhow!("egui_glow cannot paint here: {e}"))?;
    unsafe { gl.finish() };
    let start = std::time::Instant::now();
    let mut output = panel_output(&ctx, (w, h), panel, info);
    let mut textures = first.textures_delta;
    textures.append(std::mem::take(&mut output.textures_delta));
    let primitives = ctx.tessellate(std::mem::take(&mut output.shapes), output.pixels_per_point);
    framebuffer.begin(RenderState::FULLSCREEN);
    painter.paint_and_update_textures([w, h], output.pixels_per_point, &primitives, &mut textures);
    unsafe { gl.finish() };
    let _first_paint = start.elapsed();
    // A steady frame, as the viewer has it: the font atlas is already uploaded. Painted over
    // the same pixels again, so the image does not change.
    let start = std::time::Instant::now();
    let mut again = panel_output(&ctx, (w, h), panel, info);
    let primitives = ctx.tessellate(std::mem::take(&mut again.shapes), again.pixels_per_point);
    let layout = start.elapsed().as_secs_f64() * 1e3;
    painter.paint_and_update_textures([w, h], again.pixels_per_point, &primitives, &mut again.textures_delta);
    unsafe { gl.finish() };
    let millis = UiCost { layout_ms: layout, total_ms: start.elapsed().as_secs_f64() * 1e3 };
    painter.destroy();
    Ok((read_rgba8(gl, &framebuffer, 0), millis))
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::{Args, FromArgMatches};

    /// The panel comes from the parameter struct and gives back flags its parser accepts with
    /// the same values: the panel and the CLI are one code path.
    #[test]
    fn the_panel_round_trips_through_the_technique_parser() {
        use crate::techniques::directional_shadows::DirectionalShadowParams;
        let cmd = DirectionalShadowParams::augment_args(clap::Command::new("p").no_binary_name(true));
        let m = cmd.clone().try_get_matches_from(["--shadow-size", "512", "--snap", "--axes", "any"]).unwrap();
        let mut panel = ParamPanel::from_command("directional_shadows", &cmd, &m);
        let kinds: Vec<_> = panel.fields.iter().map(|f| (f.long.as_str(), f.kind.clone())).collect();
        assert!(kinds.contains(&("snap", FieldKind::Flag)));
        assert!(kinds.iter().any(|(l, k)| *l == "fit" && matches!(k, FieldKind::Choice(c) if c.len() == 2)));
        // Change two values as the widgets would, and reparse.
        panel.fields.iter_mut().find(|f| f.long == "shadow-size").unwrap().value = "256".into();
        panel.fields.iter_mut().find(|f| f.long == "fit").unwrap().value = "scene".into();
        let again = cmd.try_get_matches_from(panel.args()).unwrap();
        let p = DirectionalShadowParams::from_arg_matches(&again).unwrap();
        assert_eq!(p.shadow_size, 256);
        assert!(p.map.fit.snap);
        assert_eq!(serde_json::to_value(p.map.fit.fit).unwrap(), "scene");
    }
}
