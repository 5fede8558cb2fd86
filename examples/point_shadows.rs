//! Point light shadows with a depth cube map (slides P1–P7).
//! `cargo run --release --example point_shadows -- --help`
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::point_shadows::PointShadows>()
}
