//! Convolution shadow maps: the shadow test's Fourier series, stored as sin/cos(c_k·z0), filtered, and its ringing (slides C1–C2).
//!
//! `cargo run --release --example convolution_shadows -- --help`
//!
//! To read it next to the slides, in this order:
//! 1. src/techniques/convolution_shadows.rs: the terms, their targets and the reconstruction
//! 2. src/techniques/moments.rs: the filterable family's shared shadow pass and prefilter binding
//! 3. glsl/convolution_shadows/coefficients.glsl: what is stored; series.glsl: the series summed
//!
//! Every example shares the rest: src/app (flags, the run, report.json) and src/techniques/main_pass.rs.
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::convolution_shadows::ConvolutionShadows>()
}
