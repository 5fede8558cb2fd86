//! Cascaded shadow maps: the view frustum split by depth, one map per slice (slides L5–L6).
//! `cargo run --release --example cascaded_shadows -- --scene large`
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::cascaded_shadows::CascadedShadows>()
}
