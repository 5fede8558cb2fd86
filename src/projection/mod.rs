//! The lecture's CPU math, written once with the lecture's names and GL's conventions
//! (right-handed, clip depth -1..1, column-major). Pure functions, unit-tested without GL.
//!
//! - [`camera`]: the main camera's near and far, fitted to what it sees.
//! - [`cascades`]: cascade split distances and per-cascade boxes (L5, L6).
//! - [`cube`]: the six point-light face projections (P1-P7).
//! - [`ortho`]: the directional light's orthographic fits (D1-D7) and texel snapping (F2).
//! - [`psm`]: perspective shadow maps, PSM and LiSPSM (L3, L4).
//! - [`rect`]: convex hull and minimum-area rectangle, for the tight axes of D3/D7.

pub mod camera;
pub mod cascades;
pub mod cube;
pub mod ortho;
pub mod psm;
pub mod rect;

pub use cube::{fit_point_faces, CubeFace, FitPoints, FACES};
