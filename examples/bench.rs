//! The benchmark: every technique timed and swept along its cost drivers.
//! `cargo run --release --example bench -- --help`
fn main() -> std::process::ExitCode {
    shadowlab::app::bench::main()
}
