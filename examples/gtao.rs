//! Ground-truth ambient occlusion: per slice the highest horizon both ways and the cosine-weighted visible arc in closed form (BEYOND B5).
//!
//! `cargo run --release --example gtao -- --help`
//!
//! To read it next to the slides, in this order:
//! 1. src/techniques/gtao.rs: the slices, steps and the passes it shares with SSAO
//! 2. glsl/gtao/gtao.frag: the horizon search and the closed-form arc
//!
//! Every example shares the rest: src/app (flags, the run, report.json) and src/techniques/main_pass.rs.
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::gtao::Gtao>()
}
