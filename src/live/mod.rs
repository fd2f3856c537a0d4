//! Live operation: the tracker on a camera, a recording or the simulator, frame by frame as
//! they arrive, with its hands and events sent out as they happen.
//!
//! - [`source`]: `--source orbbec | v4l2:/dev/videoN | replay:DIR | sim[:SCENARIO]`.
//! - [`record`]: `vts record`, a source into a recording that replay and `vts track` read.
//! - outputs: [`Output::JsonLines`] (hands and events per frame, the default),
//!   [`tuio`] (TUIO 1.1 cursors over UDP), [`pointer`](mod@pointer) + [`uinput`] (a virtual mouse).
//!
//! [`run`] reads until the stream ends, `stop` is set (Ctrl-C), a frame limit is reached, or
//! the source fails. With `reconnect`, a camera that is missing, unplugged or silent is
//! reopened every [`LiveOptions::reconnect_every`] until it is back; the tracker restarts
//! with it, so every touch in progress ends with a touch-up.

pub mod pointer;
pub mod record;
pub mod source;
pub mod tuio;
pub mod uinput;

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use vts_camera::DepthSource;
use vts_tracker::{EventKind, Tracker, TrackerConfig};

use crate::HarnessError;
use source::{BoxedSource, SourceSpec};

/// Where the tracker's results go.
pub enum Output {
    /// One JSON object per frame (`vts track`'s format: frame, time, hands, events).
    JsonLines(Box<dyn Write + Send>),
    /// TUIO 1.1 bundles over UDP.
    Tuio(tuio::TuioSender),
    /// A uinput virtual pointer.
    #[cfg(feature = "uinput")]
    Pointer(uinput::VirtualPointer),
}

impl std::fmt::Debug for Output {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Output::JsonLines(_) => write!(f, "JsonLines"),
            Output::Tuio(t) => write!(f, "{t:?}"),
            #[cfg(feature = "uinput")]
            Output::Pointer(p) => write!(f, "{p:?}"),
        }
    }
}

impl Output {
    /// Sends one frame. `Ok(false)` when the output has closed (a JSON reader went away).
    fn send(&mut self, o: &vts_tracker::Output) -> Result<bool, HarnessError> {
        match self {
            Output::JsonLines(w) => {
                let written = serde_json::to_writer(&mut *w, o)
                    .map_err(std::io::Error::from)
                    .and_then(|()| writeln!(w))
                    .and_then(|()| w.flush());
                match written {
                    Ok(()) => Ok(true),
                    Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(false),
                    Err(e) => Err(HarnessError::Output {
                        output: "jsonl".into(),
                        message: e.to_string(),
                    }),
                }
            }
            Output::Tuio(t) => t.send(o).map(|()| true),
            #[cfg(feature = "uinput")]
            Output::Pointer(p) => p.send(o).map(|()| true),
        }
    }
}

/// How [`run`] behaves.
#[derive(Debug, Clone)]
pub struct LiveOptions {
    /// Stop after this many frames.
    pub max_frames: Option<u64>,
    /// Wait for a missing or lost camera and reopen it, instead of ending.
    pub reconnect: bool,
    /// How often to try reopening.
    pub reconnect_every: Duration,
}

impl Default for LiveOptions {
    fn default() -> Self {
        Self {
            max_frames: None,
            reconnect: false,
            reconnect_every: Duration::from_secs(1),
        }
    }
}

/// What a live run did.
#[derive(Debug, Clone, Default)]
pub struct LiveSummary {
    /// Frames tracked.
    pub frames: u64,
    /// Events, all kinds.
    pub events: u64,
    /// Touch downs.
    pub touch_downs: u64,
    /// Clicks.
    pub clicks: u64,
    /// Times the camera was reopened.
    pub reconnects: u64,
    /// Frames the camera numbered but never delivered.
    pub frames_lost_by_source: u64,
    /// Wall time, s.
    pub wall_s: f64,
    /// Stream time from the first frame to the last, s.
    pub span_s: f64,
    /// Median tracker time per frame, ms.
    pub track_ms_median: f64,
    /// Why the run ended.
    pub ended: String,
}

/// Waits for a camera to come back; `None` when stopped first.
fn reconnect(
    spec: &SourceSpec,
    options: &source::SourceOptions,
    live: &LiveOptions,
    stop: &AtomicBool,
    log: &mut dyn FnMut(&str),
) -> Result<Option<BoxedSource>, HarnessError> {
    loop {
        let deadline = Instant::now() + live.reconnect_every;
        while Instant::now() < deadline {
            if stop.load(Ordering::Relaxed) {
                return Ok(None);
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        match source::reopen_camera(spec, options) {
            Ok(s) => {
                log(&format!("{spec}: camera back ({})", s.info().name));
                return Ok(Some(s));
            }
            Err(HarnessError::Source(e)) if e.is_transient() => {}
            Err(e) => return Err(e),
        }
    }
}

/// Frames a live run looks at before it warns that none of their samples reach the
/// tracker's depth window.
pub const WINDOW_CHECK_FRAMES: u64 = 30;

/// Runs the tracker live (see the module docs). `log` receives status lines (stderr in the
/// command line). A first open that fails with a transient error (no camera yet) is
/// waited out too when `reconnect` is set: pass `source` as `None` then.
#[allow(clippy::too_many_arguments)]
pub fn run(
    spec: &SourceSpec,
    source_options: &source::SourceOptions,
    mut source: Option<BoxedSource>,
    config: TrackerConfig,
    outputs: &mut [Output],
    stop: &AtomicBool,
    options: &LiveOptions,
    log: &mut dyn FnMut(&str),
) -> Result<LiveSummary, HarnessError> {
    let started = Instant::now();
    let mut s = LiveSummary::default();
    let mut times = Vec::new();
    let mut first_t = None;
    let mut tracker: Option<Tracker> = None;
    // The first frames are checked against the tracker's window once (a wrong unit).
    let (near_mm, far_mm) = config.key_window_mm();
    let window_m = (near_mm / 1000.0, far_mm / 1000.0);
    let mut window_tally = Some((0u64, 0u64));
    'stream: loop {
        let src = match source.as_mut() {
            Some(src) => src,
            None => match reconnect(spec, source_options, options, stop, log)? {
                Some(new) => {
                    s.reconnects += 1;
                    tracker = None; // a new stream: new intrinsics, no hands
                    source.insert(new)
                }
                None => {
                    s.ended = "stopped".into();
                    break;
                }
            },
        };
        loop {
            if stop.load(Ordering::Relaxed) {
                s.ended = "stopped".into();
                break 'stream;
            }
            if options.max_frames.is_some_and(|m| s.frames >= m) {
                s.ended = format!("{} frames", s.frames);
                break 'stream;
            }
            let frame = match src.next_frame() {
                Ok(Some(f)) => f,
                Ok(None) => {
                    s.ended = "end of stream".into();
                    break 'stream;
                }
                Err(e) if e.is_transient() && options.reconnect && spec.is_camera() => {
                    log(&format!(
                        "{spec}: {e}; reopening every {:.1} s (Ctrl-C to stop)",
                        options.reconnect_every.as_secs_f64()
                    ));
                    // Close the old handle before reopening the device.
                    s.frames_lost_by_source += src.frames_lost();
                    source = None;
                    flush_lost(outputs)?;
                    continue 'stream;
                }
                Err(e) => return Err(e.into()),
            };
            let info = src.info();
            let t = match tracker.as_mut() {
                Some(t) => t,
                None => tracker.insert(Tracker::new(
                    config,
                    info.intrinsics,
                    info.width,
                    info.height,
                )?),
            };
            if let Some(tally) = window_tally.as_mut() {
                let (v, w) = crate::track::count_in_window(&frame, window_m);
                *tally = (tally.0 + v, tally.1 + w);
                if s.frames + 1 >= WINDOW_CHECK_FRAMES {
                    warn_window(spec, *tally, window_m, s.frames + 1, log);
                    window_tally = None;
                }
            }
            let t0 = Instant::now();
            let o = t.process(&frame)?;
            times.push(t0.elapsed().as_secs_f64() * 1e3);
            s.span_s = frame.timestamp_s - *first_t.get_or_insert(frame.timestamp_s);
            s.frames += 1;
            s.events += o.events.len() as u64;
            for e in &o.events {
                match e.kind {
                    EventKind::TouchDown => s.touch_downs += 1,
                    EventKind::Click => s.clicks += 1,
                    _ => {}
                }
            }
            for out in outputs.iter_mut() {
                if !out.send(o)? {
                    s.ended = "output closed".into();
                    break 'stream;
                }
            }
        }
    }
    if let Some(tally) = window_tally.filter(|_| s.frames > 0) {
        warn_window(spec, tally, window_m, s.frames, log);
    }
    if let Some(src) = &source {
        s.frames_lost_by_source += src.frames_lost();
    }
    s.wall_s = started.elapsed().as_secs_f64();
    if !times.is_empty() {
        times.sort_by(f64::total_cmp);
        s.track_ms_median = times[times.len() / 2];
    }
    Ok(s)
}

fn warn_window(
    spec: &SourceSpec,
    tally: (u64, u64),
    window_m: (f32, f32),
    frames: u64,
    log: &mut dyn FnMut(&str),
) {
    if let Some(w) = crate::track::window_warning(tally, window_m) {
        log(&format!(
            "{spec}: warning: over the first {frames} frames, {w}"
        ));
    }
}

/// Tells the outputs the hands are gone (an empty frame), so a held touch is released.
fn flush_lost(outputs: &mut [Output]) -> Result<(), HarnessError> {
    let empty = vts_tracker::Output::default();
    for out in outputs.iter_mut() {
        out.send(&empty)?;
    }
    Ok(())
}

/// Opens `spec` and, when the camera is not there yet and `reconnect` is set, reports it and
/// returns `None` so [`run`] waits for it.
pub fn open_or_wait(
    spec: &SourceSpec,
    options: &source::SourceOptions,
    settings: &crate::settings::Settings,
    reconnect: bool,
    log: &mut dyn FnMut(&str),
) -> Result<Option<source::OpenedSource>, HarnessError> {
    match source::open(spec, options, settings) {
        Ok(o) => Ok(Some(o)),
        Err(HarnessError::Source(e)) if reconnect && spec.is_camera() && e.is_transient() => {
            log(&format!(
                "{spec}: {e}; waiting for the camera (Ctrl-C to stop)"
            ));
            Ok(None)
        }
        Err(e) => Err(e),
    }
}

/// Hand and event values for the outputs' tests.
#[cfg(test)]
pub(crate) mod fixtures {
    use vts_tracker::{Event, EventKind, HandOutput, Side, TouchState};

    /// A right hand `id` in `state` with its pointer at `screen`, 40 mm before the touch
    /// plane (50 mm through the hover plane).
    pub fn hand(id: u32, state: TouchState, screen: [f32; 2]) -> HandOutput {
        HandOutput {
            id,
            side: Side::Right,
            state,
            measured: None,
            missed: 0,
            predicted_px: [0.0; 2],
            filtered_px: [0.0; 2],
            filtered_mm: [0.0; 3],
            plane_distance_mm: [-50.0, 40.0],
            plane_mm: [0.0; 2],
            screen,
        }
    }

    /// A touch down of `hand` at `screen`.
    pub fn touch_down(hand: u32, screen: [f32; 2]) -> Event {
        Event {
            kind: EventKind::TouchDown,
            frame: 0,
            time_s: 0.0,
            hand,
            side: Side::Right,
            px: [0.0; 2],
            plane_mm: [0.0; 2],
            screen,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With the driver, a camera that is not there is waited for (not an error) until the
    /// run is stopped; without `--reconnect` it is a clear error at once.
    #[cfg(feature = "driver")]
    #[test]
    fn a_missing_camera_is_waited_for_with_reconnect_and_an_error_without() {
        let spec: SourceSpec = "v4l2:/dev/video-vts-absent".parse().expect("spec");
        let options = source::SourceOptions::default();
        let base = crate::settings::Settings::default();
        let mut log = |_: &str| {};
        let e = open_or_wait(&spec, &options, &base, false, &mut log).expect_err("no camera");
        assert!(e.to_string().contains("no camera"), "{e}");
        assert!(open_or_wait(&spec, &options, &base, true, &mut log)
            .expect("waits")
            .is_none());
        let stop = AtomicBool::new(false);
        let live = LiveOptions {
            reconnect: true,
            reconnect_every: Duration::from_millis(100),
            ..Default::default()
        };
        let s = std::thread::scope(|sc| {
            sc.spawn(|| {
                std::thread::sleep(Duration::from_millis(700));
                stop.store(true, Ordering::Relaxed);
            });
            run(
                &spec,
                &options,
                None,
                TrackerConfig::default(),
                &mut [],
                &stop,
                &live,
                &mut |_| {},
            )
        })
        .expect("a stopped run is not an error");
        assert_eq!(
            (s.frames, s.reconnects, s.ended.as_str()),
            (0, 0, "stopped")
        );
    }

    #[test]
    fn a_stream_ends_after_the_frame_limit_and_outputs_see_every_frame() {
        let spec: SourceSpec = "sim".parse().expect("spec");
        let options = source::SourceOptions {
            timing: source::Timing::Fast,
            threads: 1,
            ..Default::default()
        };
        let opened = source::open(&spec, &options, &Default::default()).expect("open");
        let live = LiveOptions {
            max_frames: Some(12),
            ..Default::default()
        };
        let s = run(
            &spec,
            &options,
            Some(opened.source),
            opened.config,
            &mut [],
            &AtomicBool::new(false),
            &live,
            &mut |_| {},
        )
        .expect("run");
        assert_eq!((s.frames, s.ended.as_str()), (12, "12 frames"));
        assert!((s.span_s - 11.0 / 30.0).abs() < 1e-9);
    }
}
