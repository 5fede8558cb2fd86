//! Perspective shadow maps: PSM and LiSPSM against the uniform map (slides L1–L4).
//! `cargo run --release --example psm -- --scene large`
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::psm::Psm>()
}
