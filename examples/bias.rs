//! Shadow acne against peter-panning: constant, slope-scaled, normal-offset, receiver-plane and adaptive bias, swept over the light's elevation (BEYOND B6).
//!
//! `cargo run --release --example bias -- --help`
//!
//! To read it next to the slides, in this order:
//! 1. src/techniques/bias.rs: the five methods and their parameters
//! 2. glsl/bias/main.frag: each method's compare; glsl/common/receiver_plane.glsl: the receiver's
//!    dFdx/dFdy plane
//! 3. src/techniques/depth_map.rs: the depth map and the polygon offset (the depth-map family's home)
//! 4. src/app/claims/bias/sweep.rs: the sweep against the ray-traced truth; claims/bias.rs: the
//!    lecture's claims on it
//!
//! Every example shares the rest: src/app (flags, the run, report.json) and src/techniques/main_pass.rs.
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::bias::Bias>()
}
