//! Filtering the shadow test: linear depth (pointless), hardware PCF, N×N PCF (slides F3–F6).
//! `cargo run --release --example pcf -- --help`
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::pcf::Pcf>()
}
