//! How the harness writes its outputs: every folder and file goes through
//! [`vts_camera::output`] (whole or not at all, never over what vts did not write, one
//! writer at a time); this module adds the Ctrl-C flag and the recognisers of the harness's
//! own files.

use std::sync::atomic::{AtomicBool, Ordering};

pub use vts_camera::output::Replace;

use crate::HarnessError;

/// How a command writes its output: what an existing output may be, and the flag (set by
/// Ctrl-C) that abandons it, leaving nothing behind.
#[derive(Debug, Clone, Copy)]
pub struct Writing<'a> {
    /// What an existing output at the target may be.
    pub replace: Replace,
    /// Set to abandon the output.
    pub stop: &'a AtomicBool,
}

static NEVER: AtomicBool = AtomicBool::new(false);

impl Default for Writing<'static> {
    fn default() -> Self {
        Self {
            replace: Replace::Ours,
            stop: &NEVER,
        }
    }
}

impl Writing<'_> {
    /// `Err(Interrupted)` once the stop flag is set.
    pub fn check_stop(&self) -> Result<(), HarnessError> {
        if self.stop.load(Ordering::Relaxed) {
            Err(HarnessError::Interrupted)
        } else {
            Ok(())
        }
    }
}

/// The first bytes of a `vts track` output: a JSON line of a tracker output.
pub fn is_tracks(head: &[u8]) -> bool {
    head.starts_with(b"{\"frame\":")
}

/// The first bytes of a `vts score --out` metrics file.
pub fn is_metrics(head: &[u8]) -> bool {
    let text = String::from_utf8_lossy(head);
    text.trim_start().starts_with('{') && text.contains("\"truth_hands\"")
}

/// The first bytes of a PLY file vts wrote.
pub fn is_vts_ply(head: &[u8]) -> bool {
    head.starts_with(b"ply\n") && String::from_utf8_lossy(head).contains("comment vts point cloud")
}
