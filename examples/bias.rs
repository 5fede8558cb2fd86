//! Bias against acne: constant, slope-scaled, normal offset, receiver plane, adaptive (BEYOND.md B6).
//! `cargo run --release --example bias -- --help`
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::bias::Bias>()
}
