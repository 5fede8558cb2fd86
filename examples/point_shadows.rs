//! A point light's depth cube map: six 90° faces turned to GL's cube-map table, near and far fitted per face (slides P1–P7).
//!
//! `cargo run --release --example point_shadows -- --help`
//!
//! To read it next to the slides, in this order:
//! 1. src/techniques/point_shadows.rs: the shadow pass into GL_TEXTURE_CUBE_MAP_POSITIVE_X + i
//!    (P1–P3) and the lookup
//! 2. src/projection/cube.rs: the face cameras (P4), their 90° projections (P5) and the near/far
//!    fit (P6, P7), unit-tested
//! 3. glsl/point_shadows/distance.vert, distance.frag: what the cube stores; main.frag: the lookup
//!    and compare
//!
//! Every example shares the rest: src/app (flags, the run, report.json) and src/techniques/main_pass.rs.
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::point_shadows::PointShadows>()
}
