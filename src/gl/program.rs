//! A linked GLSL program: uniforms set by name, each active sampler on its own texture unit.

use glam::{Mat4, Vec2, Vec3};
use glow::HasContext;

use super::{Gl, Texture};

pub struct Program {
    gl: Gl,
    pub raw: glow::Program,
    /// Where the program came from ("glsl/a.vert + glsl/b.frag"), for messages.
    label: String,
    /// Every uniform its sources declare; empty: not known (no check).
    declared: std::collections::HashSet<String>,
    /// The texture unit of each active sampler, assigned when the program is made (in GL's
    /// order of active uniforms), so callers bind textures by name and never pick units.
    samplers: Vec<(String, u32)>,
}

/// GLSL's sampler types (those this project's shaders can declare).
const SAMPLER_TYPES: &[u32] = &[
    glow::SAMPLER_2D,
    glow::SAMPLER_2D_SHADOW,
    glow::SAMPLER_2D_ARRAY,
    glow::SAMPLER_2D_ARRAY_SHADOW,
    glow::SAMPLER_CUBE,
    glow::SAMPLER_CUBE_SHADOW,
    glow::SAMPLER_3D,
];

impl Program {
    /// Wraps a linked program (see `shader::program`, which makes one from glsl/ and passes
    /// the uniforms its sources declare).
    pub fn from_raw(
        gl: &Gl,
        raw: glow::Program,
        label: String,
        declared: std::collections::HashSet<String>,
    ) -> Program {
        let samplers = unsafe {
            gl.use_program(Some(raw));
            let active = gl.get_program_parameter_i32(raw, glow::ACTIVE_UNIFORMS).max(0) as u32;
            let mut samplers = Vec::new();
            for u in (0..active).filter_map(|i| gl.get_active_uniform(raw, i)) {
                if SAMPLER_TYPES.contains(&u.utype) {
                    let unit = samplers.len() as u32;
                    gl.uniform_1_i32(gl.get_uniform_location(raw, &u.name).as_ref(), unit as i32);
                    samplers.push((u.name, unit));
                }
            }
            gl.use_program(None);
            samplers
        };
        Program { gl: gl.clone(), raw, label, declared, samplers }
    }

    pub fn bind(&self) {
        unsafe { self.gl.use_program(Some(self.raw)) };
    }

    /// The colour attachment the fragment output `name` writes, if the linked program has it.
    pub fn output_location(&self, name: &str) -> Option<u32> {
        u32::try_from(unsafe { self.gl.get_frag_data_location(self.raw, name) }).ok()
    }

    /// The location of `name` (an array's element as `uName[0]`). A name the sources never
    /// declare is a bug (a typo, a renamed uniform) that GL would ignore silently: it is
    /// reported as an application error through KHR_debug, so the GL-error checks of every
    /// test and example fail on it.
    fn loc(&self, name: &str) -> Option<glow::UniformLocation> {
        let base = name.split('[').next().unwrap_or(name);
        if !self.declared.is_empty() && !self.declared.contains(base) {
            self.error(&format!("{} declares no uniform {base}", self.label));
        }
        if self.unit(name).is_some() {
            self.error(&format!("{name} in {} is a sampler: bind it with set_texture", self.label));
        }
        unsafe { self.gl.get_uniform_location(self.raw, name) }
    }

    /// Reports a misuse through KHR_debug as an application error.
    fn error(&self, message: &str) {
        super::report_error(&self.gl, message);
    }

    fn unit(&self, name: &str) -> Option<u32> {
        self.samplers.iter().find(|(n, _)| n == name).map(|&(_, unit)| unit)
    }

    /// Binds `texture` to the sampler `name`, on the unit the program gave it. A name the
    /// sources never declare is an error (as for uniforms); a declared sampler the compiler
    /// optimised away binds nothing.
    pub fn set_texture(&self, name: &str, texture: &Texture) {
        match self.unit(name) {
            Some(unit) => texture.bind(unit),
            None if !self.declared.is_empty() && !self.declared.contains(name) => {
                self.error(&format!("{} declares no sampler {name}", self.label))
            }
            None if unsafe { self.gl.get_uniform_location(self.raw, name) }.is_some() => {
                self.error(&format!("{name} in {} is not a sampler", self.label))
            }
            None => {}
        }
    }

    // Setters ignore uniforms the compiler optimised away, as GL itself does for location -1.
    pub fn set_mat4(&self, name: &str, m: &Mat4) {
        unsafe { self.gl.uniform_matrix_4_f32_slice(self.loc(name).as_ref(), false, &m.to_cols_array()) };
    }
    pub fn set_mat4_array(&self, name: &str, ms: &[Mat4]) {
        let flat: Vec<f32> = ms.iter().flat_map(|m| m.to_cols_array()).collect();
        unsafe { self.gl.uniform_matrix_4_f32_slice(self.loc(name).as_ref(), false, &flat) };
    }
    pub fn set_vec2_array(&self, name: &str, vs: &[Vec2]) {
        let flat: Vec<f32> = vs.iter().flat_map(|v| v.to_array()).collect();
        unsafe { self.gl.uniform_2_f32_slice(self.loc(name).as_ref(), &flat) };
    }
    pub fn set_vec3_array(&self, name: &str, vs: &[Vec3]) {
        let flat: Vec<f32> = vs.iter().flat_map(|v| v.to_array()).collect();
        unsafe { self.gl.uniform_3_f32_slice(self.loc(name).as_ref(), &flat) };
    }
    pub fn set_f32_array(&self, name: &str, vs: &[f32]) {
        unsafe { self.gl.uniform_1_f32_slice(self.loc(name).as_ref(), vs) };
    }
    pub fn set_ivec2(&self, name: &str, v: [i32; 2]) {
        unsafe { self.gl.uniform_2_i32(self.loc(name).as_ref(), v[0], v[1]) };
    }
    pub fn set_vec3(&self, name: &str, v: Vec3) {
        unsafe { self.gl.uniform_3_f32(self.loc(name).as_ref(), v.x, v.y, v.z) };
    }
    pub fn set_vec4(&self, name: &str, v: glam::Vec4) {
        unsafe { self.gl.uniform_4_f32(self.loc(name).as_ref(), v.x, v.y, v.z, v.w) };
    }
    pub fn set_vec2(&self, name: &str, v: Vec2) {
        unsafe { self.gl.uniform_2_f32(self.loc(name).as_ref(), v.x, v.y) };
    }
    pub fn set_f32(&self, name: &str, v: f32) {
        unsafe { self.gl.uniform_1_f32(self.loc(name).as_ref(), v) };
    }
    pub fn set_i32(&self, name: &str, v: i32) {
        unsafe { self.gl.uniform_1_i32(self.loc(name).as_ref(), v) };
    }
}

impl Drop for Program {
    fn drop(&mut self) {
        unsafe { self.gl.delete_program(self.raw) };
    }
}
