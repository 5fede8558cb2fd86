//! The lecture as one page: every slide's claim, its experiment, pictures, numbers and
//! verdict, written to out/lecture/index.html. `cargo run --release --example lecture -- --help`
//!
//! A tool like `compare` and `bench`, not a technique: it lives outside examples/ so the
//! per-technique example contract (NAME.png, visibility.png, report.json) is not asked of it.
fn main() -> std::process::ExitCode {
    shadowlab::app::lecture::main()
}
