//! Moment shadow maps: four moments, the Hamburger 4MSM reconstruction and 16-bit storage through the optimized basis (BEYOND B2).
//!
//! `cargo run --release --example msm -- --help`
//!
//! To read it next to the slides, in this order:
//! 1. src/techniques/msm.rs: the moments, the storage and the CPU twin of the reconstruction
//! 2. src/techniques/moments.rs: the family's shared shadow pass and prefilter binding
//! 3. glsl/msm/hamburger.glsl: the reconstruction (Cholesky, the quadratic's roots);
//!    quantize.glsl: the 16-bit basis
//!
//! Every example shares the rest: src/app (flags, the run, report.json) and src/techniques/main_pass.rs.
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::msm::Msm>()
}
