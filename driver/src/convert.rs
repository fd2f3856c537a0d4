//! What every camera backend needs and no camera is needed to test: a driver's buffer turned
//! into a [`DepthFrame`], a depth scale into a unit, calibration into [`Intrinsics`], device
//! clocks into stream time, and the SDK's error kinds into [`SourceError`]s.
//!
//! All of it is compiled without the hardware features, so the unit tests run everywhere.

use vts_camera::{
    CameraError, DepthEncoding, DepthFrame, DepthKind, DepthSamples, Distortion, Intrinsics,
    SourceError,
};

/// Copies a 16-bit little-endian depth image (`stride_bytes` per row, at least `2 × width`)
/// into a frame of `unit_m` metres per count. Raw 0 stays "no measurement".
///
/// Errors when the buffer is shorter than `stride × (height − 1) + 2 × width` bytes or the
/// stride is narrower than a row: the message gives both sizes.
#[allow(clippy::too_many_arguments)]
pub fn frame_from_u16_le(
    source_name: &str,
    bytes: &[u8],
    width: u32,
    height: u32,
    stride_bytes: usize,
    unit_m: f64,
    kind: DepthKind,
    sequence: u64,
    timestamp_s: f64,
) -> Result<DepthFrame, SourceError> {
    let row = 2 * width as usize;
    let bad = |message: String| SourceError::Backend {
        source_name: source_name.into(),
        message,
    };
    if width == 0 || height == 0 {
        return Err(bad(format!(
            "frame of {width}x{height}; expected a non-empty image"
        )));
    }
    if stride_bytes < row {
        return Err(bad(format!(
            "row stride {stride_bytes} bytes for {width} 16-bit pixels; expected at least {row}"
        )));
    }
    let need = stride_bytes * (height as usize - 1) + row;
    if bytes.len() < need {
        return Err(bad(format!(
            "frame buffer of {} bytes for {width}x{height} 16-bit pixels (stride {stride_bytes}); \
             expected at least {need}",
            bytes.len()
        )));
    }
    let mut samples = Vec::with_capacity(width as usize * height as usize);
    for r in bytes.chunks(stride_bytes).take(height as usize) {
        samples.extend(
            r[..row]
                .chunks_exact(2)
                .map(|b| u16::from_le_bytes([b[0], b[1]])),
        );
    }
    let encoding = DepthEncoding::Unit16 { unit_m };
    let mut frame =
        DepthFrame::from_samples(width, height, encoding, kind, DepthSamples::Unit16(samples))
            .map_err(SourceError::Camera)?;
    frame.sequence = sequence;
    frame.timestamp_s = timestamp_s;
    Ok(frame)
}

/// The unit of a depth stream whose counts are `scale_mm` millimetres each (the Orbbec SDK's
/// `value_scale`: 1.0 for mm, 0.125 for ⅛ mm). Errors on a scale that is not finite and
/// positive.
pub fn unit_from_scale_mm(source_name: &str, scale_mm: f32) -> Result<DepthEncoding, SourceError> {
    if !(scale_mm.is_finite() && scale_mm > 0.0) {
        return Err(SourceError::Backend {
            source_name: source_name.into(),
            message: format!("depth value scale {scale_mm} mm per count; expected > 0"),
        });
    }
    let encoding = DepthEncoding::Unit16 {
        unit_m: f64::from(scale_mm) / 1000.0,
    };
    encoding.validate().map_err(SourceError::Camera)?;
    Ok(encoding)
}

/// A lens model as a camera SDK reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LensModel {
    /// No distortion.
    None,
    /// Brown–Conrady (OpenCV's `k1, k2, p1, p2, k3`), or its "modified" forward form.
    BrownConrady,
    /// Brown–Conrady with the rational terms `k4..k6` (OpenCV's 8-coefficient model).
    BrownConradyK6,
    /// A model vts does not implement (Kannala–Brandt, inverse Brown–Conrady, …).
    Other(u32),
}

/// A camera's calibration, as an SDK reports it: at the calibration's own resolution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// Focal lengths and principal point, pixels at `width × height`.
    pub fx: f32,
    /// See `fx`.
    pub fy: f32,
    /// See `fx`.
    pub cx: f32,
    /// See `fx`.
    pub cy: f32,
    /// The resolution the numbers are for (0 when the SDK leaves it out).
    pub width: u32,
    /// See `width`.
    pub height: u32,
    /// `k1..k6`.
    pub k: [f32; 6],
    /// `p1, p2`.
    pub p: [f32; 2],
    /// Which model `k` and `p` belong to.
    pub model: LensModel,
}

/// [`Intrinsics`] for a `width × height` stream from a calibration, scaled when the
/// calibration is for another resolution of the same sensor. The second value is a warning
/// when the lens model had to be approximated (rational terms dropped) or ignored.
///
/// Errors when the calibration is empty (zero or non-finite focal length): the tracker
/// cannot place a hand in 3D without it.
pub fn intrinsics_from_calibration(
    source_name: &str,
    c: &Calibration,
    width: u32,
    height: u32,
) -> Result<(Intrinsics, Option<String>), SourceError> {
    let finite = [c.fx, c.fy, c.cx, c.cy].iter().all(|v| v.is_finite());
    if !(finite && c.fx > 0.0 && c.fy > 0.0) {
        return Err(SourceError::Backend {
            source_name: source_name.into(),
            message: format!(
                "the camera reports no calibration for {width}x{height} (fx {}, fy {}); \
                 expected positive focal lengths",
                c.fx, c.fy
            ),
        });
    }
    let (sx, sy) = if c.width > 0 && c.height > 0 {
        (
            width as f32 / c.width as f32,
            height as f32 / c.height as f32,
        )
    } else {
        (1.0, 1.0)
    };
    // Pixel centres sit at integer coordinates, so scaling maps (c + ½)·s − ½.
    let k = Intrinsics {
        fx: c.fx * sx,
        fy: c.fy * sy,
        cx: (c.cx + 0.5) * sx - 0.5,
        cy: (c.cy + 0.5) * sy - 0.5,
        distortion: Distortion::default(),
    };
    let brown = Distortion {
        k1: c.k[0],
        k2: c.k[1],
        p1: c.p[0],
        p2: c.p[1],
        k3: c.k[2],
    };
    let (distortion, warning) = match c.model {
        LensModel::None => (Distortion::default(), None),
        LensModel::BrownConrady => (brown, None),
        LensModel::BrownConradyK6 if c.k[3..].iter().all(|&v| v == 0.0) => (brown, None),
        LensModel::BrownConradyK6 => (
            brown,
            Some(format!(
                "{source_name}: lens model has rational terms k4..k6 = {:?}; vts uses k1..k3, \
                 p1, p2 only, so 3D positions near the image corners are approximate",
                &c.k[3..]
            )),
        ),
        LensModel::Other(code) => (
            Distortion::default(),
            Some(format!(
                "{source_name}: lens model {code} is not Brown–Conrady; distortion ignored"
            )),
        ),
    };
    Ok((Intrinsics { distortion, ..k }, warning))
}

/// Turns a device clock (microseconds, any origin) into seconds from the stream's first
/// frame. A clock that steps backwards (a device reset) restarts the origin there, so
/// stream time never runs backwards by more than the step.
#[derive(Debug, Clone, Copy, Default)]
pub struct StreamClock {
    origin_us: Option<u64>,
    offset_s: f64,
    last_s: f64,
}

impl StreamClock {
    /// Seconds since the first frame for a frame stamped `device_us`.
    pub fn seconds(&mut self, device_us: u64) -> f64 {
        let origin = *self.origin_us.get_or_insert(device_us);
        if device_us < origin {
            self.origin_us = Some(device_us);
            self.offset_s = self.last_s;
            return self.last_s;
        }
        self.last_s = self.offset_s + (device_us - origin) as f64 * 1e-6;
        self.last_s
    }
}

/// Counts frames a device numbered but never delivered.
#[derive(Debug, Clone, Copy, Default)]
pub struct GapCounter {
    last: Option<u64>,
    missing: u64,
}

impl GapCounter {
    /// Notes a frame with the device's index `index`; returns how many were skipped before it.
    pub fn note(&mut self, index: u64) -> u64 {
        let skipped = match self.last {
            Some(l) if index > l + 1 => index - l - 1,
            _ => 0,
        };
        self.last = Some(index);
        self.missing += skipped;
        skipped
    }

    /// Frames missing so far.
    pub fn missing(&self) -> u64 {
        self.missing
    }
}

/// The Orbbec SDK's exception types (`OBExceptionType`), numbered as in its header.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SdkErrorKind {
    /// 0: unknown.
    Unknown,
    /// 1: a C++ standard exception.
    StdException,
    /// 2: the camera was disconnected.
    CameraDisconnected,
    /// 3: the platform layer (USB, network) failed.
    Platform,
    /// 4: an invalid argument.
    InvalidValue,
    /// 5: calls made in the wrong order.
    WrongApiCallSequence,
    /// 6: not implemented.
    NotImplemented,
    /// 7: input / output.
    Io,
    /// 8: memory.
    Memory,
    /// 9: not supported by this device.
    UnsupportedOperation,
    /// 10: access denied (permissions, another process).
    AccessDenied,
    /// 11: the device is unavailable.
    DeviceUnavailable,
    /// 12: invalid data.
    InvalidData,
    /// 13: not found.
    NotFound,
    /// 14: busy.
    ResourceBusy,
    /// 15: licence check failed.
    LicenseVerifyFailed,
    /// A code this table does not know.
    Other(u32),
}

impl SdkErrorKind {
    /// The kind for the SDK's numeric code.
    pub fn from_code(code: u32) -> Self {
        use SdkErrorKind::*;
        match code {
            0 => Unknown,
            1 => StdException,
            2 => CameraDisconnected,
            3 => Platform,
            4 => InvalidValue,
            5 => WrongApiCallSequence,
            6 => NotImplemented,
            7 => Io,
            8 => Memory,
            9 => UnsupportedOperation,
            10 => AccessDenied,
            11 => DeviceUnavailable,
            12 => InvalidData,
            13 => NotFound,
            14 => ResourceBusy,
            15 => LicenseVerifyFailed,
            c => Other(c),
        }
    }
}

/// An error as the SDK reports it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SdkError {
    /// Its kind.
    pub kind: SdkErrorKind,
    /// The SDK function that failed.
    pub function: String,
    /// The arguments it was given, as the SDK prints them.
    pub args: String,
    /// The SDK's message.
    pub message: String,
}

/// Maps an SDK error to what a source reports, keeping the SDK's own words: disconnection
/// and unavailability become [`SourceError::Disconnected`] (so `--reconnect` waits them
/// out), a permission problem says which permission, and the rest carry function and message.
pub fn source_error(source_name: &str, e: &SdkError) -> SourceError {
    let what = if e.args.is_empty() {
        format!("{}: {}", e.function, e.message)
    } else {
        format!("{}({}): {}", e.function, e.args, e.message)
    };
    match e.kind {
        SdkErrorKind::CameraDisconnected | SdkErrorKind::DeviceUnavailable => {
            SourceError::Disconnected {
                source_name: source_name.into(),
                message: what,
            }
        }
        SdkErrorKind::AccessDenied => SourceError::Backend {
            source_name: source_name.into(),
            message: format!(
                "{what} (access denied: the user needs read-write access to the camera's USB \
                 device; install the SDK's udev rules, or close the program holding the camera)"
            ),
        },
        _ => SourceError::Backend {
            source_name: source_name.into(),
            message: what,
        },
    }
}

/// The 16-bit pixel formats a V4L2 depth camera can deliver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum V4l2DepthFormat {
    /// `Z16 `: 16-bit depth (RealSense through uvcvideo; millimetres by default).
    Z16,
    /// `Y16 `: 16-bit grey that a depth camera uses for depth (unit set by the user).
    Y16,
}

impl V4l2DepthFormat {
    /// The FourCC as V4L2 spells it.
    pub fn fourcc(self) -> [u8; 4] {
        match self {
            V4l2DepthFormat::Z16 => *b"Z16 ",
            V4l2DepthFormat::Y16 => *b"Y16 ",
        }
    }

    /// The format of a FourCC, or an error naming it and what is supported.
    pub fn from_fourcc(source_name: &str, fourcc: [u8; 4]) -> Result<Self, SourceError> {
        match &fourcc {
            b"Z16 " => Ok(V4l2DepthFormat::Z16),
            b"Y16 " => Ok(V4l2DepthFormat::Y16),
            other => Err(unsupported_fourcc(source_name, *other)),
        }
    }
}

/// The error for a device whose format is not a 16-bit depth format.
pub fn unsupported_fourcc(source_name: &str, fourcc: [u8; 4]) -> SourceError {
    SourceError::Backend {
        source_name: source_name.into(),
        message: format!(
            "the device delivers {:?}; expected a 16-bit depth format, Z16 or Y16",
            String::from_utf8_lossy(&fourcc)
        ),
    }
}

/// Maps an I/O error of a device node (open, ioctl, dequeue) to a source error: a missing
/// node is "no camera", a vanished one "disconnected", a refused one names the permission.
pub fn io_source_error(source_name: &str, path: &str, e: &std::io::Error) -> SourceError {
    use std::io::ErrorKind;
    const ENODEV: i32 = 19;
    match e.kind() {
        ErrorKind::NotFound => SourceError::NoDevice(format!("{path}: no such device ({e})")),
        ErrorKind::TimedOut => SourceError::Timeout { millis: 0 },
        ErrorKind::PermissionDenied => SourceError::Backend {
            source_name: source_name.into(),
            message: format!(
                "{path}: permission denied ({e}); the user needs read-write access to the \
                 device node, usually by joining its group (ls -l {path}; often `video`)"
            ),
        },
        _ if e.raw_os_error() == Some(ENODEV) => SourceError::Disconnected {
            source_name: source_name.into(),
            message: format!("{path}: {e}"),
        },
        _ => SourceError::Backend {
            source_name: source_name.into(),
            message: format!("{path}: {e}"),
        },
    }
}

/// What [`CameraError`] a frame-size mismatch between a stream and a buffer becomes.
pub fn size_mismatch(source_name: &str, found: (u32, u32), expected: (u32, u32)) -> SourceError {
    SourceError::Camera(CameraError::FrameSize {
        context: format!("{source_name} frame"),
        found_width: found.0,
        found_height: found.1,
        expected_width: expected.0,
        expected_height: expected.1,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn le(values: &[u16]) -> Vec<u8> {
        values.iter().flat_map(|v| v.to_le_bytes()).collect()
    }

    #[test]
    fn a_padded_buffer_becomes_the_frame_row_by_row() {
        // 3 × 2 pixels with a stride of 8 bytes: two padding bytes per row.
        let mut bytes = le(&[1, 2, 3]);
        bytes.extend([0xAA, 0xBB]);
        bytes.extend(le(&[0, 500, 65535]));
        let f =
            frame_from_u16_le("t", &bytes, 3, 2, 8, 0.001, DepthKind::Z, 7, 0.5).expect("frame");
        assert_eq!(
            f.samples(),
            &DepthSamples::Unit16(vec![1, 2, 3, 0, 500, 65535])
        );
        assert_eq!(
            (f.sequence, f.timestamp_s, f.kind()),
            (7, 0.5, DepthKind::Z)
        );
        assert_eq!(f.metres(1, 1), Some(0.5));
        assert_eq!(f.metres(0, 1), None);
    }

    #[test]
    fn short_buffers_and_narrow_strides_are_errors_that_give_the_sizes() {
        let bytes = le(&[1, 2, 3, 4, 5]);
        let e = frame_from_u16_le("orbbec", &bytes, 3, 2, 6, 0.001, DepthKind::Z, 0, 0.0)
            .expect_err("short");
        let text = e.to_string();
        assert!(
            text.contains("10 bytes") && text.contains("at least 12"),
            "{text}"
        );
        let e = frame_from_u16_le("orbbec", &bytes, 3, 1, 4, 0.001, DepthKind::Z, 0, 0.0)
            .expect_err("stride");
        assert!(e.to_string().contains("stride 4"), "{e}");
        assert!(frame_from_u16_le("o", &[], 0, 0, 0, 0.001, DepthKind::Z, 0, 0.0).is_err());
    }

    #[test]
    fn scales_become_units() {
        let u = |s| match unit_from_scale_mm("o", s) {
            Ok(DepthEncoding::Unit16 { unit_m }) => unit_m,
            other => panic!("{other:?}"),
        };
        assert_eq!(u(1.0), 0.001);
        assert_eq!(u(0.125), 0.000125);
        for bad in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            let e = unit_from_scale_mm("orbbec", bad).expect_err("bad scale");
            assert!(e.to_string().contains("expected > 0"), "{e}");
        }
    }

    fn calib(model: LensModel) -> Calibration {
        Calibration {
            fx: 504.0,
            fy: 504.5,
            cx: 319.5,
            cy: 287.5,
            width: 640,
            height: 576,
            k: [0.1, -0.02, 0.003, 0.0, 0.0, 0.0],
            p: [0.0005, -0.0004],
            model,
        }
    }

    #[test]
    fn calibration_at_the_stream_size_is_taken_as_it_is() {
        let (k, w) = intrinsics_from_calibration("o", &calib(LensModel::BrownConrady), 640, 576)
            .expect("intrinsics");
        assert_eq!((k.fx, k.fy, k.cx, k.cy), (504.0, 504.5, 319.5, 287.5));
        let d = k.distortion;
        assert_eq!(
            (d.k1, d.k2, d.k3, d.p1, d.p2),
            (0.1, -0.02, 0.003, 0.0005, -0.0004)
        );
        assert!(w.is_none());
    }

    #[test]
    fn calibration_for_another_resolution_is_scaled_about_pixel_centres() {
        // Femto Bolt's NFOV binned mode is the 640 × 576 calibration halved.
        let (k, _) = intrinsics_from_calibration("o", &calib(LensModel::None), 320, 288)
            .expect("intrinsics");
        assert_eq!((k.fx, k.fy), (252.0, 252.25));
        // The image centre maps to the image centre: 319.5 of 640 → 159.5 of 320.
        assert_eq!((k.cx, k.cy), (159.5, 143.5));
        assert!(k.distortion.is_zero());
    }

    #[test]
    fn rational_and_foreign_lens_models_warn() {
        let mut c = calib(LensModel::BrownConradyK6);
        assert!(intrinsics_from_calibration("o", &c, 640, 576)
            .expect("k")
            .1
            .is_none());
        c.k[3] = 0.4;
        let (k, w) = intrinsics_from_calibration("o", &c, 640, 576).expect("k");
        assert_eq!(k.distortion.k1, 0.1);
        assert!(w.expect("warning").contains("k4..k6"));
        let (k, w) =
            intrinsics_from_calibration("o", &calib(LensModel::Other(5)), 640, 576).expect("k");
        assert!(k.distortion.is_zero() && w.expect("warning").contains("model 5"));
    }

    #[test]
    fn an_empty_calibration_is_an_error() {
        let mut c = calib(LensModel::None);
        c.fx = 0.0;
        let e = intrinsics_from_calibration("orbbec", &c, 640, 576).expect_err("empty");
        assert!(e.to_string().contains("no calibration for 640x576"), "{e}");
    }

    #[test]
    fn the_stream_clock_starts_at_zero_and_survives_a_reset() {
        let mut c = StreamClock::default();
        assert_eq!(c.seconds(5_000_000), 0.0);
        assert!((c.seconds(5_033_333) - 0.033333).abs() < 1e-9);
        // The device restarts its clock: time holds, then runs on from there.
        assert!((c.seconds(100) - 0.033333).abs() < 1e-9);
        assert!((c.seconds(33_433) - 0.066666).abs() < 1e-9);
    }

    #[test]
    fn gaps_in_device_indices_are_counted() {
        let mut g = GapCounter::default();
        assert_eq!(
            [10, 11, 14, 15, 15, 17].map(|i| g.note(i)),
            [0, 0, 2, 0, 0, 1]
        );
        assert_eq!(g.missing(), 3);
    }

    #[test]
    fn sdk_errors_keep_their_words_and_become_the_right_kind() {
        let e = |kind| SdkError {
            kind,
            function: "ob_pipeline_wait_for_frameset".into(),
            args: "pipeline".into(),
            message: "device lost".into(),
        };
        for code in [2, 11] {
            let s = source_error("orbbec", &e(SdkErrorKind::from_code(code)));
            assert!(
                matches!(s, SourceError::Disconnected { .. }) && s.is_transient(),
                "{s}"
            );
        }
        let s = source_error("orbbec", &e(SdkErrorKind::from_code(10)));
        assert!(
            !s.is_transient() && s.to_string().contains("udev rules"),
            "{s}"
        );
        let s = source_error("orbbec", &e(SdkErrorKind::from_code(4)));
        assert_eq!(
            s.to_string(),
            "orbbec: ob_pipeline_wait_for_frameset(pipeline): device lost"
        );
        assert_eq!(SdkErrorKind::from_code(99), SdkErrorKind::Other(99));
    }

    #[test]
    fn v4l2_formats_and_device_errors_map() {
        assert_eq!(
            V4l2DepthFormat::from_fourcc("v", *b"Z16 ").expect("z16"),
            V4l2DepthFormat::Z16
        );
        assert_eq!(V4l2DepthFormat::Y16.fourcc(), *b"Y16 ");
        let e = V4l2DepthFormat::from_fourcc("v4l2:/dev/video0", *b"YUYV").expect_err("yuyv");
        assert!(e.to_string().contains("\"YUYV\"") && e.to_string().contains("Z16 or Y16"));
        let p = "/dev/video9";
        let nf = io_source_error("v", p, &std::io::Error::from(std::io::ErrorKind::NotFound));
        assert!(matches!(nf, SourceError::NoDevice(ref m) if m.contains(p)));
        let pd = io_source_error(
            "v",
            p,
            &std::io::Error::from(std::io::ErrorKind::PermissionDenied),
        );
        assert!(pd.to_string().contains("group") && !pd.is_transient());
        let gone = io_source_error("v", p, &std::io::Error::from_raw_os_error(19));
        assert!(matches!(gone, SourceError::Disconnected { .. }));
    }
}
