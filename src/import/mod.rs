//! Imports: other people's depth data made into recordings (`docs/recording-format.md`)
//! that `vts track`, `vts score` and `--source replay:` read.
//!
//! - [`png`]: a folder of 16-bit depth PNGs with the camera's intrinsics and unit;
//! - [`mcap`]: a ROS 2 bag in MCAP, its `sensor_msgs/msg/Image` depth and the matching
//!   `sensor_msgs/msg/CameraInfo` ([`cdr`] decodes them).

pub mod cdr;
pub mod mcap;
pub mod png;

use std::path::{Path, PathBuf};

use vts_camera::Intrinsics;

use crate::HarnessError;

pub use png::{import_png_folder, PngFolder};

/// Where the intrinsics come from.
#[derive(Debug, Clone, PartialEq)]
pub enum IntrinsicsFrom {
    /// A JSON file holding the sidecar's `intrinsics` object (`fx`, `fy`, `cx`, `cy`,
    /// optional `distortion`), alone or as the `intrinsics` key of a larger object.
    File(PathBuf),
    /// Given directly.
    Given(Intrinsics),
}

/// Reads intrinsics from a JSON file: the object itself or its `intrinsics` key.
pub fn read_intrinsics(path: &Path) -> Result<Intrinsics, HarnessError> {
    let text = std::fs::read_to_string(path).map_err(|source| HarnessError::Io {
        path: path.into(),
        source,
    })?;
    let bad = |message: String| HarnessError::Usage {
        what: "--intrinsics",
        value: path.display().to_string(),
        message,
    };
    let value: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| bad(format!("not JSON: {e}")))?;
    let object = value.get("intrinsics").unwrap_or(&value);
    serde_json::from_value(object.clone()).map_err(|e| {
        bad(format!(
            "{e}; expected an object with fx, fy, cx, cy (pixels) and optionally distortion \
             {{k1, k2, p1, p2, k3}}, alone or under an \"intrinsics\" key"
        ))
    })
}

/// What an import wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Imported {
    /// The recording.
    pub path: PathBuf,
    /// Its frames.
    pub frames: usize,
    /// The median valid depth of its first frame, m (`None`: nothing valid): where the
    /// unit puts the scene, for the user to check (a unit 8× off can still be plausible).
    pub median_depth_m: Option<f64>,
}

/// The median valid sample of frame 0 of the recording at `path`, m.
fn median_depth_m(path: &Path) -> Result<Option<f64>, HarnessError> {
    let rec = vts_camera::recording::Recording::open(path)?;
    Ok(median_depth_of(&rec.frame(0)?))
}

/// The median valid sample of `frame`, m (`None`: nothing valid).
fn median_depth_of(frame: &vts_camera::DepthFrame) -> Option<f64> {
    let mut valid: Vec<u16> = match frame.samples() {
        vts_camera::DepthSamples::Unit16(v) => v.iter().copied().filter(|&s| s != 0).collect(),
        vts_camera::DepthSamples::Codes8(v) => {
            v.iter().map(|&c| c as u16).filter(|&s| s != 0).collect()
        }
    };
    if valid.is_empty() {
        return None;
    }
    let k = valid.len() / 2;
    let (_, m, _) = valid.select_nth_unstable(k);
    frame.encoding().decode(*m).map(f64::from)
}
