//! # vts-camera: the depth-camera contract
//!
//! Everything the simulator produces and the tracker consumes passes through the types in
//! this crate, and nothing else: [`DepthFrame`] (the samples exactly as a sensor delivers
//! them, plus what is needed to turn each one into metres), [`Intrinsics`] (pinhole +
//! Brown–Conrady), [`SensorProfile`] presets, the [`DepthSource`] trait, and TUM-style
//! [recordings](recording).
//!
//! ## Coordinate frame
//! The camera frame is OpenCV's: x to the right, y down, z forward along the optical axis,
//! in metres. Pixel `(u, v)` (column, row, both from 0) has its centre at image coordinates
//! `(u, v)`, the same convention in which `cx`, `cy` are given.
//!
//! ## Radial versus z
//! A time-of-flight sensor measures the *radial* path length `|P|` from the optical centre;
//! most depth images store the *z* coordinate. Every frame says which one it holds
//! ([`DepthKind`]), and [`Intrinsics::point_from_depth`] honours it.
#![deny(missing_docs)]

pub mod cloud;
mod error;
mod frame;
pub mod import;
mod intrinsics;
pub mod output;
mod profile;
pub mod recording;
mod source;

pub use cloud::{PlyFormat, PointCloud};
pub use error::{CameraError, SourceError};
pub use frame::{DepthEncoding, DepthFrame, DepthKind, DepthSamples, DepthWindow};
pub use intrinsics::{Distortion, Intrinsics};
pub use profile::{MeasurementPrinciple, Preset, SensorProfile, SPEED_OF_LIGHT};
pub use source::{DepthSource, Paced, StreamInfo};
