//! The source of frames: the simulator, a recording on disk, or a camera.

use crate::{DepthFrame, SourceError};

/// Anything that yields depth frames in order.
pub trait DepthSource {
    /// The next frame; `Ok(None)` when the stream has ended (a recording's last frame).
    fn next_frame(&mut self) -> Result<Option<DepthFrame>, SourceError>;
}
