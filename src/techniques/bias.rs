//! # Bias: acne against peter-panning, every method measured (BEYOND.md B6)
//!
//! **What goes wrong.** A shadow map stores one depth per texel, taken at the texel's centre.
//! A receiver compared against its own texel is compared against its own surface at another
//! point: where the surface slopes away from the light that point is nearer the light, and
//! the receiver shadows itself in stripes (acne). Every fix pushes the comparison one way,
//! and pushing too far detaches the shadow from its caster (peter-panning). The methods,
//! one `--method` each and one registry entry each (`bias:METHOD`):
//! - `constant`: glPolygonOffset(0, units) in the shadow pass — the caster pushed back by a
//!   fixed number of depth-buffer steps (`--bias-constant`).
//! - `slope`: glPolygonOffset(factor, units), the lecture's — the push grows with the caster's
//!   depth slope (`--bias-slope` its factor), so steep receivers get more than flat ones.
//! - `normal-offset` (Holbert 2011): nothing in the shadow pass; the receiver's lookup point
//!   moved along its normal by `--normal-offset` texels in world size, times the sine of the
//!   angle between normal and light with `--offset-scale sine`: off the surface, so its own
//!   texel no longer reaches it.
//! - `receiver-plane` (Isidoro 2006): the receiver compared against its own plane *at the
//!   texel's centre*, z + ∂z/∂uv · (centre − uv), the plane taken from the screen-space
//!   derivatives dFdx/dFdy of the shadow coordinate (pcf:grid does it per tap).
//! - `adaptive` (Dou et al., JCGT 2014): the potential false caster — where the receiver's
//!   tangent plane (its triangle's own, from dFdx/dFdy of the world position) meets the
//!   light's ray through the texel's centre — and the receiver lifted just above it: compared
//!   at min(z, z_false caster).
//!
//! The three receiver-side methods compare with `--epsilon` depth steps of slack, the depth
//! buffer's precision (a 24-bit map's step is 2⁻²⁴ of the box's depth, the same at every
//! depth: the orthographic map stores depth linearly).
//!
//! One nearest texel per lookup, fetched and compared in the shader (no filter to hide the
//! acne). The light is directional with the fit of directional_shadows.
//!
//! **What it costs.** The shadow pass as directional_shadows; the main pass one fetch plus a
//! few multiply-adds (the adaptive method one inverse-matrix point).

use serde::Serialize;

use crate::gl::{Gpu, Program};
use crate::params::Ranged;
use crate::report::Timings;
use crate::scene::{Light, Scene};

use super::depth_map::{BiasParams, SHADOW_SIZE};
use super::directional_shadows::{Ortho, OrthoDepth, OrthoMapParams};
use super::{
    idle_when, Frame, IdleFlag, LightKind, MainProgram, MapInfo, Outputs, Technique, TechniqueBuild, TechniqueInfo,
};

/// What the technique is, in the lecture's words: its registry entry's name, slides and light.
pub const INFO: TechniqueInfo = TechniqueInfo {
    name: "bias",
    slides: &["B6"],
    light: LightKind::Directional,
    summary: "bias against acne: constant (the one that fails somewhere by design: no single push suits every slope), slope-scaled, normal offset, receiver plane, adaptive",
};

// ---------------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------------

/// Which bias keeps a receiver from shadowing itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// glPolygonOffset's units alone: every caster pushed back by the same depth. It fails
    /// somewhere by design: a push deep enough for the steepest slope the light grazes detaches
    /// the shadows of everything else. Its default is B6's widest acne-free band's constant
    /// ([`CONSTANT_UNITS`]), not the slope method's 4 units.
    Constant,
    /// glPolygonOffset's factor and units: the push grows with the caster's slope.
    Slope,
    /// The lookup point moved along the receiver's normal (Holbert 2011).
    NormalOffset,
    /// The receiver's plane from dFdx/dFdy, evaluated at the texel's centre (Isidoro 2006).
    ReceiverPlane,
    /// The receiver lifted above its potential false caster (Dou et al. 2014).
    Adaptive,
}

impl Method {
    pub const ALL: [Method; 5] =
        [Method::Constant, Method::Slope, Method::NormalOffset, Method::ReceiverPlane, Method::Adaptive];

    /// Whether the method biases the receiver's comparison (not the caster's depth).
    pub fn receiver_side(self) -> bool {
        matches!(self, Method::NormalOffset | Method::ReceiverPlane | Method::Adaptive)
    }

    /// The shader's METHOD define.
    fn define(self) -> u8 {
        self as u8
    }
}

/// How the normal offset scales with the angle between normal and light.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum OffsetScale {
    /// The same offset at every angle.
    None,
    /// Times sin(angle between normal and light): nothing where the light falls straight on.
    Sine,
}

/// The normal offset, in shadow-map texels.
pub const NORMAL_OFFSET: Ranged<f32> = Ranged::real(0.0, 64.0, 0.05, "texels");
/// The receiver-side comparison's slack, in depth-buffer steps. Its default, 64, is the
/// smallest the B6 sweep found acne-free for the receiver plane and the adaptive bias at every
/// elevation from 5° to 85° on the default stage (4 sufficed from 5° to 45°; the bunny's
/// receiver plane needs 4096 under a steep light). At 4 a plain scene showed acne: a kilometre
/// of slabs seen along its length 15.8% of the view wrong with the receiver plane (slope bias
/// 0.19%; 0.21% at 64), where near the eye a pixel is far smaller than a texel and the
/// plane's derivatives are a few float32 steps of p, mostly rounding (tests/bias.rs). 64 steps
/// of a 24-bit map are 4·10⁻⁶ of its box's depth (at 30° on the default stage 1.7% of the
/// contacts detach at 4 and at 64 alike).
pub const EPSILON: Ranged<f32> = Ranged::real(0.0, 1e6, 0.0, "depth steps").logarithmic();

#[derive(clap::Args, Serialize, Clone, Debug)]
pub struct BiasMethodParams {
    /// Side of the square shadow map, in texels
    #[arg(long, default_value_t = 1024, value_parser = SHADOW_SIZE, add = SHADOW_SIZE)]
    pub shadow_size: u32,
    /// The bias: constant, slope (glPolygonOffset, the lecture's), normal-offset, receiver-plane or adaptive
    #[arg(long, value_enum, default_value_t = Method::Slope)]
    pub method: Method,
    #[command(flatten)]
    #[serde(flatten)]
    pub map: OrthoMapParams,
    /// normal-offset: the lookup point moved along the normal by this many texels (world size)
    #[arg(long, default_value_t = 1.0, value_parser = NORMAL_OFFSET, add = NORMAL_OFFSET, allow_negative_numbers = true)]
    pub normal_offset: f32,
    /// normal-offset: scale the offset by the sine of the angle between normal and light, or not
    #[arg(long, value_enum, default_value_t = OffsetScale::Sine)]
    pub offset_scale: OffsetScale,
    /// normal-offset, receiver-plane, adaptive: the comparison's slack in depth-buffer steps
    #[arg(long, default_value_t = 64.0, value_parser = EPSILON, add = EPSILON, allow_negative_numbers = true)]
    pub epsilon: f32,
    /// Also sweep every method's own parameter at light elevations 5°–85° on this scene and view, against the ray-traced truth (B6; a minute or more): bias_sweep.png, report.md and the table in report.json's measurements
    #[arg(long)]
    pub sweep: bool,
}

impl BiasMethodParams {
    /// The glPolygonOffset the shadow pass uses: the caster-side methods' own, none for the
    /// receiver-side ones, no factor for the constant one.
    pub fn polygon_offset(&self) -> BiasParams {
        match self.method {
            Method::Constant => BiasParams { bias_slope: 0.0, ..self.map.bias },
            Method::Slope => self.map.bias.clone(),
            _ => BiasParams { bias_slope: 0.0, bias_constant: 0.0 },
        }
    }
}

/// The constant method's units when `--bias-constant` is not given: the smallest constant the
/// B6 sweep found acne-free over its widest band of elevations, 5° to 45° on the default stage
/// and the bunny (`bias --sweep`; a high light grazing the walls needs 262144, which detaches
/// 37% of the contacts). The slope method's 4 units, with no slope factor, left about half of a
/// sphere's lit side and of the ground acne under a 70° light (tests/bias.rs).
pub const CONSTANT_UNITS: f32 = 16384.0;

/// One depth step of the 24-bit map, in the map's [0, 1] depth.
const DEPTH_STEP: f32 = 1.0 / 16_777_216.0;

/// The technique: its parameters on the family's plumbing ([`Ortho`]).
pub type Bias = Ortho<BiasMethodParams>;

impl TechniqueBuild for Bias {
    type Params = BiasMethodParams;
    const INFO: TechniqueInfo = INFO;

    fn new(gpu: &Gpu, scene: &Scene, light: Light, params: BiasMethodParams) -> anyhow::Result<Self> {
        let shadow = OrthoDepth::new(gpu, scene, light, "bias", params.shadow_size, &params.map.fit)?;
        // One nearest texel, fetched as a depth and compared in the shader.
        shadow.map.texture.set_compare(false);
        shadow.map.texture.set_filter(glow::NEAREST, glow::NEAREST);
        let defines = [("METHOD", params.method.define().to_string())];
        Ok(Bias {
            gl: gpu.gl.clone(),
            main_program: MainProgram::new(&gpu.gl, "common/scene.vert", "bias/main.frag", &defines)?,
            params,
            shadow,
        })
    }

    fn params_from(matches: &clap::ArgMatches) -> Result<BiasMethodParams, clap::Error> {
        use clap::FromArgMatches as _;
        let mut p = BiasMethodParams::from_arg_matches(matches)?;
        let given = matches.value_source("bias_constant").is_some_and(|s| s != clap::parser::ValueSource::DefaultValue);
        if p.method == Method::Constant && !given {
            p.map.bias.bias_constant = CONSTANT_UNITS;
        }
        Ok(p)
    }

    fn idle_flags(p: &BiasMethodParams, _light: &Light) -> Vec<IdleFlag> {
        let method = crate::params::flag_value(&p.method);
        let mut idle = idle_when(p.method != Method::Slope, &["bias_slope"], || {
            format!("it is the slope method's glPolygonOffset factor and --method is {method}; add --method slope")
        });
        idle.extend(idle_when(p.method.receiver_side(), &["bias_constant"], || {
            format!("it is glPolygonOffset's units, and --method {method} biases the receiver, not the caster; add --method constant or slope")
        }));
        idle.extend(idle_when(p.method != Method::NormalOffset, &["normal_offset", "offset_scale"], || {
            format!("it shapes the normal offset and --method is {method}; add --method normal-offset")
        }));
        idle.extend(idle_when(!p.method.receiver_side(), &["epsilon"], || {
            format!("it is the receiver-side methods' slack and --method {method} pushes the caster back instead; add --method normal-offset, receiver-plane or adaptive")
        }));
        idle
    }
}

impl Technique for Bias {
    fn light(&self) -> Light {
        self.shadow.light()
    }

    // -----------------------------------------------------------------------------------------
    // Shadow pass: the caster-side methods push the depths back with glPolygonOffset
    // -----------------------------------------------------------------------------------------
    fn render_shadows(&mut self, frame: &Frame, timings: &mut Timings) {
        self.shadow.render(frame, timings, &self.params.polygon_offset());
    }

    // -----------------------------------------------------------------------------------------
    // Main pass: the receiver-side methods move the comparison (glsl/bias/main.frag)
    // -----------------------------------------------------------------------------------------
    fn bind_main(&self, _frame: &Frame, outputs: Outputs) -> &Program {
        let p = self.main_program.bind(outputs);
        self.shadow.bind(p);
        p.set_texture("uDepthMap", &self.shadow.map.texture);
        p.set_mat4("uLightViewProjectionInverse", &self.shadow.fit.view_projection().inverse());
        let texel = self.shadow.fit.texel(self.params.shadow_size);
        let scale = if self.params.offset_scale == OffsetScale::Sine { 1.0 } else { 0.0 };
        p.set_f32("uNormalOffset", self.params.normal_offset * texel.max_element());
        p.set_f32("uOffsetBySine", scale);
        p.set_f32("uEpsilon", self.params.epsilon * DEPTH_STEP);
        p
    }

    // -----------------------------------------------------------------------------------------
    // Debug view: the depth map, pushed back (or not) by the method's polygon offset
    // -----------------------------------------------------------------------------------------
    fn debug_images(&self, _frame: &Frame) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
        Ok(vec![("shadow_map.png".to_string(), self.shadow.map.image())])
    }

    fn shadow_maps(&self) -> Vec<MapInfo> {
        vec![self.shadow.map_info()]
    }

    fn report(&self) -> serde_json::Value {
        let mut light = self.shadow.light_report();
        light["texel_world_size"] = serde_json::json!(self.shadow.fit.texel(self.params.shadow_size).to_array());
        serde_json::json!({
            "params": self.params,
            "light": light,
            "polygon_offset": { "factor": self.params.polygon_offset().bias_slope, "units": self.params.polygon_offset().bias_constant },
        })
    }

    fn shadow_floor(&self) -> Option<(i32, Vec<glam::Mat4>)> {
        self.shadow.shadow_floor()
    }
}
