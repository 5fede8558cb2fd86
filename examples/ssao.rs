//! Screen-space ambient occlusion: the G-buffer, a kernel in a small texture, banding, per-pixel rotation and the blur (slides A3–A10).
//!
//! `cargo run --release --example ssao -- --help`
//!
//! To read it next to the slides, in this order:
//! 1. src/techniques/ssao.rs: the G-buffer, the kernel texture (A7) and the passes
//! 2. glsl/ssao/gbuffer.vert, gbuffer.frag: depth and normals; ssao.frag: the hemisphere against
//!    the depth buffer (A5, A6, A8, A9); blur.frag (A10)
//!
//! Every example shares the rest: src/app (flags, the run, report.json) and src/techniques/main_pass.rs.
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::ssao::Ssao>()
}
