//! Perspective shadow maps and LiSPSM on a 1.2 km street: more texels near the camera, and the view towards the light where it barely helps (slides L1–L4).
//!
//! `cargo run --release --example psm -- --help`
//!
//! To read it next to the slides, in this order:
//! 1. src/techniques/psm.rs: the three variants and the shadow pass
//! 2. src/projection/psm.rs: the post-perspective light, the inverted projection and LiSPSM's
//!    n_opt, unit-tested
//! 3. glsl/psm/main.frag: the lookup
//!
//! Every example shares the rest: src/app (flags, the run, report.json) and src/techniques/main_pass.rs.
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::psm::Psm>()
}
