//! The tracker's errors.

/// What can go wrong in the tracker. An empty or useless frame is not an error: it gives an
/// output with no hands.
#[derive(Debug, thiserror::Error)]
pub enum TrackerError {
    /// A frame's size differs from the size the tracker was set up for.
    #[error("frame {sequence} is {found_w}x{found_h}; expected {expected_w}x{expected_h} (the size of the stream's first frame or of the intrinsics)")]
    FrameSize {
        /// The frame's sequence number.
        sequence: u64,
        /// Its width.
        found_w: u32,
        /// Its height.
        found_h: u32,
        /// The width the tracker expects.
        expected_w: u32,
        /// The height the tracker expects.
        expected_h: u32,
    },
    /// A configuration value is impossible.
    #[error("tracker setting `{key}` = {value}; expected {expected}")]
    Config {
        /// The setting's key, dotted (`touch.hysteresis_mm`).
        key: &'static str,
        /// The value given.
        value: String,
        /// What would be accepted.
        expected: &'static str,
    },
    /// Two images given to one stage differ in size.
    #[error(
        "{stage}: input is {src_w}x{src_h} but output is {dst_w}x{dst_h}; expected equal sizes"
    )]
    SizeMismatch {
        /// The stage.
        stage: &'static str,
        /// Input width.
        src_w: usize,
        /// Input height.
        src_h: usize,
        /// Output width.
        dst_w: usize,
        /// Output height.
        dst_h: usize,
    },
}
