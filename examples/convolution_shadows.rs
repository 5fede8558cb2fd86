//! Convolution shadow maps: the shadow test's Fourier coefficients, filtered like any texture (slides C1–C2).
//! `cargo run --release --example convolution_shadows -- --help`
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::convolution_shadows::ConvolutionShadows>()
}
