//! Moment shadow maps: four moments and the Hamburger 4MSM reconstruction (BEYOND.md B2).
//! `cargo run --release --example msm -- --help`
fn main() -> std::process::ExitCode {
    shadowlab::app::main::<shadowlab::techniques::msm::Msm>()
}
