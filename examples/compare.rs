//! Every registered technique side by side, scored against the ray-traced ground truth.
//!
//! `cargo run --release --example compare -- --help`
//!
//! To read: src/app/compare/mod.rs (the run and report.md), summary.rs (the best entry per
//! question at equal memory), pictures.rs (grid.png, soft_grid.png), tune.rs (`--tune`);
//! src/app/scenarios.rs (`--scenario`); src/reference (the ray tracer every score is against);
//! src/techniques/mod.rs (the registry of entries).
fn main() -> std::process::ExitCode {
    shadowlab::app::compare::main()
}
