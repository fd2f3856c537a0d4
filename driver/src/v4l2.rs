//! Depth cameras that appear as plain V4L2 capture devices delivering `Z16` or `Y16`
//! frames (an Intel RealSense D4xx through uvcvideo exposes its depth stream this way).
//!
//! V4L2 carries no calibration and no depth unit, so both come from [`V4l2Options`]: the
//! unit defaults to 1 mm (RealSense's default depth unit), the intrinsics to a pinhole of
//! the given horizontal field of view unless exact ones are supplied. Frames are z
//! distances, read through memory-mapped buffers with a poll timeout.

use std::time::Duration;

use v4l::buffer::Type;
use v4l::io::mmap::Stream as MmapStream;
use v4l::io::traits::CaptureStream;
use v4l::video::Capture;
use v4l::{Device, FourCC};
use vts_camera::{
    DepthEncoding, DepthFrame, DepthKind, DepthSource, Intrinsics, SourceError, StreamInfo,
};

use crate::convert::{self, GapCounter, StreamClock, V4l2DepthFormat};
use crate::ModeRequest;

/// How to open a V4L2 depth device.
#[derive(Debug, Clone)]
pub struct V4l2Options {
    /// The device node, e.g. `/dev/video2`.
    pub path: String,
    /// The mode; the device's current format where a field is `None`.
    pub mode: ModeRequest,
    /// Metres per count (0.001 for millimetres).
    pub unit_m: f64,
    /// Exact intrinsics for the chosen mode, when known.
    pub intrinsics: Option<Intrinsics>,
    /// Horizontal field of view for nominal intrinsics when `intrinsics` is `None`, degrees
    /// (87° is a RealSense D435's depth stream).
    pub hfov_deg: f32,
    /// How long to wait for a frame ([`crate::DEFAULT_FRAME_TIMEOUT`] when zero).
    pub timeout: Duration,
}

impl V4l2Options {
    /// Defaults for `path`: its current mode, 1 mm, an 87° pinhole.
    pub fn new(path: &str) -> Self {
        Self {
            path: path.into(),
            mode: ModeRequest::default(),
            unit_m: 0.001,
            intrinsics: None,
            hfov_deg: 87.0,
            timeout: Duration::ZERO,
        }
    }
}

/// A streaming V4L2 depth device.
pub struct V4l2Source {
    // Field order is drop order: the stream unmaps its buffers before the device closes.
    stream: MmapStream<'static>,
    _device: Device,
    path: String,
    name: String,
    info: StreamInfo,
    stride: usize,
    unit_m: f64,
    timeout_ms: u64,
    clock: StreamClock,
    gaps: GapCounter,
    next_sequence: u64,
}

impl std::fmt::Debug for V4l2Source {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("V4l2Source")
            .field("path", &self.path)
            .field("info", &self.info)
            .finish_non_exhaustive()
    }
}

impl V4l2Source {
    /// Opens the device, sets a 16-bit depth format and starts streaming.
    pub fn open(options: &V4l2Options) -> Result<Self, SourceError> {
        let path = options.path.as_str();
        let name = format!("v4l2:{path}");
        let io = |e: std::io::Error| convert::io_source_error(&name, path, &e);
        let device = Device::with_path(path).map_err(io)?;
        let mut fmt = device.format().map_err(io)?;
        let mut chosen = None;
        for want in [V4l2DepthFormat::Z16, V4l2DepthFormat::Y16] {
            fmt.fourcc = FourCC::new(&want.fourcc());
            if let Some(w) = options.mode.width {
                fmt.width = w;
            }
            if let Some(h) = options.mode.height {
                fmt.height = h;
            }
            let got = device.set_format(&fmt).map_err(io)?;
            if V4l2DepthFormat::from_fourcc(&name, got.fourcc.repr).is_ok() {
                chosen = Some(got);
                break;
            }
            fmt = got;
        }
        let Some(fmt) = chosen else {
            // Say what the device does deliver.
            return Err(convert::unsupported_fourcc(&name, fmt.fourcc.repr));
        };
        for (asked, got, what) in [
            (options.mode.width, fmt.width, "width"),
            (options.mode.height, fmt.height, "height"),
        ] {
            if asked.is_some_and(|a| a != got) {
                return Err(SourceError::Backend {
                    source_name: name,
                    message: format!(
                        "{what} {} asked; the device offers {got}",
                        asked.unwrap_or(0)
                    ),
                });
            }
        }
        let mut fps = 30.0;
        if let Ok(mut params) = device.params() {
            if let Some(want) = options.mode.fps {
                params.interval = v4l::Fraction::new(1, want);
                params = device.set_params(&params).map_err(io)?;
            }
            let iv = params.interval;
            if iv.numerator > 0 && iv.denominator > 0 {
                fps = iv.denominator as f32 / iv.numerator as f32;
            }
        }
        let timeout = if options.timeout.is_zero() {
            crate::DEFAULT_FRAME_TIMEOUT
        } else {
            options.timeout
        };
        let mut stream = MmapStream::with_buffers(&device, Type::VideoCapture, 4).map_err(io)?;
        stream.set_timeout(timeout);
        let encoding = DepthEncoding::Unit16 {
            unit_m: options.unit_m,
        };
        encoding.validate().map_err(SourceError::Camera)?;
        let intrinsics = options
            .intrinsics
            .unwrap_or_else(|| Intrinsics::from_hfov(fmt.width, fmt.height, options.hfov_deg));
        Ok(Self {
            stream,
            _device: device,
            path: path.into(),
            info: StreamInfo {
                name: name.clone(),
                width: fmt.width,
                height: fmt.height,
                fps,
                intrinsics,
                kind: DepthKind::Z,
                encoding,
                live: true,
            },
            name,
            stride: (fmt.stride as usize).max(2 * fmt.width as usize),
            unit_m: options.unit_m,
            timeout_ms: timeout.as_millis() as u64,
            clock: StreamClock::default(),
            gaps: GapCounter::default(),
            next_sequence: 0,
        })
    }
}

impl DepthSource for V4l2Source {
    fn info(&self) -> &StreamInfo {
        &self.info
    }

    fn frames_lost(&self) -> u64 {
        self.gaps.missing()
    }

    fn next_frame(&mut self) -> Result<Option<DepthFrame>, SourceError> {
        let (buf, meta) = self.stream.next().map_err(|e| {
            match convert::io_source_error(&self.name, &self.path, &e) {
                SourceError::Timeout { .. } => SourceError::Timeout {
                    millis: self.timeout_ms,
                },
                other => other,
            }
        })?;
        let used = (meta.bytesused as usize).min(buf.len());
        self.gaps.note(u64::from(meta.sequence));
        #[allow(clippy::unnecessary_cast)] // time_t is 32 bits on some targets
        let t_us = (meta.timestamp.sec as i64 * 1_000_000 + meta.timestamp.usec as i64).max(0);
        let t = self.clock.seconds(t_us as u64);
        let seq = self.next_sequence;
        self.next_sequence += 1;
        convert::frame_from_u16_le(
            &self.name,
            &buf[..used],
            self.info.width,
            self.info.height,
            self.stride,
            self.unit_m,
            DepthKind::Z,
            seq,
            t,
        )
        .map(Some)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_device_node_is_a_clear_no_device_error() {
        let path = "/dev/video-vts-test-absent";
        match V4l2Source::open(&V4l2Options::new(path)) {
            Err(SourceError::NoDevice(m)) => assert!(m.contains(path), "{m}"),
            other => panic!("expected NoDevice, got {other:?}"),
        }
    }
}
