//! # vts-tracker: the spatial-touch tracker
//!
//! Consumes [`vts_camera::DepthFrame`]s only (8-bit window codes or 16-bit samples, radial
//! or z, any size) and never sees ground truth: the same tracker runs on simulated frames,
//! recordings and live cameras. Every threshold is metric (mm), so one [`TrackerConfig`]
//! serves every sensor.
//!
//! Stages, one module each, each with scratch it reuses:
//! [`depth`] (decode to z mm) → [`noise`] (the frame's depth noise by amplitude) →
//! [`keying`] (depth window, ROI) → [`median`] (3×3 / 5×5,
//! ignores missing samples) → [`segment`] (the paper's x-depth, or depth steps) →
//! [`label`] (8-connected components) → [`reflectivity`] (wrapped surfaces out) →
//! [`moments`] (centroid, area, orientation, fingertip, 3D) → [`raw_tip`] (a far
//! fingertip the median erased, read on the raw depth) → per track
//! ([`tracks`]: predict → lost hands at a region's other end → [`assoc`] gate and match →
//! update → retire → spawn → confirm) →
//! [`filter`] (the pointer: the paper's Kalman, One Euro, an IMM; the fingertip's depth
//! with the sensor's noise) → [`touch`] (hover and touch planes) → [`screen`] → [`events`].
//!
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use vts_tracker::{Tracker, TrackerConfig};
//! let profile = vts_camera::SensorProfile::zcam();
//! let mut tracker = Tracker::new(TrackerConfig::default(), profile.intrinsics, 320, 240)?;
//! # let frame = vts_camera::DepthFrame::new_invalid(320, 240, profile.encoding, profile.kind)?;
//! let out = tracker.process(&frame)?;
//! for e in &out.events {
//!     println!("{:?} hand {} at {:?}", e.kind, e.hand, e.screen);
//! }
//! # Ok(())
//! # }
//! ```
#![deny(missing_docs)]
// Lane and axis loops index several arrays in step; iterator chains would hide that.
#![allow(clippy::needless_range_loop)]

pub mod assoc;
pub mod config;
pub mod depth;
mod error;
pub mod events;
pub mod filter;
pub mod geometry;
pub mod image;
pub mod keying;
pub mod label;
pub mod median;
pub mod moments;
pub mod noise;
pub mod plane;
pub mod raw_tip;
pub mod reflectivity;
pub mod screen;
pub mod segment;
pub mod simd;
pub mod touch;
mod tracker;
pub mod tracks;

pub use config::TrackerConfig;
pub use error::TrackerError;
pub use events::{Event, EventKind, Side};
pub use plane::Plane;
pub use touch::TouchState;
pub use tracker::{HandOutput, Measured, Output, Scratch, Tracker};
pub use vts_camera as camera;
