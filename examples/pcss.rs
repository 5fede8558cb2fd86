//! Percentage-closer soft shadows: blocker search, penumbra by similar triangles, PCF that wide; contact hardening (BEYOND B3).
//!
//! `cargo run --release --example pcss -- --help`
//!
//! To read it next to the slides, in this order:
//! 1. src/techniques/pcss.rs: the three steps, for a directional and a point light;
//!    pcss/chain.rs: the hierarchical blocker search's chain; pcss/contact.rs: contact hardening
//!    measured against the soft reference
//! 2. glsl/pcss/main.frag: the blocker search and the variable-width filter; chain.frag: the chain
//!    of planes
//! 3. src/techniques/depth_map.rs: the depth map and its shadow pass (the depth-map family's home)
//!
//! Every example shares the rest: src/app (flags, the run, report.json) and src/techniques/main_pass.rs.
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::pcss::Pcss>()
}
