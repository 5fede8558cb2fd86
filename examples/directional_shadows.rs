//! Directional light shadows: one orthographic shadow map, fitted (slides D1–D7, F1–F2).
//! `cargo run --release --example directional_shadows -- --help`
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::directional_shadows::DirectionalShadows>()
}
