//! One orthographic shadow map for a directional light, fitted to the scene or to what the camera sees, with tight axes and texel snapping (slides D1–D7, F1–F2).
//!
//! `cargo run --release --example directional_shadows -- --help`
//!
//! To read it next to the slides, in this order:
//! 1. src/techniques/directional_shadows.rs: the fit, the shadow pass and the lookup
//! 2. src/projection/ortho.rs: the centre and axes (D1, D2), the box fit (D4), the visible region
//!    (D6), texel snapping (F2); src/projection/rect.rs: the tightest axes (D3, D7)
//! 3. src/techniques/depth_map.rs: the depth map and its shadow pass (the depth-map family's home);
//!    glsl/common/depth.vert, depth.frag: the depth pass; glsl/directional_shadows/main.frag: the
//!    compare
//!
//! Every example shares the rest: src/app (flags, the run, report.json) and src/techniques/main_pass.rs.
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::directional_shadows::DirectionalShadows>()
}
