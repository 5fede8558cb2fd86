//! # shadowlab
//!
//! A teaching renderer for one lecture (see `LECTURE.md`): shadow-map projections for point
//! and directional lights, filtered shadows, PSM, cascades and ambient occlusion, each
//! technique its own example program over this one library.
//!
//! - [`context`]: where GL comes from: headless EGL (device platform) or OSMesa.
//! - [`gl`]: RAII wrappers over glow, the `KHR_debug` log, pixel readback.
//! - [`shader`]: shaders embedded from `glsl/`, with includes, defines and file:line errors.
//! - [`params`]: value parsers that keep each flag in its range.
//! - [`scene`]: meshes, bounds, camera, lights; the procedural stages and OBJ import.
//! - [`projection`]: the lecture's CPU math (cube faces, near/far fits), pure and tested.
//! - [`techniques`]: one module per technique, each reading like its slide, and their registry.
//! - [`reference`]: CPU ray casting for the ground truth the techniques are measured against.
//! - [`report`]: `report.json`, timing statistics, PNG output and labelled image grids.
//! - [`app`]: the example contract: shared flags, the headless runner, error reporting.

pub mod app;
pub mod context;
pub mod gl;
pub mod params;
pub mod projection;
pub mod reference;
pub mod report;
pub mod scene;
pub mod shader;
pub mod techniques;
