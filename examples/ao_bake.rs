//! Baked ambient occlusion in a single-channel texture (slides A1–A2).
//! `cargo run --release --example ao_bake -- --help`
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::ao_bake::AoBake>()
}
