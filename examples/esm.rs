//! Exponential shadow maps: store exp(C·z0), prefilter it, multiply by exp(-C·z) (slides F7, F8, E1–E4).
//! `cargo run --release --example esm -- --help`
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::esm::Esm>()
}
