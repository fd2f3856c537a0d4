//! # vts-driver: real depth cameras as frame sources
//!
//! The tracker that runs on the simulator runs unchanged on a camera: each source here is a
//! [`vts_camera::DepthSource`] whose frames carry their unit, and whose
//! [`vts_camera::StreamInfo`] carries the camera's own intrinsics.
//!
//! - `orbbec` (feature `orbbec`): Orbbec Femto Bolt / Femto Mega (the Azure Kinect's TOF
//!   sensor), Astra 2 and Gemini through the Orbbec SDK v2, via `orbbec-sdk-sys`, which
//!   builds the SDK from source (needs `cmake` and `libclang-dev`).
//! - `v4l2` (feature `v4l2`): depth cameras that show up as plain V4L2 devices with `Z16`
//!   or `Y16` frames (an Intel RealSense D4xx through uvcvideo, for instance).
//! - [`convert`] (always built): the buffer, scale, calibration, clock and error mappings
//!   the backends share, tested without hardware.
//!
//! Failures are [`vts_camera::SourceError`]s with the backend's own message: no camera
//! attached is `NoDevice`, a camera unplugged mid-stream `Disconnected`, a late frame
//! `Timeout` (all three [`vts_camera::SourceError::is_transient`], what a reconnecting
//! reader waits out); a bad mode, a permission or a malformed buffer is `Backend`.
#![deny(missing_docs)]

use std::time::Duration;

pub mod convert;
#[cfg(feature = "orbbec")]
pub mod orbbec;
#[cfg(feature = "v4l2")]
pub mod v4l2;

/// The depth mode asked of a camera; `None` leaves the choice to the device's default.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ModeRequest {
    /// Width, pixels.
    pub width: Option<u32>,
    /// Height, pixels.
    pub height: Option<u32>,
    /// Frames per second.
    pub fps: Option<u32>,
}

/// How long a source waits for one frame before it reports [`vts_camera::SourceError::Timeout`].
pub const DEFAULT_FRAME_TIMEOUT: Duration = Duration::from_millis(2000);
