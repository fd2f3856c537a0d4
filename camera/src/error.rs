//! Typed errors of the camera crate.

use std::path::PathBuf;

/// What can go wrong building, reading or writing frames and recordings.
#[derive(Debug, thiserror::Error)]
pub enum CameraError {
    /// A file could not be read, written, created or renamed.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder concerned.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// An output target holds something this command may not replace.
    #[error("{path}: {reason}")]
    OutputExists {
        /// The output path given.
        path: PathBuf,
        /// What is there and what would be allowed.
        reason: String,
    },
    /// Another process is writing the same output right now.
    #[error("{path}: another vts process is writing this output now (it holds {lock}); wait for it to finish or choose another path")]
    Busy {
        /// The output path given.
        path: PathBuf,
        /// The lock file held by the other process.
        lock: PathBuf,
    },
    /// A value read from a file is out of its range.
    #[error("{path}: {key} = {value}; expected {expected}")]
    Field {
        /// The file.
        path: PathBuf,
        /// The key (or index line) holding the value.
        key: String,
        /// The value found.
        value: String,
        /// What is allowed.
        expected: String,
    },
    /// A PNG could not be decoded (corrupt, truncated, not a PNG) or encoded.
    #[error("{path}: not a readable PNG: {message}")]
    Png {
        /// The PNG file.
        path: PathBuf,
        /// The decoder's message.
        message: String,
    },
    /// A PNG has the wrong pixel format for the recording's encoding.
    #[error("{path}: pixel format is {found}, expected {expected}")]
    PixelFormat {
        /// The PNG file.
        path: PathBuf,
        /// What the file holds (e.g. `L8`, `Rgb8`).
        found: String,
        /// What the recording's sidecar says it must hold.
        expected: &'static str,
    },
    /// A frame's size differs from the size the recording (or the caller) expects.
    #[error("{context}: frame is {found_width}x{found_height}, expected {expected_width}x{expected_height}")]
    FrameSize {
        /// The file, or the operation, that saw the mismatch.
        context: String,
        /// Width found.
        found_width: u32,
        /// Height found.
        found_height: u32,
        /// Width expected.
        expected_width: u32,
        /// Height expected.
        expected_height: u32,
    },
    /// The recording's sidecar (`vts-recording.json`) is missing.
    #[error("{path}: missing recording sidecar (expected a vts recording folder with vts-recording.json)")]
    MissingSidecar {
        /// The sidecar path that was looked for.
        path: PathBuf,
    },
    /// The sidecar or the frame index exists but does not parse.
    #[error("{path}:{line}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line (0 when unknown).
        line: usize,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A value is out of its valid range (e.g. a depth window with near >= far).
    #[error("invalid {what}: {message}")]
    Invalid {
        /// The quantity concerned.
        what: &'static str,
        /// What was wrong and what was expected.
        message: String,
    },
    /// The samples do not match the frame's encoding (8-bit data for a 16-bit encoding, or
    /// the other way round), or the buffer length does not match width × height.
    #[error("{context}: {message}")]
    Samples {
        /// The operation concerned.
        context: String,
        /// What was wrong and what was expected.
        message: String,
    },
}

/// What a [`crate::DepthSource`] reports when it cannot deliver a frame.
#[derive(Debug, thiserror::Error)]
pub enum SourceError {
    /// No device is attached (or none matches what was asked for).
    #[error("no camera: {0}")]
    NoDevice(String),
    /// The device went away while streaming (unplugged, reset, or its driver gave up).
    #[error("{source_name}: camera disconnected: {message}")]
    Disconnected {
        /// Which source (e.g. `orbbec`, `v4l2:/dev/video2`).
        source_name: String,
        /// What the backend said.
        message: String,
    },
    /// The device did not deliver a frame in time.
    #[error("timed out after {millis} ms waiting for a frame")]
    Timeout {
        /// How long was waited.
        millis: u64,
    },
    /// A recording or frame could not be read or decoded.
    #[error(transparent)]
    Camera(#[from] CameraError),
    /// The source (simulator, SDK) failed for its own reason; the message says which.
    #[error("{source_name}: {message}")]
    Backend {
        /// Which source (e.g. `sim`, `orbbec`).
        source_name: String,
        /// The backend's message.
        message: String,
    },
}

impl SourceError {
    /// True for the errors a camera recovers from by itself (none attached yet, unplugged,
    /// a late frame): what waiting and reopening can cure, as opposed to a bad recording or
    /// an unsupported mode.
    pub fn is_transient(&self) -> bool {
        matches!(
            self,
            SourceError::NoDevice(_)
                | SourceError::Disconnected { .. }
                | SourceError::Timeout { .. }
        )
    }
}
