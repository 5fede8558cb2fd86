//! The lecture's CPU math, written once with the lecture's names and GL's conventions
//! (right-handed, clip depth -1..1, column-major). Pure functions, unit-tested without GL.
//!
//! - [`cube`]: the six point-light face projections (P1-P7).

pub mod cube;

pub use cube::{fit_point_faces, CubeFace, FitPoints, FACES};
