//! Orbbec cameras (Femto Bolt, Femto Mega, Astra 2, Gemini) through the Orbbec SDK v2.
//!
//! A small safe layer over the few C calls needed: each SDK object is owned by a type that
//! frees it on drop, each call's `ob_error` is taken, freed and turned into a
//! [`SourceError`] that keeps the SDK's message ([`crate::convert::source_error`]). The
//! stream is depth only, 16-bit (`Y16` or `Z16`), z distances in the SDK's value scale
//! (1 mm on the Femto cameras), with the intrinsics the SDK reports for the chosen mode.
//!
//! Unplugging is noticed two ways: the SDK reports `CAMERA_DISCONNECTED`, or a wait times
//! out and the device is no longer in the SDK's device list. Both give
//! [`SourceError::Disconnected`]; a plain late frame gives [`SourceError::Timeout`].

use std::ffi::{CStr, CString};
use std::os::raw::c_char;
use std::ptr;
use std::time::Duration;

use orbbec_sdk_sys as sys;
use vts_camera::{DepthEncoding, DepthFrame, DepthKind, DepthSource, SourceError, StreamInfo};

use crate::convert::{
    self, Calibration, GapCounter, LensModel, SdkError, SdkErrorKind, StreamClock,
};
use crate::ModeRequest;

const NAME: &str = "orbbec";

/// Reads a C string the SDK owns (null is empty).
///
/// # Safety
/// `p` is null or points to a NUL-terminated string valid for the call.
unsafe fn c_text(p: *const c_char) -> String {
    if p.is_null() {
        return String::new();
    }
    // SAFETY: non-null and NUL-terminated, by the caller's contract.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// Calls an SDK function with an error slot, and returns its value or its error (freed).
fn call<T>(f: impl FnOnce(*mut *mut sys::ob_error) -> T) -> Result<T, SdkError> {
    let mut err: *mut sys::ob_error = ptr::null_mut();
    let value = f(&mut err);
    if err.is_null() {
        return Ok(value);
    }
    // SAFETY: the SDK set `err` to an error object it allocated; it is read here, then
    // freed exactly once.
    let e = unsafe {
        let e = SdkError {
            kind: SdkErrorKind::from_code(sys::ob_error_get_exception_type(err)),
            function: c_text(sys::ob_error_get_function(err)),
            args: c_text(sys::ob_error_get_args(err)),
            message: c_text(sys::ob_error_get_message(err)),
        };
        sys::ob_delete_error(err);
        e
    };
    Err(e)
}

/// [`call`] with the error as a [`SourceError`].
fn sdk<T>(f: impl FnOnce(*mut *mut sys::ob_error) -> T) -> Result<T, SourceError> {
    call(f).map_err(|e| convert::source_error(NAME, &e))
}

/// Owns an SDK object and frees it on drop.
macro_rules! owned {
    ($name:ident, $raw:ty, $delete:path) => {
        #[derive(Debug)]
        struct $name(*mut $raw);

        impl $name {
            /// Takes ownership of what an SDK call returned; null is an error naming `what`.
            #[allow(dead_code)] // frames are checked for null where they arrive
            fn new(p: *mut $raw, what: &str) -> Result<Self, SourceError> {
                if p.is_null() {
                    return Err(SourceError::Backend {
                        source_name: NAME.into(),
                        message: format!("{what} returned nothing"),
                    });
                }
                Ok(Self(p))
            }
        }

        impl Drop for $name {
            fn drop(&mut self) {
                // SAFETY: the pointer came from the SDK, is non-null and freed only here.
                let _ = call(|e| unsafe { $delete(self.0, e) });
            }
        }
    };
}

owned!(Context, sys::ob_context, sys::ob_delete_context);
owned!(DeviceList, sys::ob_device_list, sys::ob_delete_device_list);
owned!(Device, sys::ob_device, sys::ob_delete_device);
owned!(DeviceInfo, sys::ob_device_info, sys::ob_delete_device_info);
owned!(Pipeline, sys::ob_pipeline, sys::ob_delete_pipeline);
owned!(Config, sys::ob_config, sys::ob_delete_config);
owned!(
    ProfileList,
    sys::ob_stream_profile_list,
    sys::ob_delete_stream_profile_list
);
owned!(
    Profile,
    sys::ob_stream_profile,
    sys::ob_delete_stream_profile
);
owned!(Frame, sys::ob_frame, sys::ob_delete_frame);

/// Which camera and mode to open.
#[derive(Debug, Clone, Default)]
pub struct OrbbecOptions {
    /// The camera's serial number; the first camera found when `None`.
    pub serial: Option<String>,
    /// The depth mode; the device's default depth mode where a field is `None`.
    pub mode: ModeRequest,
    /// How long to wait for a frame ([`crate::DEFAULT_FRAME_TIMEOUT`] when zero).
    pub timeout: Duration,
}

/// The serial numbers and names of the Orbbec cameras attached now.
pub fn list_devices() -> Result<Vec<(String, String)>, SourceError> {
    let ctx = open_context()?;
    let list = query(&ctx)?;
    let n = sdk(|e| unsafe { sys::ob_device_list_get_count(list.0, e) })?;
    (0..n)
        .map(|i| {
            // SAFETY: `i` < count; the strings are owned by the list, copied at once.
            let serial = sdk(|e| unsafe {
                c_text(sys::ob_device_list_get_device_serial_number(list.0, i, e))
            })?;
            let name =
                sdk(|e| unsafe { c_text(sys::ob_device_list_get_device_name(list.0, i, e)) })?;
            Ok((serial, name))
        })
        .collect()
}

fn open_context() -> Result<Context, SourceError> {
    // The SDK logs to the console at INFO and into ./Log by default; keep the terminal for
    // vts's output (its errors reach the user as SourceErrors) and the working folder clean.
    let _ = call(|e| unsafe {
        sys::ob_set_logger_to_console(sys::OBLogSeverity_OB_LOG_SEVERITY_ERROR, e)
    });
    let _ = call(|e| unsafe {
        sys::ob_set_logger_to_file(sys::OBLogSeverity_OB_LOG_SEVERITY_OFF, c"".as_ptr(), e)
    });
    let p = sdk(|e| unsafe { sys::ob_create_context(e) })?;
    Context::new(p, "ob_create_context")
}

fn query(ctx: &Context) -> Result<DeviceList, SourceError> {
    let p = sdk(|e| unsafe { sys::ob_query_device_list(ctx.0, e) })?;
    DeviceList::new(p, "ob_query_device_list")
}

/// Whether a camera with `serial` is in the SDK's device list now.
fn attached(ctx: &Context, serial: &str) -> Result<bool, SourceError> {
    let list = query(ctx)?;
    let n = sdk(|e| unsafe { sys::ob_device_list_get_count(list.0, e) })?;
    for i in 0..n {
        let s =
            sdk(|e| unsafe { c_text(sys::ob_device_list_get_device_serial_number(list.0, i, e)) })?;
        if s == serial {
            return Ok(true);
        }
    }
    Ok(false)
}

/// A streaming Orbbec depth camera.
#[derive(Debug)]
pub struct OrbbecSource {
    // Field order is drop order: stop the pipeline before the device and context go.
    pipeline: Pipeline,
    _device: Device,
    context: Context,
    serial: String,
    info: StreamInfo,
    timeout: Duration,
    clock: StreamClock,
    gaps: GapCounter,
    next_sequence: u64,
}

// SAFETY: the SDK's objects may be used from any thread, one call at a time; the source owns
// them exclusively and `&mut self` serialises its calls.
unsafe impl Send for OrbbecSource {}

impl OrbbecSource {
    /// Opens the camera, chooses the depth mode and starts streaming.
    pub fn open(options: &OrbbecOptions) -> Result<Self, SourceError> {
        let context = open_context()?;
        let list = query(&context)?;
        let n = sdk(|e| unsafe { sys::ob_device_list_get_count(list.0, e) })?;
        if n == 0 {
            return Err(SourceError::NoDevice(
                "the Orbbec SDK found no camera; check the USB cable (USB 3) and that the \
                 SDK's udev rules are installed"
                    .into(),
            ));
        }
        let device = match &options.serial {
            Some(serial) => {
                let c = CString::new(serial.as_str()).map_err(|_| {
                    SourceError::NoDevice(format!("serial {serial:?} holds a NUL byte"))
                })?;
                let p = call(|e| unsafe {
                    sys::ob_device_list_get_device_by_serial_number(list.0, c.as_ptr(), e)
                })
                .map_err(|e| {
                    SourceError::NoDevice(format!(
                        "no Orbbec camera with serial {serial} among {n} attached ({})",
                        e.message
                    ))
                })?;
                Device::new(p, "ob_device_list_get_device_by_serial_number")?
            }
            None => Device::new(
                sdk(|e| unsafe { sys::ob_device_list_get_device(list.0, 0, e) })?,
                "ob_device_list_get_device",
            )?,
        };
        let dev_info = DeviceInfo::new(
            sdk(|e| unsafe { sys::ob_device_get_device_info(device.0, e) })?,
            "ob_device_get_device_info",
        )?;
        let name = sdk(|e| unsafe { c_text(sys::ob_device_info_get_name(dev_info.0, e)) })?;
        let serial =
            sdk(|e| unsafe { c_text(sys::ob_device_info_get_serial_number(dev_info.0, e)) })?;
        let pipeline = Pipeline::new(
            sdk(|e| unsafe { sys::ob_create_pipeline_with_device(device.0, e) })?,
            "ob_create_pipeline_with_device",
        )?;
        let profile = choose_profile(&pipeline, options.mode)?;
        let width = sdk(|e| unsafe { sys::ob_video_stream_profile_get_width(profile.0, e) })?;
        let height = sdk(|e| unsafe { sys::ob_video_stream_profile_get_height(profile.0, e) })?;
        let fps = sdk(|e| unsafe { sys::ob_video_stream_profile_get_fps(profile.0, e) })?;
        let intrinsic =
            sdk(|e| unsafe { sys::ob_video_stream_profile_get_intrinsic(profile.0, e) })?;
        let distortion =
            sdk(|e| unsafe { sys::ob_video_stream_profile_get_distortion(profile.0, e) })?;
        let calibration = Calibration {
            fx: intrinsic.fx,
            fy: intrinsic.fy,
            cx: intrinsic.cx,
            cy: intrinsic.cy,
            width: intrinsic.width.max(0) as u32,
            height: intrinsic.height.max(0) as u32,
            k: [
                distortion.k1,
                distortion.k2,
                distortion.k3,
                distortion.k4,
                distortion.k5,
                distortion.k6,
            ],
            p: [distortion.p1, distortion.p2],
            model: lens_model(distortion.model),
        };
        let (intrinsics, warning) =
            convert::intrinsics_from_calibration(NAME, &calibration, width, height)?;
        if let Some(w) = warning {
            eprintln!("warning: {w}");
        }
        let config = Config::new(
            sdk(|e| unsafe { sys::ob_create_config(e) })?,
            "ob_create_config",
        )?;
        sdk(|e| unsafe {
            sys::ob_config_enable_stream_with_stream_profile(config.0, profile.0, e)
        })?;
        sdk(|e| unsafe { sys::ob_pipeline_start_with_config(pipeline.0, config.0, e) })?;
        let timeout = if options.timeout.is_zero() {
            crate::DEFAULT_FRAME_TIMEOUT
        } else {
            options.timeout
        };
        Ok(Self {
            pipeline,
            _device: device,
            context,
            info: StreamInfo {
                name: format!("{name} {serial}"),
                width,
                height,
                fps: fps as f32,
                intrinsics,
                kind: DepthKind::Z,
                // The scale arrives with each frame; 1 mm until the first one says otherwise.
                encoding: DepthEncoding::Unit16 { unit_m: 0.001 },
                live: true,
            },
            serial,
            timeout,
            clock: StreamClock::default(),
            gaps: GapCounter::default(),
            next_sequence: 0,
        })
    }

    fn wait_frameset(&mut self) -> Result<Frame, SourceError> {
        let ms = self.timeout.as_millis().min(u128::from(u32::MAX)) as u32;
        let p = sdk(|e| unsafe { sys::ob_pipeline_wait_for_frameset(self.pipeline.0, ms, e) })?;
        if !p.is_null() {
            return Ok(Frame(p));
        }
        if !attached(&self.context, &self.serial)? {
            return Err(SourceError::Disconnected {
                source_name: NAME.into(),
                message: format!(
                    "camera {} left the device list (unplugged?)",
                    self.info.name
                ),
            });
        }
        Err(SourceError::Timeout {
            millis: u64::from(ms),
        })
    }
}

fn lens_model(code: sys::OBCameraDistortionModel) -> LensModel {
    match code {
        sys::OBCameraDistortionModel_OB_DISTORTION_NONE => LensModel::None,
        sys::OBCameraDistortionModel_OB_DISTORTION_BROWN_CONRADY
        | sys::OBCameraDistortionModel_OB_DISTORTION_MODIFIED_BROWN_CONRADY => {
            LensModel::BrownConrady
        }
        sys::OBCameraDistortionModel_OB_DISTORTION_BROWN_CONRADY_K6 => LensModel::BrownConradyK6,
        other => LensModel::Other(other),
    }
}

/// The depth profile matching `mode`, 16-bit: `Y16` first (Femto), then `Z16` (Astra, Gemini).
fn choose_profile(pipeline: &Pipeline, mode: ModeRequest) -> Result<Profile, SourceError> {
    let list = ProfileList::new(
        sdk(|e| unsafe {
            sys::ob_pipeline_get_stream_profile_list(
                pipeline.0,
                sys::OBSensorType_OB_SENSOR_DEPTH,
                e,
            )
        })?,
        "ob_pipeline_get_stream_profile_list",
    )?;
    let any = |v: Option<u32>| v.map_or(0, |v| v as i32);
    let mut last = None;
    for format in [sys::OBFormat_OB_FORMAT_Y16, sys::OBFormat_OB_FORMAT_Z16] {
        match call(|e| unsafe {
            sys::ob_stream_profile_list_get_video_stream_profile(
                list.0,
                any(mode.width),
                any(mode.height),
                format,
                any(mode.fps),
                e,
            )
        }) {
            Ok(p) if !p.is_null() => return Profile::new(p, "profile"),
            Ok(_) => {}
            Err(e) => last = Some(e),
        }
    }
    let wanted = format!(
        "{}x{} at {} fps",
        mode.width.map_or("any".into(), |v| v.to_string()),
        mode.height.map_or("any".into(), |v| v.to_string()),
        mode.fps.map_or("any".into(), |v| v.to_string()),
    );
    Err(SourceError::Backend {
        source_name: NAME.into(),
        message: format!(
            "no 16-bit depth mode {wanted} (Y16 or Z16){}",
            last.map_or(String::new(), |e| format!(": {}", e.message))
        ),
    })
}

impl DepthSource for OrbbecSource {
    fn info(&self) -> &StreamInfo {
        &self.info
    }

    fn frames_lost(&self) -> u64 {
        self.gaps.missing()
    }

    fn next_frame(&mut self) -> Result<Option<DepthFrame>, SourceError> {
        loop {
            let set = self.wait_frameset()?;
            let p = sdk(|e| unsafe { sys::ob_frameset_get_depth_frame(set.0, e) })?;
            if p.is_null() {
                continue; // a frameset without depth (another stream's frame)
            }
            let depth = Frame(p);
            let d = depth.0;
            // SAFETY (each call): `d` is a live depth frame owned by `depth`.
            let w = sdk(|e| unsafe { sys::ob_video_frame_get_width(d, e) })?;
            let h = sdk(|e| unsafe { sys::ob_video_frame_get_height(d, e) })?;
            let scale = sdk(|e| unsafe { sys::ob_depth_frame_get_value_scale(d, e) })?;
            let index = sdk(|e| unsafe { sys::ob_frame_get_index(d, e) })?;
            let t_us = sdk(|e| unsafe { sys::ob_frame_get_timestamp_us(d, e) })?;
            let size = sdk(|e| unsafe { sys::ob_frame_get_data_size(d, e) })?;
            let data = sdk(|e| unsafe { sys::ob_frame_get_data(d, e) })?;
            if (w, h) != (self.info.width, self.info.height) {
                return Err(convert::size_mismatch(
                    NAME,
                    (w, h),
                    (self.info.width, self.info.height),
                ));
            }
            if data.is_null() {
                return Err(SourceError::Backend {
                    source_name: NAME.into(),
                    message: format!("depth frame {index} has no data"),
                });
            }
            // SAFETY: the SDK reports `size` bytes at `data`, valid while `depth` lives.
            let bytes = unsafe { std::slice::from_raw_parts(data, size as usize) };
            self.info.encoding = convert::unit_from_scale_mm(NAME, scale)?;
            let DepthEncoding::Unit16 { unit_m } = self.info.encoding else {
                unreachable!("unit_from_scale_mm gives Unit16")
            };
            self.gaps.note(index);
            let t = self.clock.seconds(t_us);
            let seq = self.next_sequence;
            self.next_sequence += 1;
            return convert::frame_from_u16_le(
                NAME,
                bytes,
                w,
                h,
                2 * w as usize,
                unit_m,
                DepthKind::Z,
                seq,
                t,
            )
            .map(Some);
        }
    }
}

impl Drop for OrbbecSource {
    fn drop(&mut self) {
        // SAFETY: the pipeline is live until its own drop, which follows this.
        let _ = call(|e| unsafe { sys::ob_pipeline_stop(self.pipeline.0, e) });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs on machines without a camera (CI): the real SDK must say so, as `NoDevice`.
    /// With a camera attached it must open and stream instead.
    #[test]
    fn opening_without_a_camera_is_a_clear_no_device_error() {
        match OrbbecSource::open(&OrbbecOptions::default()) {
            Err(SourceError::NoDevice(m)) => {
                assert!(m.contains("no camera"), "{m}");
                eprintln!("no Orbbec camera attached: checked the no-device path");
            }
            Err(other) => panic!("expected NoDevice, got {other}"),
            Ok(mut src) => {
                let f = src.next_frame().expect("a frame").expect("not ended");
                assert_eq!(
                    (f.width(), f.height()),
                    (src.info().width, src.info().height)
                );
            }
        }
        let devices = list_devices().expect("device list");
        eprintln!("{} Orbbec camera(s) attached", devices.len());
    }
}
