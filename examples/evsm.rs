//! Exponential variance shadow maps: VSM's moments of exponentially warped depth, two or four components, and the exponent's float32 limit (BEYOND B1).
//!
//! `cargo run --release --example evsm -- --help`
//!
//! To read it next to the slides, in this order:
//! 1. src/techniques/evsm.rs: the warps and the smaller of the two Chebyshev bounds
//! 2. src/techniques/moments.rs and src/techniques/vsm.rs: the family's shadow pass and the bound
//!    it reuses
//! 3. glsl/evsm/warp.glsl: exp(c⁺z) and −exp(−c⁻z); shadow.frag and main.frag
//!
//! Every example shares the rest: src/app (flags, the run, report.json) and src/techniques/main_pass.rs.
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::evsm::Evsm>()
}
