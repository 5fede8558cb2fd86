//! Screen-space ambient occlusion: banding, noise, blur (slides A3–A10).
//! `cargo run --release --example ssao -- --help`
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::ssao::Ssao>()
}
