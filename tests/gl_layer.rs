//! The GL layer on real GL: the KHR_debug log catches errors, framebuffers are checked when
//! built, shader errors name the GLSL file and line, readback puts the top row first.

mod common;

use glow::HasContext;
use shadowlab::gl::{clear_rect, read_rgba8, Framebuffer, RenderState, Texture};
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
    fb.begin(RenderState::FULLSCREEN);
    unsafe {
        gl.clear_color(0.0, 0.0, 1.0, 1.0);
        gl.clear(glow::COLOR_BUFFER_BIT);
    }
    // GL's row 0 is the bottom: paint it red.
    clear_rect(gl, [0, 0, 4, 1], [1.0, 0.0, 0.0, 1.0]);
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
    let program = shader::program(&gpu.gl, "common/fullscreen.vert", "ssao/blur.frag", &[]).unwrap();
    program.bind();
    let declared = shader::declared_uniforms(&shader::preprocess("ssao/blur.frag", &[]).unwrap().text);
    assert!(declared.contains("uTile"), "{declared:?}");
    program.set_i32("uTile", 4);
    assert!(gpu.errors().is_empty(), "uTile is declared: {:?}", gpu.errors());
    program.set_f32("uNoSuchUniform", 1.0);
    let errors = gpu.errors();
    assert!(errors.iter().any(|e| e.message.contains("declares no uniform uNoSuchUniform")), "{errors:?}");
}

/// Samplers are bound by name: the program gives each active sampler its own texture unit
/// when it is made, so two samplers never share one; a sampler name the sources never declare
/// is an error, and so is setting a sampler's unit by hand.
#[test]
fn samplers_are_bound_by_name_on_units_the_program_assigns() {
    let _lock = common::gl_lock();
    let gpu = common::egl();
    let gl = &gpu.gl;
    let program =
        shader::program(gl, "common/fullscreen.vert", "ssao/blur.frag", &[("BILATERAL", "1".into())]).unwrap();
    let units: Vec<i32> = ["uAo", "uPosition"]
        .iter()
        .map(|name| unsafe {
            let mut unit = [-1];
            gl.get_uniform_i32(program.raw, &gl.get_uniform_location(program.raw, name).expect(name), &mut unit);
            unit[0]
        })
        .collect();
    assert_ne!(units[0], units[1], "two samplers on one unit");
    program.bind();
    let (ao, position) = (Texture::new_2d(gl, glow::R8, 4, 4), Texture::new_2d(gl, glow::RGBA16F, 4, 4));
    program.set_texture("uAo", &ao);
    program.set_texture("uPosition", &position);
    for (unit, texture) in units.iter().zip([&ao, &position]) {
        let bound = unsafe {
            gl.active_texture(glow::TEXTURE0 + *unit as u32);
            gl.get_parameter_i32(glow::TEXTURE_BINDING_2D)
        };
        assert_eq!(bound as u32, texture.raw.0.get(), "unit {unit}");
    }
    assert!(gpu.errors().is_empty(), "{:?}", gpu.errors());
    program.set_texture("uNoSuchSampler", &ao);
    program.set_i32("uAo", 0);
    let errors: Vec<String> = gpu.errors().into_iter().map(|e| e.message).collect();
    assert!(errors.iter().any(|e| e.contains("declares no sampler uNoSuchSampler")), "{errors:?}");
    assert!(errors.iter().any(|e| e.contains("uAo in") && e.contains("is a sampler")), "{errors:?}");
}

/// What glIsEnabled, glGetIntegerv and glGetFloatv say about the state `apply` manages.
fn read_state(gl: &shadowlab::gl::Gl) -> Vec<(&'static str, f32)> {
    let on = |cap| if unsafe { gl.is_enabled(cap) } { 1.0 } else { 0.0 };
    let int = |name| unsafe { gl.get_parameter_i32(name) } as f32;
    let float = |name| unsafe { gl.get_parameter_f32(name) };
    vec![
        ("depth test", on(glow::DEPTH_TEST)),
        ("depth func", int(glow::DEPTH_FUNC)),
        ("depth mask", int(glow::DEPTH_WRITEMASK)),
        ("cull", on(glow::CULL_FACE)),
        ("cull face", int(glow::CULL_FACE_MODE)),
        ("polygon offset", on(glow::POLYGON_OFFSET_FILL)),
        ("offset factor", float(glow::POLYGON_OFFSET_FACTOR)),
        ("offset units", float(glow::POLYGON_OFFSET_UNITS)),
        ("clip distance 0", on(glow::CLIP_DISTANCE0)),
        ("seamless cube map", on(glow::TEXTURE_CUBE_MAP_SEAMLESS)),
        ("blend", on(glow::BLEND)),
        ("scissor", on(glow::SCISSOR_TEST)),
        ("colour mask", unsafe {
            let mut m = [0i32; 4];
            gl.get_parameter_i32_slice(glow::COLOR_WRITEMASK, &mut m);
            m.iter().sum::<i32>() as f32
        }),
    ]
}

/// What `read_state` must say after `state` is applied.
fn expected(state: &RenderState) -> Vec<(&'static str, f32)> {
    use shadowlab::gl::DepthTest;
    let flag = |b: bool| if b { 1.0 } else { 0.0 };
    let offset = state.polygon_offset.map(|o| (o.slope, o.constant)).unwrap_or((0.0, 0.0));
    vec![
        ("depth test", flag(state.depth != DepthTest::Off)),
        ("depth func", (if state.depth == DepthTest::Greater { glow::GREATER } else { glow::LESS }) as f32),
        ("depth mask", 1.0),
        ("cull", flag(state.cull_back)),
        ("cull face", glow::BACK as f32),
        ("polygon offset", flag(state.polygon_offset.is_some())),
        ("offset factor", offset.0),
        ("offset units", offset.1),
        ("clip distance 0", flag(state.clip_distance0)),
        ("seamless cube map", flag(state.seamless_cube_map)),
        ("blend", 0.0),
        ("scissor", 0.0),
        ("colour mask", 4.0),
    ]
}

/// Every part of a render state is set by `apply`, whatever the pass before left: a state
/// applied after an opposite one reads back the same as applied after a fresh context.
#[test]
fn a_render_state_sets_all_of_itself_whatever_came_before() {
    use shadowlab::gl::DepthTest;
    let _lock = common::gl_lock();
    let gpu = common::egl();
    let gl = &gpu.gl;
    let everything = RenderState {
        depth: DepthTest::Greater,
        cull_back: true,
        polygon_offset: Some(shadowlab::gl::PolygonOffset { slope: 2.0, constant: 3.0 }),
        clip_distance0: true,
        seamless_cube_map: true,
    };
    for state in [RenderState::SCENE, RenderState::FULLSCREEN, everything] {
        state.apply(gl);
        let clean = read_state(gl);
        assert_eq!(clean, expected(&state), "{state:?} on a fresh context");
        // What egui's painter and a careless pass leave behind.
        unsafe {
            gl.enable(glow::BLEND);
            gl.enable(glow::SCISSOR_TEST);
            gl.color_mask(false, true, false, true);
            gl.depth_mask(false);
            gl.cull_face(glow::FRONT);
        }
        for other in [RenderState::SCENE, RenderState::FULLSCREEN, everything] {
            other.apply(gl);
            unsafe { gl.depth_mask(false) };
            state.apply(gl);
            assert_eq!(read_state(gl), clean, "{state:?} after {other:?}");
        }
        // The states differ in what they set (or the comparison above proves nothing).
        if state != everything {
            everything.apply(gl);
            assert_ne!(read_state(gl), clean, "{state:?} reads like {everything:?}");
        }
    }
    common::assert_no_gl_errors(&gpu);
}

/// One headless context per thread at a time: a second one would take every GL call, the
/// older one's readbacks too, so a test comparing two frames would compare one with itself.
#[test]
fn a_second_headless_context_is_refused_while_one_lives() {
    use shadowlab::context::Backend;
    use shadowlab::gl::Gpu;
    let _lock = common::gl_lock();
    let first = common::egl();
    let second = Gpu::headless(Backend::Egl, None).err().expect("a second context was made");
    assert!(second.to_string().contains("already alive"), "{second}");
    drop(first);
    assert!(Gpu::headless(Backend::Egl, None).is_ok(), "no context after the first was dropped");
}
