//! `vts import png`: a folder of 16-bit depth PNGs, with the camera's intrinsics and depth
//! unit, made into a recording.
//!
//! The frames are the folder's `*.png` in the order of the first number in their names
//! (`frame_9` before `frame_10`), stamped `i / fps`. Amplitude (IR) images, when given, are
//! the files of the same name in their own folder; every depth frame must have one. All
//! checks (16-bit, one size, a unit that puts the scene where a depth camera sees, valid
//! intrinsics) run before anything is written ([`vts_camera::import`]).

use std::path::{Path, PathBuf};

use vts_camera::import::{import_png, png_files, PngFrame, PngImport};

use super::{median_depth_m, read_intrinsics, Imported, IntrinsicsFrom};
use crate::output::Replace;
use crate::HarnessError;

/// One `vts import png` run.
#[derive(Debug, Clone, PartialEq)]
pub struct PngFolder {
    /// The folder of depth PNGs.
    pub depth_dir: PathBuf,
    /// The folder of amplitude PNGs (same names), if any.
    pub amplitude_dir: Option<PathBuf>,
    /// The intrinsics at the PNGs' resolution.
    pub intrinsics: IntrinsicsFrom,
    /// Millimetres per count of the depth PNGs (1 for mm, 0.125 for an SR305).
    pub unit_mm: f64,
    /// Frame rate, frames per second.
    pub fps: f32,
    /// Whether the samples are z or radial distances.
    pub kind: vts_camera::DepthKind,
    /// A name for the camera (the sidecar's `profile`).
    pub profile: String,
}

/// The frames of `f`: each depth PNG with its amplitude PNG when there is a folder of them.
fn frames(f: &PngFolder) -> Result<Vec<PngFrame>, HarnessError> {
    let depth = png_files(&f.depth_dir)?;
    if depth.is_empty() {
        return Err(HarnessError::MissingData {
            path: f.depth_dir.clone(),
            message: "no *.png files; expected the 16-bit depth PNGs to import".into(),
        });
    }
    depth
        .into_iter()
        .map(|d| {
            let amplitude = match &f.amplitude_dir {
                None => None,
                Some(dir) => {
                    let a = dir.join(d.file_name().unwrap_or_default());
                    if !a.is_file() {
                        return Err(HarnessError::MissingData {
                            path: a,
                            message: format!(
                                "no amplitude image for {}; expected one of the same name \
                                 for every depth frame",
                                d.display()
                            ),
                        });
                    }
                    Some(a)
                }
            };
            Ok(PngFrame {
                depth: d,
                amplitude,
            })
        })
        .collect()
}

/// Imports `f` into a recording at `out`.
pub fn import_png_folder(
    f: &PngFolder,
    out: &Path,
    replace: Replace,
) -> Result<Imported, HarnessError> {
    let intrinsics = match &f.intrinsics {
        IntrinsicsFrom::File(p) => read_intrinsics(p)?,
        IntrinsicsFrom::Given(k) => *k,
    };
    if !(f.unit_mm.is_finite() && f.unit_mm > 0.0) {
        return Err(HarnessError::Usage {
            what: "--unit-mm",
            value: f.unit_mm.to_string(),
            message: "expected the millimetres one count stands for, > 0 (1 for mm)".into(),
        });
    }
    let frames = frames(f)?;
    let spec = PngImport {
        profile: f.profile.clone(),
        intrinsics,
        unit_m: f.unit_mm / 1000.0,
        kind: f.kind,
        fps: f.fps,
    };
    let path = import_png(&frames, &spec, out, replace)?;
    Ok(Imported {
        median_depth_m: median_depth_m(&path)?,
        path,
        frames: frames.len(),
    })
}
