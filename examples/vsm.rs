//! Variance shadow maps: two moments, Chebyshev's bound, the dFdx/dFdy moment bias and light bleeding (slides V1–V9).
//!
//! `cargo run --release --example vsm -- --help`
//!
//! To read it next to the slides, in this order:
//! 1. src/techniques/vsm.rs: the two moments (V1), the moment bias (V7), Chebyshev's bound on the
//!    CPU (V5) and light-bleeding reduction (V9)
//! 2. src/techniques/moments.rs: the filterable family's shared shadow pass, main-pass binding and
//!    report
//! 3. src/techniques/prefilter.rs: the blur and mip chain (V6)
//! 4. glsl/vsm/shadow.frag: z and z² + ¼|∇z|² written; chebyshev.glsl: the bound (V5, V9)
//!
//! Every example shares the rest: src/app (flags, the run, report.json) and src/techniques/main_pass.rs.
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::vsm::Vsm>()
}
