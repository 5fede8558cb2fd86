//! Baked ambient occlusion: cosine rays from every texel of a per-triangle atlas, per object or against the whole scene (slides A1–A2).
//!
//! `cargo run --release --example ao_bake -- --help`
//!
//! To read it next to the slides, in this order:
//! 1. src/techniques/ao_bake.rs: the atlas and the texture the main pass reads
//! 2. src/reference/bake.rs: the bake itself (the rays, per object or per scene)
//! 3. glsl/ao_bake/main.vert, main.frag: AO read from the atlas
//!
//! Every example shares the rest: src/app (flags, the run, report.json) and src/techniques/main_pass.rs.
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::ao_bake::AoBake>()
}
