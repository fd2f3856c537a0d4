//! Recordings on disk: a TUM-RGB-D-style folder plus a sidecar.
//!
//! ```text
//! DIR/
//!   vts-recording.json   sidecar: profile, size, rate, intrinsics, radial/z, encoding
//!   depth.txt            TUM index: "# timestamp filename", then "0.033333 depth/0.033333.png"
//!   depth/<t>.png        one PNG per frame: 16-bit grey for `unit16`, 8-bit grey for `codes8`
//!   amplitude/<t>.png    optional (sidecar `amplitude: true`): 16-bit active brightness or
//!                        IR of the same frame, same file name as its depth frame
//! ```
//!
//! Timestamps are seconds from the start of the stream, written with 6 decimals. The
//! [`RecordingWriter`] writes into a hidden staging folder beside `DIR` and renames it to
//! `DIR` only in [`RecordingWriter::finish`], so a crash never leaves a folder that looks
//! complete; an existing `DIR` is replaced only then, and only when vts wrote it (see
//! [`crate::output`]). Other writers (ground truth, say) may
//! add their own files to [`RecordingWriter::staging_dir`] before it is finished.

use std::fs;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use image::ImageEncoder;
use serde::{Deserialize, Serialize};

use crate::output::{Replace, StagedDir};
use crate::{
    CameraError, DepthEncoding, DepthFrame, DepthKind, DepthSamples, DepthSource, Intrinsics,
    SourceError, StreamInfo,
};

/// The sidecar's file name.
pub const SIDECAR: &str = "vts-recording.json";
/// The TUM-style frame index's file name.
pub const INDEX: &str = "depth.txt";

/// What the sidecar records about the stream.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordingMeta {
    /// Format tag, always `vts-recording`.
    pub format: String,
    /// Format version, currently 1.
    pub version: u32,
    /// The sensor profile's name.
    pub profile: String,
    /// Frame width, pixels.
    pub width: u32,
    /// Frame height, pixels.
    pub height: u32,
    /// Nominal frame rate, frames per second.
    pub fps: f32,
    /// Intrinsics at this resolution.
    pub intrinsics: Intrinsics,
    /// Radial distance or z.
    pub kind: DepthKind,
    /// How the PNG samples map to metres.
    pub encoding: DepthEncoding,
    /// Number of frames in the index.
    pub frame_count: usize,
    /// Whether every frame has an amplitude (active brightness / IR) image in
    /// `amplitude/`, named as its depth frame; absent in older sidecars (false).
    #[serde(default)]
    pub amplitude: bool,
}

impl RecordingMeta {
    /// A sidecar for frames of `profile` as it stands (size, rate, intrinsics, encoding).
    pub fn for_profile(profile: &crate::SensorProfile) -> Self {
        let p = profile;
        Self::new(
            &p.name,
            p.width,
            p.height,
            p.fps,
            p.intrinsics,
            p.kind,
            p.encoding,
        )
    }

    /// A sidecar for the frames a source announces.
    pub fn for_stream(info: &StreamInfo) -> Self {
        Self::new(
            &info.name,
            info.width,
            info.height,
            info.fps,
            info.intrinsics,
            info.kind,
            info.encoding,
        )
    }

    /// The stream these frames form, read back (not live: a recording waits for its reader).
    pub fn stream_info(&self) -> StreamInfo {
        StreamInfo {
            name: self.profile.clone(),
            width: self.width,
            height: self.height,
            fps: self.fps,
            intrinsics: self.intrinsics,
            kind: self.kind,
            encoding: self.encoding,
            live: false,
        }
    }

    /// A sidecar for a stream of `width × height` frames (frame count filled in by the writer).
    pub fn new(
        profile: &str,
        width: u32,
        height: u32,
        fps: f32,
        intrinsics: Intrinsics,
        kind: DepthKind,
        encoding: DepthEncoding,
    ) -> Self {
        Self {
            format: "vts-recording".into(),
            version: 1,
            profile: profile.into(),
            width,
            height,
            fps,
            intrinsics,
            kind,
            encoding,
            frame_count: 0,
            amplitude: false,
        }
    }
}

/// Largest frame side a recording may declare, pixels (real depth cameras are at most about
/// 1 k; this leaves room and keeps a frame's buffer under 128 MiB).
pub const MAX_SIDE: u32 = 8192;
/// Largest frame rate a recording may declare, frames per second.
pub const MAX_FPS: f32 = 1000.0;

impl RecordingMeta {
    /// Checks every value of the sidecar at `path` (which names it in errors): a size of
    /// 1 to [`MAX_SIDE`] pixels a side, a rate above 0 and at most [`MAX_FPS`], positive
    /// focal lengths, a principal point within half an image of the image, finite
    /// distortion, a valid encoding.
    pub fn validate(&self, path: &Path) -> Result<(), CameraError> {
        let field = |key: &str, value: String, expected: String| CameraError::Field {
            path: path.to_path_buf(),
            key: key.into(),
            value,
            expected,
        };
        for (key, v) in [("width", self.width), ("height", self.height)] {
            if !(1..=MAX_SIDE).contains(&v) {
                return Err(field(key, v.to_string(), format!("1 to {MAX_SIDE} pixels")));
            }
        }
        if !(self.fps.is_finite() && self.fps > 0.0 && self.fps <= MAX_FPS) {
            return Err(field(
                "fps",
                self.fps.to_string(),
                format!("more than 0 and at most {MAX_FPS}"),
            ));
        }
        let i = &self.intrinsics;
        for (key, v) in [("intrinsics.fx", i.fx), ("intrinsics.fy", i.fy)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(field(
                    key,
                    v.to_string(),
                    "a focal length > 0 pixels".into(),
                ));
            }
        }
        for (key, v, side) in [
            ("intrinsics.cx", i.cx, self.width),
            ("intrinsics.cy", i.cy, self.height),
        ] {
            let (lo, hi) = (-0.5 * side as f32, 1.5 * side as f32);
            if !(v.is_finite() && v >= lo && v <= hi) {
                return Err(field(
                    key,
                    v.to_string(),
                    format!("a principal point in or near the image ({lo} to {hi} pixels)"),
                ));
            }
        }
        let d = &i.distortion;
        if ![d.k1, d.k2, d.p1, d.p2, d.k3].iter().all(|c| c.is_finite()) {
            return Err(field(
                "intrinsics.distortion",
                format!("{d:?}"),
                "finite coefficients".into(),
            ));
        }
        self.encoding
            .validate()
            .map_err(|e| field("encoding", format!("{:?}", self.encoding), e.to_string()))
    }
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> CameraError + '_ {
    move |source| CameraError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The file name of a frame taken at `timestamp_s`.
pub fn frame_file_name(timestamp_s: f64) -> String {
    format!("{timestamp_s:.6}.png")
}

/// Writes an 8-bit or 16-bit grey PNG whole (see [`crate::output::write_whole`]).
pub fn write_png_gray(
    path: &Path,
    width: u32,
    height: u32,
    samples: &DepthSamples,
) -> Result<(), CameraError> {
    crate::output::write_whole_with(path, |w| encode_png_gray(w, width, height, samples))
}

/// Encodes a grey PNG into `w`. A writer that fails (a full disk) gives its own I/O error,
/// not a PNG error.
pub fn encode_png_gray(
    w: &mut impl std::io::Write,
    width: u32,
    height: u32,
    samples: &DepthSamples,
) -> std::io::Result<()> {
    let mut w = KeepError {
        inner: w,
        error: None,
    };
    let encoder = image::codecs::png::PngEncoder::new(&mut w);
    let result = match samples {
        DepthSamples::Codes8(v) => {
            encoder.write_image(v, width, height, image::ExtendedColorType::L8)
        }
        DepthSamples::Unit16(v) => {
            let bytes: Vec<u8> = v.iter().flat_map(|s| s.to_ne_bytes()).collect();
            encoder.write_image(&bytes, width, height, image::ExtendedColorType::L16)
        }
    };
    // The encoder turns the writer's error into a string: report the writer's own.
    match (result, w.error) {
        (Ok(()), _) => Ok(()),
        (Err(_), Some(e)) => Err(e),
        (Err(e), None) => Err(std::io::Error::other(format!("encoding PNG: {e}"))),
    }
}

/// A writer that keeps the first error of the writer it wraps.
struct KeepError<'a, W> {
    inner: &'a mut W,
    error: Option<std::io::Error>,
}

impl<W: std::io::Write> std::io::Write for KeepError<'_, W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.inner.write(buf).inspect_err(|e| {
            self.error
                .get_or_insert_with(|| std::io::Error::new(e.kind(), e.to_string()));
        })
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush().inspect_err(|e| {
            self.error
                .get_or_insert_with(|| std::io::Error::new(e.kind(), e.to_string()));
        })
    }
}

/// Reads a grey PNG (8-bit or 16-bit) and checks its size against `expected` when given.
pub fn read_png_gray(
    path: &Path,
    expected: Option<(u32, u32)>,
) -> Result<(u32, u32, DepthSamples), CameraError> {
    let file = fs::File::open(path).map_err(io_err(path))?;
    // A read that fails (a disk error) is not a broken PNG.
    let png_err = |e: image::ImageError| match e {
        image::ImageError::IoError(source)
            if source.kind() != std::io::ErrorKind::UnexpectedEof =>
        {
            CameraError::Io {
                path: path.to_path_buf(),
                source,
            }
        }
        e => CameraError::Png {
            path: path.to_path_buf(),
            message: e.to_string(),
        },
    };
    let decoder = image::codecs::png::PngDecoder::new(BufReader::new(file)).map_err(png_err)?;
    // The size is checked before anything is allocated: a header may claim any size.
    let (w, h) = image::ImageDecoder::dimensions(&decoder);
    if let Some((ew, eh)) = expected {
        if (w, h) != (ew, eh) {
            return Err(CameraError::FrameSize {
                context: path.display().to_string(),
                found_width: w,
                found_height: h,
                expected_width: ew,
                expected_height: eh,
            });
        }
    }
    if w > MAX_SIDE || h > MAX_SIDE {
        return Err(CameraError::Field {
            path: path.to_path_buf(),
            key: "PNG size".into(),
            value: format!("{w}x{h}"),
            expected: format!("at most {MAX_SIDE} pixels a side"),
        });
    }
    let img = image::DynamicImage::from_decoder(decoder).map_err(png_err)?;
    let samples = match img {
        image::DynamicImage::ImageLuma8(b) => DepthSamples::Codes8(b.into_raw()),
        image::DynamicImage::ImageLuma16(b) => DepthSamples::Unit16(b.into_raw()),
        other => {
            return Err(CameraError::PixelFormat {
                path: path.to_path_buf(),
                found: format!("{:?}", other.color()),
                expected: "L8 or L16 grey",
            })
        }
    };
    Ok((w, h, samples))
}

/// Writes a recording atomically (see the module docs).
#[derive(Debug)]
pub struct RecordingWriter {
    out: StagedDir,
    meta: RecordingMeta,
    index: Vec<(f64, String)>,
    /// Frames written with an amplitude image.
    with_amplitude: usize,
}

/// The folder of the amplitude images, beside `depth/`.
pub const AMPLITUDE_DIR: &str = "amplitude";

impl RecordingWriter {
    /// Starts a recording that will appear at `dir` when finished; `replace` says what an
    /// existing `dir` may be (see [`crate::output`]).
    pub fn create(dir: &Path, meta: RecordingMeta, replace: Replace) -> Result<Self, CameraError> {
        meta.encoding.validate()?;
        let out = StagedDir::create(dir, replace)?;
        let depth = out.path().join("depth");
        fs::create_dir_all(&depth).map_err(io_err(&depth))?;
        Ok(Self {
            out,
            meta,
            index: Vec::new(),
            with_amplitude: 0,
        })
    }

    /// The folder being written; extra files put here land with the recording.
    pub fn staging_dir(&self) -> &Path {
        self.out.path()
    }

    /// Appends a frame; it must match the sidecar's size and encoding. Its amplitude image,
    /// when it has one, is written too: either every frame of a recording has one or none.
    pub fn write(&mut self, frame: &DepthFrame) -> Result<(), CameraError> {
        let m = &self.meta;
        if (frame.width(), frame.height()) != (m.width, m.height) {
            return Err(CameraError::FrameSize {
                context: format!(
                    "RecordingWriter {} frame {}",
                    self.out.target().display(),
                    frame.sequence
                ),
                found_width: frame.width(),
                found_height: frame.height(),
                expected_width: m.width,
                expected_height: m.height,
            });
        }
        if frame.encoding() != m.encoding || frame.kind() != m.kind {
            return Err(CameraError::Samples {
                context: format!(
                    "RecordingWriter {} frame {}",
                    self.out.target().display(),
                    frame.sequence
                ),
                message: format!(
                    "frame is {:?} {:?}; the recording is {:?} {:?}",
                    frame.encoding(),
                    frame.kind(),
                    m.encoding,
                    m.kind
                ),
            });
        }
        let name = frame_file_name(frame.timestamp_s);
        if !self.index.is_empty() && frame.amplitude().is_some() != (self.with_amplitude > 0) {
            return Err(CameraError::Samples {
                context: format!(
                    "RecordingWriter {} frame {}",
                    self.out.target().display(),
                    frame.sequence
                ),
                message: "some frames carry an amplitude image and some do not; expected \
                          all or none"
                    .into(),
            });
        }
        if let Some(a) = frame.amplitude() {
            let dir = self.out.path().join(AMPLITUDE_DIR);
            fs::create_dir_all(&dir).map_err(io_err(&dir))?;
            let samples = DepthSamples::Unit16(a.to_vec());
            write_png_gray(&dir.join(&name), m.width, m.height, &samples)?;
            self.with_amplitude += 1;
        }
        let rel = format!("depth/{name}");
        write_png_gray(
            &self.out.path().join(&rel),
            m.width,
            m.height,
            frame.samples(),
        )?;
        self.index.push((frame.timestamp_s, rel));
        Ok(())
    }

    /// Writes the index and the sidecar, then moves the folder into place (replacing an
    /// existing recording at that path). Returns the final path.
    pub fn finish(mut self) -> Result<PathBuf, CameraError> {
        let staging = self.out.path();
        let index_path = staging.join(INDEX);
        let mut text = String::from("# depth maps\n# written by vts\n# timestamp filename\n");
        for (t, rel) in &self.index {
            text.push_str(&format!("{t:.6} {rel}\n"));
        }
        fs::write(&index_path, text).map_err(io_err(&index_path))?;
        self.meta.frame_count = self.index.len();
        self.meta.amplitude = self.with_amplitude > 0;
        let sidecar = staging.join(SIDECAR);
        let json = serde_json::to_string_pretty(&self.meta).map_err(|e| CameraError::Parse {
            path: sidecar.clone(),
            line: 0,
            message: e.to_string(),
        })?;
        fs::write(&sidecar, json).map_err(io_err(&sidecar))?;
        self.out.commit()
    }
}

/// Reads a TUM index: `timestamp filename` lines, timestamps finite and increasing, file
/// names relative paths inside `dir`.
fn read_index(dir: &Path, index_path: &Path) -> Result<Vec<(f64, PathBuf)>, CameraError> {
    let file = fs::File::open(index_path).map_err(io_err(index_path))?;
    let mut index: Vec<(f64, PathBuf)> = Vec::new();
    for (n, line) in BufReader::new(file).lines().enumerate() {
        let line = line.map_err(io_err(index_path))?;
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let parse_err = |message: String| CameraError::Parse {
            path: index_path.to_path_buf(),
            line: n + 1,
            message,
        };
        let mut parts = line.split_whitespace();
        let (Some(t), Some(rel), None) = (parts.next(), parts.next(), parts.next()) else {
            return Err(parse_err(format!(
                "`{line}`; expected `timestamp filename`"
            )));
        };
        let t: f64 = t
            .parse()
            .ok()
            .filter(|t: &f64| t.is_finite())
            .ok_or_else(|| {
                parse_err(format!(
                    "timestamp `{t}`; expected seconds as a finite number"
                ))
            })?;
        if let Some(&(prev, _)) = index.last() {
            if t <= prev {
                return Err(parse_err(format!(
                    "timestamp {t} after {prev}; expected timestamps that increase"
                )));
            }
        }
        let rel_path = Path::new(rel);
        let inside = rel_path
            .components()
            .all(|c| matches!(c, std::path::Component::Normal(_)));
        if !inside {
            return Err(parse_err(format!(
                "file `{rel}`; expected a relative path inside the recording folder (no `..`, \
                 no leading `/`)"
            )));
        }
        index.push((t, dir.join(rel_path)));
    }
    Ok(index)
}

/// A recording opened for reading.
#[derive(Debug, Clone)]
pub struct Recording {
    dir: PathBuf,
    meta: RecordingMeta,
    index: Vec<(f64, PathBuf)>,
}

impl Recording {
    /// Opens `dir`: reads and checks the sidecar and the index (the frames are read lazily).
    pub fn open(dir: &Path) -> Result<Self, CameraError> {
        let sidecar = dir.join(SIDECAR);
        if !sidecar.is_file() {
            return Err(CameraError::MissingSidecar { path: sidecar });
        }
        let text = fs::read_to_string(&sidecar).map_err(io_err(&sidecar))?;
        let meta: RecordingMeta = serde_json::from_str(&text).map_err(|e| CameraError::Parse {
            path: sidecar.clone(),
            line: e.line(),
            message: e.to_string(),
        })?;
        if meta.format != "vts-recording" || meta.version != 1 {
            return Err(CameraError::Parse {
                path: sidecar,
                line: 0,
                message: format!(
                    "format `{}` version {}; expected `vts-recording` version 1",
                    meta.format, meta.version
                ),
            });
        }
        meta.validate(&sidecar)?;
        let index_path = dir.join(INDEX);
        let index = read_index(dir, &index_path)?;
        if index.len() != meta.frame_count {
            return Err(CameraError::Field {
                path: sidecar,
                key: "frame_count".into(),
                value: meta.frame_count.to_string(),
                expected: format!("the number of frames in {INDEX} ({})", index.len()),
            });
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            meta,
            index,
        })
    }

    /// The sidecar.
    pub fn meta(&self) -> &RecordingMeta {
        &self.meta
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Number of frames in the index.
    pub fn len(&self) -> usize {
        self.index.len()
    }

    /// True when the index lists no frame.
    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }

    /// Reads frame `i` (0-based) and checks its size and pixel format against the sidecar.
    pub fn frame(&self, i: usize) -> Result<DepthFrame, CameraError> {
        let (t, path) = self.index.get(i).ok_or_else(|| CameraError::Invalid {
            what: "frame index",
            message: format!(
                "{i} in {}; expected < {}",
                self.dir.display(),
                self.index.len()
            ),
        })?;
        let m = &self.meta;
        let (w, h, samples) = read_png_gray(path, Some((m.width, m.height)))?;
        let expected = match m.encoding {
            DepthEncoding::Codes8 { .. } => "L8 (8-bit grey codes)",
            DepthEncoding::Unit16 { .. } => "L16 (16-bit grey)",
        };
        let ok = matches!(
            (&m.encoding, &samples),
            (DepthEncoding::Codes8 { .. }, DepthSamples::Codes8(_))
                | (DepthEncoding::Unit16 { .. }, DepthSamples::Unit16(_))
        );
        if !ok {
            return Err(CameraError::PixelFormat {
                path: path.clone(),
                found: match samples {
                    DepthSamples::Codes8(_) => "L8".into(),
                    DepthSamples::Unit16(_) => "L16".into(),
                },
                expected,
            });
        }
        let mut frame = DepthFrame::from_samples(w, h, m.encoding, m.kind, samples)?;
        frame.sequence = i as u64;
        frame.timestamp_s = *t;
        if m.amplitude {
            frame.set_amplitude(Some(self.amplitude(path)?))?;
        }
        Ok(frame)
    }

    /// The amplitude image beside the depth frame at `depth_path` (16-bit, the sidecar's
    /// size).
    fn amplitude(&self, depth_path: &Path) -> Result<Vec<u16>, CameraError> {
        let m = &self.meta;
        let name = depth_path.file_name().unwrap_or_default();
        let path = self.dir.join(AMPLITUDE_DIR).join(name);
        match read_png_gray(&path, Some((m.width, m.height)))? {
            (_, _, DepthSamples::Unit16(v)) => Ok(v),
            (_, _, DepthSamples::Codes8(_)) => Err(CameraError::PixelFormat {
                path,
                found: "L8".into(),
                expected: "L16 (16-bit amplitude)",
            }),
        }
    }

    /// A [`DepthSource`] that replays the frames in order.
    pub fn source(self) -> RecordingSource {
        RecordingSource {
            info: self.meta.stream_info(),
            rec: self,
            next: 0,
        }
    }
}

/// Replays a [`Recording`] as a [`DepthSource`], as fast as it is read.
#[derive(Debug)]
pub struct RecordingSource {
    rec: Recording,
    info: StreamInfo,
    next: usize,
}

impl DepthSource for RecordingSource {
    fn info(&self) -> &StreamInfo {
        &self.info
    }

    fn next_frame(&mut self) -> Result<Option<DepthFrame>, SourceError> {
        if self.next >= self.rec.len() {
            return Ok(None);
        }
        let f = self.rec.frame(self.next)?;
        self.next += 1;
        Ok(Some(f))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A disk with no space left.
    struct Full;

    impl std::io::Write for Full {
        fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
            Err(std::io::Error::from(std::io::ErrorKind::StorageFull))
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_full_disk_is_reported_as_a_full_disk_not_as_a_bad_png() {
        let samples = DepthSamples::Unit16(vec![7; 64 * 48]);
        let e = encode_png_gray(&mut Full, 64, 48, &samples).expect_err("full");
        assert_eq!(e.kind(), std::io::ErrorKind::StorageFull, "{e}");
        let dir = tempfile::tempdir().expect("tmp");
        let path = dir.path().join("x.png");
        std::fs::write(&path, b"\x89PNG\r\n\x1a\n").expect("write");
        let e = read_png_gray(&path, None).expect_err("truncated");
        assert!(
            matches!(e, CameraError::Png { .. }),
            "a cut PNG is a PNG error: {e}"
        );
    }
    use crate::{DepthWindow, SensorProfile};

    fn meta_for(p: &SensorProfile) -> RecordingMeta {
        RecordingMeta::for_profile(p)
    }

    fn frame_for(p: &SensorProfile, seq: u64) -> DepthFrame {
        let mut f = DepthFrame::new_invalid(p.width, p.height, p.encoding, p.kind).expect("frame");
        let n = (p.width * p.height) as usize;
        match f.samples_mut() {
            DepthSamples::Codes8(v) => v
                .iter_mut()
                .enumerate()
                .for_each(|(i, s)| *s = ((i as u64 * 7 + seq) % 256) as u8),
            DepthSamples::Unit16(v) => v
                .iter_mut()
                .enumerate()
                .for_each(|(i, s)| *s = ((i as u64 * 977 + seq * 13) % 65536) as u16),
        }
        assert!(f.valid_count() <= n);
        f.sequence = seq;
        f.timestamp_s = seq as f64 / p.fps as f64;
        f
    }

    #[test]
    fn recordings_round_trip_for_both_encodings() {
        let tmp = tempfile::tempdir().expect("tmp");
        for p in [SensorProfile::zcam(), SensorProfile::kinect_v2()] {
            let dir = tmp.path().join(&p.name);
            let mut w = RecordingWriter::create(&dir, meta_for(&p), Replace::Ours).expect("create");
            let frames: Vec<_> = (0..3).map(|s| frame_for(&p, s)).collect();
            for f in &frames {
                w.write(f).expect("write");
            }
            assert!(!dir.exists(), "the folder appears only when finished");
            w.finish().expect("finish");
            let rec = Recording::open(&dir).expect("open");
            assert_eq!(rec.len(), 3);
            assert_eq!(rec.meta().frame_count, 3);
            let mut src = rec.source();
            for f in &frames {
                let mut g = src.next_frame().expect("read").expect("frame");
                // The index keeps microseconds, as TUM's does.
                assert!((g.timestamp_s - f.timestamp_s).abs() < 1e-6);
                g.timestamp_s = f.timestamp_s;
                assert!(&g == f, "frame {} differs after the round trip", f.sequence);
            }
            assert!(src.next_frame().expect("end").is_none());
        }
    }

    #[test]
    fn amplitude_images_round_trip_and_must_be_on_every_frame() {
        let tmp = tempfile::tempdir().expect("tmp");
        let p = SensorProfile::kinect_v2();
        let n = (p.width * p.height) as usize;
        let dir = tmp.path().join("rec");
        let mut w = RecordingWriter::create(&dir, meta_for(&p), Replace::Ours).expect("create");
        let frames: Vec<_> = (0..2)
            .map(|s| {
                let mut f = frame_for(&p, s);
                let amp = (0..n)
                    .map(|i| ((i as u64 * 31 + s) % 4096) as u16)
                    .collect();
                f.set_amplitude(Some(amp)).expect("amplitude");
                f
            })
            .collect();
        for f in &frames {
            w.write(f).expect("write");
        }
        // A frame without one among frames with one is refused, not written half.
        assert!(w.write(&frame_for(&p, 2)).is_err());
        w.finish().expect("finish");
        let rec = Recording::open(&dir).expect("open");
        assert!(rec.meta().amplitude);
        for (i, f) in frames.iter().enumerate() {
            let g = rec.frame(i).expect("frame");
            assert_eq!(g.amplitude(), f.amplitude(), "frame {i}'s amplitude");
        }
        // A missing amplitude file is an error naming it, not a frame without amplitude.
        let first = dir
            .join(AMPLITUDE_DIR)
            .join(frame_file_name(frames[0].timestamp_s));
        fs::remove_file(&first).expect("rm");
        let e = match rec.frame(0) {
            Ok(_) => panic!("frame 0 read without its amplitude file"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains(AMPLITUDE_DIR), "{e}");
    }

    #[test]
    fn an_abandoned_writer_leaves_nothing() {
        let tmp = tempfile::tempdir().expect("tmp");
        let p = SensorProfile::zcam();
        let dir = tmp.path().join("rec");
        {
            let mut w = RecordingWriter::create(&dir, meta_for(&p), Replace::Ours).expect("create");
            w.write(&frame_for(&p, 0)).expect("write");
        }
        assert_eq!(fs::read_dir(tmp.path()).expect("ls").count(), 0);
    }

    #[test]
    fn finishing_replaces_an_old_recording() {
        let tmp = tempfile::tempdir().expect("tmp");
        let p = SensorProfile::zcam();
        let dir = tmp.path().join("rec");
        for n in [3u64, 1] {
            let mut w = RecordingWriter::create(&dir, meta_for(&p), Replace::Ours).expect("create");
            for s in 0..n {
                w.write(&frame_for(&p, s)).expect("write");
            }
            w.finish().expect("finish");
        }
        assert_eq!(Recording::open(&dir).expect("open").len(), 1);
        assert_eq!(fs::read_dir(tmp.path()).expect("ls").count(), 1);
    }

    fn one_frame_recording(tmp: &Path) -> (PathBuf, PathBuf) {
        let p = SensorProfile::zcam();
        let dir = tmp.join("rec");
        let mut w = RecordingWriter::create(&dir, meta_for(&p), Replace::Ours).expect("create");
        w.write(&frame_for(&p, 0)).expect("write");
        w.finish().expect("finish");
        let png = dir.join("depth").join(frame_file_name(0.0));
        (dir, png)
    }

    #[test]
    fn a_truncated_png_names_the_file() {
        let tmp = tempfile::tempdir().expect("tmp");
        let (dir, png) = one_frame_recording(tmp.path());
        let bytes = fs::read(&png).expect("read");
        fs::write(&png, &bytes[..bytes.len() / 2]).expect("truncate");
        let err = Recording::open(&dir)
            .expect("open")
            .frame(0)
            .expect_err("corrupt");
        assert!(matches!(err, CameraError::Png { .. }), "{err:?}");
        assert!(err.to_string().contains("0.000000.png"), "{err}");
        fs::write(&png, b"not a png at all").expect("garbage");
        let err = Recording::open(&dir)
            .expect("open")
            .frame(0)
            .expect_err("corrupt");
        assert!(err.to_string().contains("0.000000.png"), "{err}");
    }

    #[test]
    fn a_frame_of_the_wrong_size_names_the_file_and_both_sizes() {
        let tmp = tempfile::tempdir().expect("tmp");
        let (dir, png) = one_frame_recording(tmp.path());
        write_png_gray(&png, 10, 5, &DepthSamples::Codes8(vec![1; 50])).expect("write");
        let err = Recording::open(&dir)
            .expect("open")
            .frame(0)
            .expect_err("size");
        let msg = err.to_string();
        assert!(matches!(err, CameraError::FrameSize { .. }));
        assert!(
            msg.contains("0.000000.png") && msg.contains("10x5") && msg.contains("320x240"),
            "{msg}"
        );
    }

    #[test]
    fn a_frame_of_the_wrong_bit_depth_is_an_error() {
        let tmp = tempfile::tempdir().expect("tmp");
        let (dir, png) = one_frame_recording(tmp.path());
        write_png_gray(&png, 320, 240, &DepthSamples::Unit16(vec![1; 320 * 240])).expect("write");
        let err = Recording::open(&dir)
            .expect("open")
            .frame(0)
            .expect_err("format");
        assert!(matches!(err, CameraError::PixelFormat { .. }), "{err:?}");
    }

    #[test]
    fn a_missing_sidecar_or_bad_index_is_an_error() {
        let tmp = tempfile::tempdir().expect("tmp");
        let (dir, _) = one_frame_recording(tmp.path());
        fs::write(dir.join(INDEX), "# x\n0.1 depth/a.png extra\n").expect("index");
        let err = Recording::open(&dir).expect_err("index");
        assert!(err.to_string().contains("depth.txt:2"), "{err}");
        fs::remove_file(dir.join(SIDECAR)).expect("rm");
        let err = Recording::open(&dir).expect_err("sidecar");
        assert!(matches!(err, CameraError::MissingSidecar { .. }));
        assert!(err.to_string().contains(SIDECAR), "{err}");
        let _ = DepthWindow::new(0.7, 3.0);
    }
}
