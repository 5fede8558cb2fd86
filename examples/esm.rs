//! Exponential shadow maps: exp(C·z0) stored, prefiltered, and float32's limit on C (slides F7, F8, E1–E4).
//!
//! `cargo run --release --example esm -- --help`
//!
//! To read it next to the slides, in this order:
//! 1. src/techniques/esm.rs: what ESM stores and how it reconstructs, C and log space (E4)
//! 2. src/techniques/moments.rs: the filterable family's shared shadow pass, main-pass binding and
//!    report
//! 3. src/techniques/prefilter.rs: the separable blur and the mip chain the family shares (F7)
//! 4. glsl/esm/shadow.frag: exp(C·z0) written (E2); esm.glsl: exp(−C·z) times the filtered value
//!    (E1, E3)
//!
//! Every example shares the rest: src/app (flags, the run, report.json) and src/techniques/main_pass.rs.
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::esm::Esm>()
}
