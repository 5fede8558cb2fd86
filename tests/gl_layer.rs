//! The GL layer on real GL: the KHR_debug log catches errors, framebuffers are checked when
//! built, shader errors name the GLSL file and line, readback puts the top row first.

mod common;

use glow::HasContext;
use shadowlab::gl::{read_rgba8, Framebuffer, Texture};
use shadowlab::shader;

#[test]
fn the_debug_log_catches_a_gl_error() {
    let _lock = common::gl_lock();
    let gpu = common::egl();
    assert!(gpu.errors().is_empty());
    unsafe { gpu.gl.enable(0x1234) }; // GL_INVALID_ENUM
    let errors = gpu.errors();
    assert!(!errors.is_empty(), "an invalid glEnable went unnoticed");
}

#[test]
fn an_incomplete_framebuffer_fails_when_built() {
    let _lock = common::gl_lock();
    let gpu = common::egl();
    // A depth format as a colour attachment is not colour-renderable.
    let depth = Texture::new_2d(&gpu.gl, glow::DEPTH_COMPONENT24, 16, 16);
    let result = Framebuffer::builder(&gpu.gl, 16, 16).color(&depth).build();
    assert!(result.is_err(), "an incomplete framebuffer was accepted");
}

#[test]
fn a_shader_error_names_the_included_file_and_line() {
    let _lock = common::gl_lock();
    let gpu = common::egl();
    let err = shader::program(&gpu.gl, "common/fullscreen.vert", "test/compile_error.frag", &[])
        .err()
        .expect("the test shader must not compile");
    let msg = err.to_string();
    assert!(msg.contains("glsl/test/broken_include.glsl:4"), "{msg}");
}

#[test]
fn readback_puts_the_top_row_first() {
    let _lock = common::gl_lock();
    let gpu = common::egl();
    let gl = &gpu.gl;
    let color = Texture::new_2d(gl, glow::RGBA8, 4, 4);
    let fb = Framebuffer::builder(gl, 4, 4).color(&color).build().unwrap();
    fb.bind();
    unsafe {
        gl.clear_color(0.0, 0.0, 1.0, 1.0);
        gl.clear(glow::COLOR_BUFFER_BIT);
        // GL's row 0 is the bottom: paint it red.
        gl.enable(glow::SCISSOR_TEST);
        gl.scissor(0, 0, 4, 1);
        gl.clear_color(1.0, 0.0, 0.0, 1.0);
        gl.clear(glow::COLOR_BUFFER_BIT);
        gl.disable(glow::SCISSOR_TEST);
    }
    let img = read_rgba8(gl, &fb, 0);
    assert_eq!(img.get_pixel(0, 3).0, [255, 0, 0, 255], "bottom row of the image");
    assert_eq!(img.get_pixel(0, 0).0, [0, 0, 255, 255], "top row of the image");
    common::assert_no_gl_errors(&gpu);
}

/// A uniform name the program's sources never declare (a typo GL would ignore silently) is a
/// GL error in the debug log; a declared one, even if the compiler dropped it, is not.
#[test]
fn an_undeclared_uniform_name_is_an_error() {
    let _lock = common::gl_lock();
    let gpu = common::egl();
    let program = shader::program(&gpu.gl, "common/fullscreen.vert", "common/present.frag", &[]).unwrap();
    program.bind();
    let declared = shader::declared_uniforms(&shader::preprocess("common/present.frag", &[]).unwrap().text);
    let name = declared.iter().next().expect("present.frag declares a uniform").clone();
    program.set_i32(&name, 0);
    assert!(gpu.errors().is_empty(), "{name} is declared: {:?}", gpu.errors());
    program.set_f32("uNoSuchUniform", 1.0);
    let errors = gpu.errors();
    assert!(errors.iter().any(|e| e.message.contains("declares no uniform uNoSuchUniform")), "{errors:?}");
}
