//! The example contract of DESIGN.md, implemented once, in layers that import one way:
//!
//! - [`cli`]: the shared flags and what they decide (scene, light, checks), and the error
//!   convention: one sentence and a non-zero exit, never a panic ([`cli::sentence`]);
//! - [`renderer`]: one technique drawing one scene, its frame loop, readbacks and score;
//! - [`output`]: `NAME.png`, `visibility.png`, the debug images and `report.json`;
//! - [`ui`]: the egui parameter panel;
//! - [`viewer`]: the interactive window, over the four above;
//! - [`run`] (every example's `main`) and [`compare`] (every registered technique side by
//!   side, or the staged [`scenarios`]), which open the viewer with `--window`;
//! - [`bench`], which runs `compare` among its sweeps;
//! - [`claims`], the lecture's claims as experiments (the tests call them too), and
//!   [`lecture`], which writes them as one page.

pub mod bench;
pub mod claims;
pub mod cli;
pub mod compare;
pub mod lecture;
pub mod lost_shadows;
pub mod output;
pub mod renderer;
pub mod run;
pub mod scenarios;
pub mod ui;
pub mod viewer;

pub use cli::CommonArgs;
pub use renderer::Renderer;
pub use run::main;
