//! Depth frames vts did not write, made into a recording: 16-bit depth PNGs (a folder, or
//! a list), each optionally with a 16-bit amplitude / IR PNG, plus the camera's intrinsics
//! and depth unit.
//!
//! Everything is checked before anything is written, and the message names the file, what
//! it holds and what was expected: every depth image 16-bit grey and of one size, every
//! amplitude image 16-bit grey of that size, and a unit that puts the scene where a depth
//! camera sees (the median valid sample of the frames within [`PLAUSIBLE_M`]). A wrong unit
//! (mm taken for 0.1 mm, say) otherwise gives a tracker that silently finds nothing.

use std::path::{Path, PathBuf};

use crate::output::Replace;
use crate::recording::{read_png_gray, RecordingMeta, RecordingWriter};
use crate::{CameraError, DepthEncoding, DepthFrame, DepthKind, DepthSamples, Intrinsics};

/// The median valid depth of an imported sequence must fall in this range, metres: nearer
/// than any depth camera measures or beyond what it reaches indoors is a wrong unit.
pub const PLAUSIBLE_M: (f64, f64) = (0.1, 15.0);

/// What the PNGs do not say about themselves.
#[derive(Debug, Clone, PartialEq)]
pub struct PngImport {
    /// A name for the camera, recorded as the sidecar's profile.
    pub profile: String,
    /// Intrinsics at the PNGs' resolution.
    pub intrinsics: Intrinsics,
    /// Metres per count of the depth PNGs (0.001 for mm).
    pub unit_m: f64,
    /// Whether the samples are z or radial distances.
    pub kind: DepthKind,
    /// Frame rate, frames per second: frame `i` is stamped `i / fps` seconds.
    pub fps: f32,
}

/// One frame to import.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PngFrame {
    /// The 16-bit depth PNG.
    pub depth: PathBuf,
    /// Its 16-bit amplitude (active brightness, IR) PNG, if there is one.
    pub amplitude: Option<PathBuf>,
}

/// The `*.png` files of `dir`, ordered by the first number in their names (`frame_9` before
/// `frame_10`), names without a number last, by name.
pub fn png_files(dir: &Path) -> Result<Vec<PathBuf>, CameraError> {
    let entries = std::fs::read_dir(dir).map_err(|source| CameraError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")))
        .collect();
    files.sort_by_cached_key(|p| frame_order(p));
    Ok(files)
}

/// The order of frame files: by the first number in the file name (`frame_9` before
/// `frame_10`), names without a number last, then by name.
pub fn frame_order(path: &Path) -> (u64, String) {
    let name = path
        .file_name()
        .unwrap_or_default()
        .to_string_lossy()
        .into_owned();
    let digits: String = name
        .chars()
        .skip_while(|c| !c.is_ascii_digit())
        .take_while(|c| c.is_ascii_digit())
        .collect();
    (digits.parse::<u64>().unwrap_or(u64::MAX), name)
}

/// Reads one frame: its depth (16-bit, `size` when given) and amplitude.
pub fn read_png_frame(
    frame: &PngFrame,
    spec: &PngImport,
    size: Option<(u32, u32)>,
) -> Result<DepthFrame, CameraError> {
    let (w, h, samples) = read_png_gray(&frame.depth, size)?;
    if let DepthSamples::Codes8(_) = samples {
        return Err(CameraError::PixelFormat {
            path: frame.depth.clone(),
            found: "L8 (8-bit grey)".into(),
            expected: "L16 (16-bit depth in a fixed unit; an 8-bit image has lost the depth)",
        });
    }
    let encoding = DepthEncoding::Unit16 {
        unit_m: spec.unit_m,
    };
    let mut out = DepthFrame::from_samples(w, h, encoding, spec.kind, samples)?;
    if let Some(path) = &frame.amplitude {
        match read_png_gray(path, Some((w, h)))? {
            (_, _, DepthSamples::Unit16(a)) => out.set_amplitude(Some(a))?,
            (_, _, DepthSamples::Codes8(a)) => {
                // 8-bit IR is common and loses nothing a threshold needs.
                out.set_amplitude(Some(a.into_iter().map(u16::from).collect()))?
            }
        }
    }
    Ok(out)
}

/// Checks the frame list and the unit's encoding before any file is read.
fn check_spec(frames: &[PngFrame], spec: &PngImport) -> Result<(), CameraError> {
    if frames.is_empty() {
        return Err(CameraError::Invalid {
            what: "import",
            message: "no PNG frames given; expected at least one 16-bit depth PNG".into(),
        });
    }
    DepthEncoding::Unit16 {
        unit_m: spec.unit_m,
    }
    .validate()
}

/// Reads frame `i` of `frames` (at `size` when given), stamped `i / fps`.
fn read_nth(
    frames: &[PngFrame],
    i: usize,
    spec: &PngImport,
    size: Option<(u32, u32)>,
) -> Result<DepthFrame, CameraError> {
    let mut d = read_png_frame(&frames[i], spec, size)?;
    d.sequence = i as u64;
    d.timestamp_s = i as f64 / spec.fps as f64;
    Ok(d)
}

/// Reads every frame (checking sizes and the unit), stamped `i / fps`.
pub fn read_png_frames(
    frames: &[PngFrame],
    spec: &PngImport,
) -> Result<Vec<DepthFrame>, CameraError> {
    check_spec(frames, spec)?;
    let mut out: Vec<DepthFrame> = Vec::with_capacity(frames.len());
    let mut unit = UnitCheck::default();
    for i in 0..frames.len() {
        let size = out.first().map(|f| (f.width(), f.height()));
        let d = read_nth(frames, i, spec, size)?;
        unit.add(&d);
        out.push(d);
    }
    unit.check(spec, &frames[0].depth)?;
    Ok(out)
}

/// The median valid sample (every 7th pixel of every frame, by a histogram of the 16-bit
/// values, so a folder of any length takes 256 KiB) times the unit must be plausible.
#[derive(Debug, Clone)]
struct UnitCheck {
    counts: Vec<u64>,
    total: u64,
}

impl Default for UnitCheck {
    fn default() -> Self {
        Self {
            counts: vec![0; 1 << 16],
            total: 0,
        }
    }
}

impl UnitCheck {
    fn add(&mut self, frame: &DepthFrame) {
        if let DepthSamples::Unit16(v) = frame.samples() {
            for &s in v.iter().step_by(7).filter(|&&s| s != 0) {
                self.counts[s as usize] += 1;
                self.total += 1;
            }
        }
    }

    /// The median of the samples added (the upper one of an even count).
    fn median(&self) -> Option<u16> {
        if self.total == 0 {
            return None;
        }
        let k = self.total / 2 + 1;
        let mut seen = 0;
        self.counts
            .iter()
            .position(|&c| {
                seen += c;
                seen >= k
            })
            .map(|v| v as u16)
    }

    fn check(&self, spec: &PngImport, first: &Path) -> Result<(), CameraError> {
        let Some(median) = self.median() else {
            return Err(CameraError::Field {
                path: first.to_path_buf(),
                key: "depth".into(),
                value: "every sample 0".into(),
                expected: "some valid (non-zero) depth samples".into(),
            });
        };
        let metres = median as f64 * spec.unit_m;
        if !(PLAUSIBLE_M.0..=PLAUSIBLE_M.1).contains(&metres) {
            return Err(CameraError::Field {
                path: first.to_path_buf(),
                key: "unit".into(),
                value: format!("{} m per count", spec.unit_m),
                expected: format!(
                    "a unit that puts the scene where a depth camera sees ({} to {} m); with \
                     this unit the median sample {median} is {metres:.3} m",
                    PLAUSIBLE_M.0, PLAUSIBLE_M.1
                ),
            });
        }
        Ok(())
    }
}

/// Imports `frames` into a recording at `out` (see [`crate::recording`]); `replace` says
/// what an existing `out` may be. Returns the recording's path.
///
/// Two passes over the files, so a folder of any length takes the memory of one frame:
/// the first reads and checks every frame (sizes, bit depth, amplitude, the unit) and
/// writes nothing, the second reads them again and writes.
pub fn import_png(
    frames: &[PngFrame],
    spec: &PngImport,
    out: &Path,
    replace: Replace,
) -> Result<PathBuf, CameraError> {
    check_spec(frames, spec)?;
    let mut unit = UnitCheck::default();
    let mut size = None;
    for i in 0..frames.len() {
        let d = read_nth(frames, i, spec, size)?;
        size = Some((d.width(), d.height()));
        unit.add(&d);
    }
    unit.check(spec, &frames[0].depth)?;
    let (w, h) = size.unwrap_or_default();
    let meta = RecordingMeta::new(
        &spec.profile,
        w,
        h,
        spec.fps,
        spec.intrinsics,
        spec.kind,
        DepthEncoding::Unit16 {
            unit_m: spec.unit_m,
        },
    );
    meta.validate(&frames[0].depth)?;
    let mut writer = RecordingWriter::create(out, meta, replace)?;
    for i in 0..frames.len() {
        writer.write(&read_nth(frames, i, spec, size)?)?;
    }
    writer.finish()
}

#[cfg(test)]
mod tests;
