//! P4 on real GL: render each cube face through the same face cameras the shadow pass uses,
//! each fragment writing its own world direction, then sample the cube map with samplerCube
//! in many directions: the direction read must be the direction asked. A face camera with the
//! wrong rotation stores its directions turned by 90° or 180° and fails by tens of degrees.

mod common;

use glam::Vec3;
use shadowlab::gl::{read_rgba_f32, Framebuffer, FullscreenTriangle, RenderState, Texture};
use shadowlab::projection::fit_point_faces;
use shadowlab::shader;

#[test]
fn cube_faces_store_the_directions_gl_samples() {
    let _lock = common::gl_lock();
    let gpu = common::egl();
    let gl = &gpu.gl;
    const SIZE: i32 = 64;
    let light = Vec3::new(0.7, 2.0, -1.3);
    let faces = fit_point_faces(light, &[light + Vec3::splat(5.0)], 0.1);

    // Fill: one pass per face, attached with glFramebufferTexture2D.
    let cube = Texture::new_cube(gl, glow::RGBA32F, SIZE);
    let write = shader::program(gl, "common/fullscreen.vert", "test/cube_direction.frag", &[]).unwrap();
    let triangle = FullscreenTriangle::new(gl);
    write.bind();
    write.set_vec3("uLightPos", light);
    for f in &faces {
        let fb = Framebuffer::builder(gl, SIZE, SIZE)
            .color_target(glow::TEXTURE_CUBE_MAP_POSITIVE_X + f.face as u32, &cube)
            .build()
            .unwrap();
        fb.begin(RenderState::FULLSCREEN);
        write.set_mat4("uInverseViewProjection", &f.view_projection().inverse());
        triangle.draw();
    }

    // Sample: 64 directions per row, 16 rows of a deterministic spread plus the axes.
    let target = Texture::new_2d(gl, glow::RGBA32F, 64, 1);
    let fb = Framebuffer::builder(gl, 64, 1).color(&target).build().unwrap();
    let read = shader::program(gl, "common/fullscreen.vert", "test/sample_cube.frag", &[]).unwrap();
    let mut lcg = shadowlab::scene::Lcg32(12345);
    let mut rand = || lcg.uniform() * 2.0 - 1.0;
    let mut worst: f32 = 0.0;
    let mut checked = 0;
    for batch in 0..16 {
        let dirs: Vec<Vec3> = (0..64)
            .map(|i| {
                if batch == 0 && i < 6 {
                    [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z][i] * 0.9 + Vec3::new(0.05, 0.08, 0.11)
                } else {
                    Vec3::new(rand(), rand(), rand()).normalize_or(Vec3::X)
                }
            })
            .collect();
        fb.begin(RenderState::FULLSCREEN.with_seamless_cube_map());
        read.bind();
        read.set_texture("uCube", &cube);
        read.set_vec3_array("uDirections[0]", &dirs);
        triangle.draw();
        let got = read_rgba_f32(gl, &fb, 0);
        for (i, d) in dirs.iter().enumerate() {
            let g = Vec3::new(got[i * 4], got[i * 4 + 1], got[i * 4 + 2]);
            let angle = d.normalize().dot(g.normalize()).clamp(-1.0, 1.0).acos().to_degrees();
            assert!(angle < 2.0, "direction {d} read back as {g} ({angle:.1}° off)");
            worst = worst.max(angle);
            checked += 1;
        }
    }
    eprintln!("{checked} directions, worst error {worst:.3}° (a texel is about 1.8°)");
    common::assert_no_gl_errors(&gpu);
}
