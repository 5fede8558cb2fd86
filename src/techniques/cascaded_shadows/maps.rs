//! The cascades' maps (L5): the K cascades in one array texture, one layer each, drawn in K
//! passes or in one layered pass (--layered), depth compared in hardware or moments filtered.

use glam::Mat4;

use crate::gl::{Gpu, Program, Texture};
use crate::report::Timings;
use crate::shader;
use crate::techniques::depth_map::DepthMap;
use crate::techniques::prefilter::FilterableMap;
use crate::techniques::Frame;

use super::{CascadeFilter, CascadeParams};

/// The K cascades' maps, one array texture: a depth array compared in hardware, or a
/// filterable colour array with the program that draws into it. `layered` is the one-pass
/// program (common/depth.vert → cascaded_shadows/layered.geom → the same fragment shader).
pub(super) enum Maps {
    Depth(DepthMap),
    Filterable(FilterableMap, Program),
}

impl Maps {
    /// The maps for `params`' filter, and with `--layered` the one-pass program.
    pub(super) fn new(gpu: &Gpu, params: &CascadeParams) -> anyhow::Result<(Maps, Option<Program>)> {
        let gl = &gpu.gl;
        let k = params.cascades as usize;
        let (maps, shadow_frag, shadow_defines) = match params.filter {
            CascadeFilter::Nearest | CascadeFilter::Pcf => {
                let map = DepthMap::new_array(gpu, params.shadow_size, params.cascades, params.layered)?;
                // Nearest compares in the shader (a plain fetch is cheaper on llvmpipe), PCF in
                // the sampler.
                map.texture.set_compare(params.filter == CascadeFilter::Pcf);
                if params.filter == CascadeFilter::Pcf {
                    map.texture.set_filter(glow::LINEAR, glow::LINEAR);
                }
                (Maps::Depth(map), "common/depth.frag", vec![])
            }
            CascadeFilter::Esm | CascadeFilter::Vsm => {
                let (format, frag, defines) = if params.filter == CascadeFilter::Esm {
                    (glow::R32F, "esm/shadow.frag", vec![])
                } else {
                    (glow::RG32F, "vsm/shadow.frag", vec![("MOMENT_BIAS", "1".to_string())])
                };
                let map = FilterableMap::new_array(
                    gpu,
                    format,
                    params.shadow_size,
                    params.cascades,
                    params.layered,
                    params.blur,
                    false,
                )?;
                let program = shader::program(gl, "common/depth.vert", frag, &defines)?;
                (Maps::Filterable(map, program), frag, defines)
            }
        };
        let layered = if params.layered {
            let mut defines = shadow_defines;
            defines.push(("CASCADES", k.to_string()));
            Some(shader::program_with_geometry(
                gl,
                "common/depth.vert",
                "cascaded_shadows/layered.geom",
                shadow_frag,
                &defines,
            )?)
        } else {
            None
        };
        Ok((maps, layered))
    }

    /// This frame's shadow pass (and the moments' prefilter): `passes` are the layers to draw
    /// (with their matrix) or to clear (None) in K passes; `layered`, when given, draws every
    /// layer at once (its matrices already set).
    pub(super) fn draw(
        &self,
        frame: &Frame,
        timings: &mut Timings,
        layered: Option<&Program>,
        passes: &[(usize, Option<&Mat4>)],
        params: &CascadeParams,
    ) {
        let (c, esm) = (params.c, params.filter == CascadeFilter::Esm);
        match (self, layered) {
            (Maps::Depth(map), None) => timings.time(frame.gpu, "shadow", || {
                for &(layer, vp) in passes {
                    match vp {
                        Some(vp) => map.draw_layer(frame, layer, vp, &params.bias),
                        None => map.clear_layer(layer),
                    }
                }
            }),
            (Maps::Depth(map), Some(layered)) => {
                timings.time(frame.gpu, "shadow", || map.draw_layered(frame, layered, &params.bias))
            }
            (Maps::Filterable(map, program), layered) => {
                // ESM's exponent; VSM's moments shader has none.
                let clear = if esm { [c.exp(); 4] } else { [1.0, 1.0, 0.0, 0.0] };
                timings.time(frame.gpu, "shadow", || match layered {
                    Some(layered) => {
                        if esm {
                            layered.set_f32("uC", c);
                        }
                        map.render_layered(frame, layered, clear);
                    }
                    None => {
                        for &(layer, vp) in passes {
                            let Some(vp) = vp else {
                                map.clear_layer(layer, clear);
                                continue;
                            };
                            program.bind();
                            program.set_mat4("uViewProjection", vp);
                            if esm {
                                program.set_f32("uC", c);
                            }
                            map.render_layer(frame, layer, program, clear);
                        }
                    }
                });
                map.prefilter(frame.gpu, timings);
            }
        }
    }

    /// The array the main pass samples: the depths, or the (first) moments target.
    pub(super) fn texture(&self) -> &Texture {
        match self {
            Maps::Depth(map) => &map.texture,
            Maps::Filterable(map, _) => &map.targets[0],
        }
    }

    /// What the maps hold in memory, every layer (and the moments' scratch).
    pub(super) fn bytes(&self) -> u64 {
        match self {
            Maps::Depth(m) => m.texture.bytes(),
            Maps::Filterable(m, _) => m.bytes(),
        }
    }

    /// The depth format of the depth-only floor the shadow pass is timed against.
    pub(super) fn floor_format(&self) -> u32 {
        match self {
            Maps::Depth(map) => map.texture.internal_format,
            // The moments' own depth buffer (prefilter's).
            Maps::Filterable(..) => glow::DEPTH_COMPONENT24,
        }
    }
}
