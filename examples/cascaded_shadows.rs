//! Cascaded shadow maps: K maps split by the practical rule or by SDSM's reduced depth range, blended across the seams (slides L1, L2, L5, L6; BEYOND B4).
//!
//! `cargo run --release --example cascaded_shadows -- --help`
//!
//! To read it next to the slides, in this order:
//! 1. src/techniques/cascaded_shadows.rs: the splits, each cascade's fit and the lookup;
//!    cascaded_shadows/maps.rs: the K layers, drawn in K passes or one layered pass;
//!    cascaded_shadows/sdsm.rs: SDSM's depth pre-pass and reduction
//! 2. src/projection/cascades.rs: the split rules and the fits, unit-tested
//! 3. glsl/cascaded_shadows/main.frag: choosing and blending cascades; reduce.frag: SDSM's depth
//!    reduction; layered.geom
//!
//! Every example shares the rest: src/app (flags, the run, report.json) and src/techniques/main_pass.rs.
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::cascaded_shadows::CascadedShadows>()
}
