//! The source of frames: the simulator, a recording on disk, or a camera.
//!
//! Every source states up front what its frames will be ([`StreamInfo`]: size, rate,
//! intrinsics, radial or z, encoding), so a consumer can size its buffers and a recorder
//! can write the sidecar before the first frame arrives. Each frame then carries its own
//! encoding, and the tracker checks it against the stream's.
//!
//! [`Paced`] turns any source into one that delivers frames at their timestamps, so a
//! recording or the simulator can stand in for a camera in real time.

use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use crate::{DepthEncoding, DepthFrame, DepthKind, Intrinsics, SourceError};

/// What a source's frames are.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StreamInfo {
    /// The device or sensor profile (`zcam`, `Orbbec Femto Bolt`, `/dev/video2`, …).
    pub name: String,
    /// Frame width, pixels.
    pub width: u32,
    /// Frame height, pixels.
    pub height: u32,
    /// Nominal frame rate, frames per second.
    pub fps: f32,
    /// Intrinsics at this resolution.
    pub intrinsics: Intrinsics,
    /// Whether samples are radial distances or z.
    pub kind: DepthKind,
    /// How samples map to metres.
    pub encoding: DepthEncoding,
    /// True when frames arrive in real time whether or not they are read (a camera, or a
    /// paced source): a consumer that falls behind loses frames. False when the source waits
    /// for its reader (a recording or the simulator read as fast as possible).
    pub live: bool,
}

/// Anything that yields depth frames in order.
pub trait DepthSource {
    /// What the frames are; fixed for the life of the source.
    fn info(&self) -> &StreamInfo;

    /// The next frame; `Ok(None)` when the stream has ended (a recording's last frame).
    fn next_frame(&mut self) -> Result<Option<DepthFrame>, SourceError>;

    /// Frames the device numbered but never delivered so far (gaps in its frame counter);
    /// 0 for sources that cannot lose frames.
    fn frames_lost(&self) -> u64 {
        0
    }
}

impl<S: DepthSource + ?Sized> DepthSource for Box<S> {
    fn info(&self) -> &StreamInfo {
        (**self).info()
    }

    fn next_frame(&mut self) -> Result<Option<DepthFrame>, SourceError> {
        (**self).next_frame()
    }

    fn frames_lost(&self) -> u64 {
        (**self).frames_lost()
    }
}

/// A source whose frames are released at their timestamps: frame `n` no earlier than
/// `start + (t_n − t_0)`, where `start` is when the first frame was delivered.
///
/// A reader slower than the stream gets each frame as soon as it asks (nothing is skipped:
/// pacing only ever waits). [`StreamInfo::live`] is set, since the frames now keep time.
#[derive(Debug)]
pub struct Paced<S> {
    inner: S,
    info: StreamInfo,
    origin: Option<(Instant, f64)>,
}

/// The longest [`Paced`] waits for one frame: gaps in the timestamps beyond it are cut.
pub const MAX_PACED_WAIT: Duration = Duration::from_secs(2);

impl<S: DepthSource> Paced<S> {
    /// Paces `inner` at its frames' timestamps.
    pub fn new(inner: S) -> Self {
        let mut info = inner.info().clone();
        info.live = true;
        Self {
            inner,
            info,
            origin: None,
        }
    }

    /// The source being paced.
    pub fn into_inner(self) -> S {
        self.inner
    }

    /// How long to wait before releasing a frame stamped `timestamp_s`, seen at `now`: never
    /// more than [`MAX_PACED_WAIT`]. A longer gap (a paused recording, a clock that jumped)
    /// is cut to that, and time is kept from this frame on.
    fn wait_for(&mut self, timestamp_s: f64, now: Instant) -> Duration {
        let (start, t0) = *self.origin.get_or_insert((now, timestamp_s));
        let due_in = (timestamp_s - t0) - now.saturating_duration_since(start).as_secs_f64();
        if due_in.is_nan() || due_in <= 0.0 {
            return Duration::ZERO;
        }
        if due_in > MAX_PACED_WAIT.as_secs_f64() {
            self.origin = Some((now + MAX_PACED_WAIT, timestamp_s));
            return MAX_PACED_WAIT;
        }
        Duration::from_secs_f64(due_in)
    }
}

impl<S: DepthSource> DepthSource for Paced<S> {
    fn info(&self) -> &StreamInfo {
        &self.info
    }

    fn frames_lost(&self) -> u64 {
        self.inner.frames_lost()
    }

    fn next_frame(&mut self) -> Result<Option<DepthFrame>, SourceError> {
        let Some(frame) = self.inner.next_frame()? else {
            return Ok(None);
        };
        let wait = self.wait_for(frame.timestamp_s, Instant::now());
        if !wait.is_zero() {
            std::thread::sleep(wait);
        }
        Ok(Some(frame))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SensorProfile;

    /// `n` frames of the Zcam profile, `dt` apart.
    struct Frames {
        info: StreamInfo,
        next: u64,
        n: u64,
        dt: f64,
    }

    impl Frames {
        fn new(n: u64, dt: f64) -> Self {
            let p = SensorProfile::zcam();
            Self {
                info: StreamInfo {
                    name: p.name.clone(),
                    width: 8,
                    height: 4,
                    fps: (1.0 / dt) as f32,
                    intrinsics: p.intrinsics,
                    kind: p.kind,
                    encoding: p.encoding,
                    live: false,
                },
                next: 0,
                n,
                dt,
            }
        }
    }

    impl DepthSource for Frames {
        fn info(&self) -> &StreamInfo {
            &self.info
        }

        fn next_frame(&mut self) -> Result<Option<DepthFrame>, SourceError> {
            if self.next == self.n {
                return Ok(None);
            }
            let i = &self.info;
            let mut f = DepthFrame::new_invalid(i.width, i.height, i.encoding, i.kind)?;
            f.sequence = self.next;
            f.timestamp_s = 10.0 + self.next as f64 * self.dt;
            self.next += 1;
            Ok(Some(f))
        }
    }

    #[test]
    fn the_wait_is_the_timestamp_offset_from_the_first_frame() {
        let mut p = Paced::new(Frames::new(3, 0.05));
        let t = Instant::now();
        assert_eq!(p.wait_for(10.0, t), Duration::ZERO);
        // 40 ms into the stream, the frame stamped 50 ms in waits 10 ms.
        let w = p.wait_for(10.05, t + Duration::from_millis(40));
        assert!((w.as_secs_f64() - 0.010).abs() < 1e-6, "{w:?}");
        // A late reader waits not at all, and a frame stamped before the first one neither.
        assert_eq!(
            p.wait_for(10.05, t + Duration::from_millis(70)),
            Duration::ZERO
        );
        assert_eq!(
            p.wait_for(9.0, t + Duration::from_millis(1)),
            Duration::ZERO
        );
    }

    #[test]
    fn a_jump_in_the_timestamps_waits_at_most_the_cap_then_keeps_time_from_there() {
        let mut p = Paced::new(Frames::new(3, 0.05));
        let t = Instant::now();
        assert_eq!(p.wait_for(10.0, t), Duration::ZERO);
        // A frame stamped 1e5 s later would hang a replay for a day.
        assert_eq!(p.wait_for(1e5, t), MAX_PACED_WAIT);
        // The next frame, 50 ms after the jump, is due 50 ms after the capped wait.
        let w = p.wait_for(1e5 + 0.05, t + MAX_PACED_WAIT);
        assert!((w.as_secs_f64() - 0.05).abs() < 1e-6, "{w:?}");
        // Non-finite stamps never wait (nor panic in Duration).
        assert_eq!(p.wait_for(f64::NAN, t), Duration::ZERO);
        assert_eq!(
            p.wait_for(f64::INFINITY, t + MAX_PACED_WAIT * 3),
            MAX_PACED_WAIT
        );
    }

    #[test]
    fn pacing_keeps_every_frame_in_order_and_marks_the_stream_live() {
        let mut p = Paced::new(Frames::new(4, 0.02));
        assert!(p.info().live && !p.inner.info().live);
        let start = Instant::now();
        let mut seen = Vec::new();
        while let Some(f) = p.next_frame().expect("frame") {
            seen.push(f.sequence);
        }
        assert_eq!(seen, [0, 1, 2, 3]);
        // The last frame is stamped 60 ms after the first; pacing may be late, never early.
        assert!(start.elapsed() >= Duration::from_millis(60));
    }
}
