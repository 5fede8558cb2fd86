//! Exponential variance shadow maps: EVSM2 and EVSM4, the float32 limit of the exponents (BEYOND.md B1).
//! `cargo run --release --example evsm -- --help`
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::evsm::Evsm>()
}
