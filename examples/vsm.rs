//! Variance shadow maps: moments, Chebyshev's bound, the dFdx/dFdy moment bias, light bleeding (slides V1–V9).
//! `cargo run --release --example vsm -- --help`
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::vsm::Vsm>()
}
