//! The example contract of DESIGN.md, implemented once: shared flags ([`cli`]), the headless
//! runner that renders `--frames N` timed frames and writes `NAME.png`, `visibility.png`, the
//! debug images and `report.json` ([`run`]), and the error convention: one sentence and a
//! non-zero exit, never a panic. [`compare`] runs every registered technique side by side.

pub mod bench;
pub mod cli;
pub mod compare;
pub mod run;
pub mod ui;
pub mod viewer;

pub use cli::CommonArgs;
pub use run::{main, Renderer};
