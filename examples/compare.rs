//! Every registered technique side by side, scored against the ray-traced ground truth.
//! `cargo run --release --example compare -- --help`
fn main() -> std::process::ExitCode {
    shadowlab::app::compare::main()
}
