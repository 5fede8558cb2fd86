//! Filtering the shadow test: nearest, filtered depth (pointless), hardware 2×2 PCF and an N×N grid in the shader (slides F3–F6).
//!
//! `cargo run --release --example pcf -- --help`
//!
//! To read it next to the slides, in this order:
//! 1. src/techniques/pcf.rs: the filters side by side, and what each costs
//! 2. glsl/pcf/main.frag: the taps (sampler2DShadow for hardware PCF, F5), the N×N grid (F6)
//! 3. glsl/common/receiver_plane.glsl: the receiver-plane depth bias the grid uses
//! 4. src/techniques/depth_map.rs: the depth map and its shadow pass (the depth-map family's home)
//!
//! Every example shares the rest: src/app (flags, the run, report.json) and src/techniques/main_pass.rs.
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::pcf::Pcf>()
}
