//! `vts record`: a source's frames into a TUM-style recording, at the source's own rate.
//!
//! The reader (this thread) takes frames from the source and hands them to a writer thread
//! through a queue of [`QUEUE_FRAMES`] frames, so a slow PNG write never stalls the camera.
//! From a live source (a camera, or a paced replay or simulation) a frame that finds the
//! queue full is dropped and counted: the disk has fallen behind, and the summary says by
//! how much. From a source that waits for its reader nothing is ever dropped.
//!
//! The recording is written under a staging name and moved into place when the stream ends,
//! is stopped, or fails; a failure keeps the frames recorded before it, and the summary
//! carries the error.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, TrySendError};

use vts_camera::output::Replace;
use vts_camera::recording::{RecordingMeta, RecordingWriter};
use vts_camera::{CameraError, DepthFrame, DepthSource, SourceError};

use crate::HarnessError;

/// Frames the writer may fall behind before frames of a live source are dropped (2 s at
/// 30 frames a second).
pub const QUEUE_FRAMES: usize = 60;

/// Where recorded frames go.
pub trait FrameSink: Send {
    /// Stores one frame.
    fn write(&mut self, frame: &DepthFrame) -> Result<(), HarnessError>;
}

/// What a recording run did.
#[derive(Debug)]
pub struct RecordSummary {
    /// The recording folder (`None` when not one frame arrived).
    pub out: Option<PathBuf>,
    /// Frames the source delivered.
    pub frames_read: u64,
    /// Frames written.
    pub frames_written: u64,
    /// Frames dropped because the writer had fallen behind.
    pub frames_dropped: u64,
    /// Frames the camera numbered but never delivered (lost before vts saw them).
    pub frames_lost_by_source: u64,
    /// Stream time from the first to the last frame written, s.
    pub span_s: f64,
    /// The error that ended the stream early, if any (the frames before it are kept).
    pub error: Option<SourceError>,
}

/// Outcome of the reading side of [`pump`].
#[derive(Debug, Default)]
pub struct Pumped {
    /// Frames the source delivered.
    pub read: u64,
    /// Frames dropped at a full queue.
    pub dropped: u64,
    /// The source error that ended reading.
    pub error: Option<SourceError>,
}

/// Moves frames from `source` into `sink` through the queue (see the module docs) until the
/// stream ends, `stop` is set, `max_frames` are read, or the source fails. `first` is a frame
/// already read (it goes first). Returns what was read and dropped, plus the sink back.
pub fn pump<S: FrameSink>(
    source: &mut dyn DepthSource,
    first: Option<DepthFrame>,
    mut sink: S,
    stop: &AtomicBool,
    max_frames: Option<u64>,
    on_frame: &mut dyn FnMut(u64, u64),
) -> Result<(Pumped, S, u64), HarnessError> {
    let live = source.info().live;
    let (tx, rx) = mpsc::sync_channel::<DepthFrame>(QUEUE_FRAMES);
    std::thread::scope(|scope| {
        let writer = scope.spawn(move || -> Result<(S, u64), HarnessError> {
            let mut written = 0;
            for frame in rx {
                sink.write(&frame)?;
                written += 1;
            }
            Ok((sink, written))
        });
        let mut p = Pumped::default();
        let mut pending = first;
        loop {
            if stop.load(Ordering::Relaxed) || max_frames.is_some_and(|m| p.read >= m) {
                break;
            }
            let frame = match pending.take() {
                Some(f) => f,
                None => match source.next_frame() {
                    Ok(Some(f)) => f,
                    Ok(None) => break,
                    Err(e) => {
                        p.error = Some(e);
                        break;
                    }
                },
            };
            p.read += 1;
            let sent = if live {
                match tx.try_send(frame) {
                    Ok(()) => true,
                    Err(TrySendError::Full(_)) => {
                        p.dropped += 1;
                        true
                    }
                    Err(TrySendError::Disconnected(_)) => false,
                }
            } else {
                tx.send(frame).is_ok()
            };
            if !sent {
                break; // the writer failed; its error is reported below
            }
            on_frame(p.read, p.dropped);
        }
        drop(tx);
        let joined = writer.join().map_err(|_| HarnessError::Output {
            output: "recording writer".into(),
            message: "the writer thread panicked".into(),
        })?;
        let (sink, written) = joined?;
        Ok((p, sink, written))
    })
}

struct RecordingSink {
    writer: RecordingWriter,
    first_t: Option<f64>,
    last_t: f64,
}

impl FrameSink for RecordingSink {
    fn write(&mut self, frame: &DepthFrame) -> Result<(), HarnessError> {
        self.writer.write(frame)?;
        self.first_t.get_or_insert(frame.timestamp_s);
        self.last_t = frame.timestamp_s;
        Ok(())
    }
}

/// Records `source` into `out` (see the module docs). `scenario_text`, when the frames come
/// from the simulator, is stored as the recording's `scenario.toml` so replay and
/// `vts track` use its touch planes.
pub fn record(
    source: &mut dyn DepthSource,
    out: &Path,
    scenario_text: Option<&str>,
    stop: &AtomicBool,
    replace: Replace,
    max_frames: Option<u64>,
    on_frame: &mut dyn FnMut(u64, u64),
) -> Result<RecordSummary, HarnessError> {
    vts_camera::output::check_dir_target(out, replace)?;
    // The first frame fixes the encoding (a camera's depth scale arrives with its frames).
    let first = match source.next_frame() {
        Ok(Some(f)) => f,
        Ok(None) => {
            return Err(HarnessError::Camera(CameraError::Invalid {
                what: "source",
                message: format!(
                    "{} delivered no frames; nothing recorded",
                    source.info().name
                ),
            }))
        }
        Err(e) => return Err(e.into()),
    };
    let mut meta = RecordingMeta::for_stream(source.info());
    meta.encoding = first.encoding();
    meta.kind = first.kind();
    let writer = RecordingWriter::create(out, meta, replace)?;
    if let Some(text) = scenario_text {
        let path = writer.staging_dir().join("scenario.toml");
        std::fs::write(&path, text).map_err(|source| HarnessError::Io { path, source })?;
    }
    let sink = RecordingSink {
        writer,
        first_t: None,
        last_t: 0.0,
    };
    let (p, sink, written) = pump(source, Some(first), sink, stop, max_frames, on_frame)?;
    let span_s = sink.first_t.map_or(0.0, |t0| sink.last_t - t0);
    let out = sink.writer.finish()?;
    Ok(RecordSummary {
        out: Some(out),
        frames_read: p.read,
        frames_written: written,
        frames_dropped: p.dropped,
        frames_lost_by_source: source.frames_lost(),
        span_s,
        error: p.error,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;
    use vts_camera::{DepthEncoding, DepthKind, StreamInfo};

    /// `n` tiny frames, delivered at once; `live` as asked.
    struct Burst {
        info: StreamInfo,
        next: u64,
        n: u64,
        fail_at: Option<u64>,
    }

    fn burst(n: u64, live: bool) -> Burst {
        Burst {
            info: StreamInfo {
                name: "burst".into(),
                width: 4,
                height: 2,
                fps: 30.0,
                intrinsics: vts_camera::Intrinsics::from_hfov(4, 2, 60.0),
                kind: DepthKind::Radial,
                encoding: DepthEncoding::Unit16 { unit_m: 0.001 },
                live,
            },
            next: 0,
            n,
            fail_at: None,
        }
    }

    impl DepthSource for Burst {
        fn info(&self) -> &StreamInfo {
            &self.info
        }

        fn next_frame(&mut self) -> Result<Option<DepthFrame>, SourceError> {
            if self.fail_at == Some(self.next) {
                return Err(SourceError::Disconnected {
                    source_name: "burst".into(),
                    message: "unplugged".into(),
                });
            }
            if self.next == self.n {
                return Ok(None);
            }
            let i = &self.info;
            let mut f = DepthFrame::new_invalid(i.width, i.height, i.encoding, i.kind)?;
            f.sequence = self.next;
            f.timestamp_s = self.next as f64 / 30.0;
            self.next += 1;
            Ok(Some(f))
        }
    }

    /// A disk that takes `delay` per frame, remembering what it was given.
    struct SlowDisk {
        delay: Duration,
        got: Vec<u64>,
    }

    impl FrameSink for SlowDisk {
        fn write(&mut self, frame: &DepthFrame) -> Result<(), HarnessError> {
            std::thread::sleep(self.delay);
            self.got.push(frame.sequence);
            Ok(())
        }
    }

    fn run(src: &mut Burst, delay_ms: u64) -> (Pumped, SlowDisk, u64) {
        let disk = SlowDisk {
            delay: Duration::from_millis(delay_ms),
            got: vec![],
        };
        pump(
            src,
            None,
            disk,
            &AtomicBool::new(false),
            None,
            &mut |_, _| {},
        )
        .expect("pump")
    }

    #[test]
    fn a_live_source_ahead_of_the_disk_drops_frames_and_counts_every_one() {
        let n = QUEUE_FRAMES as u64 * 3;
        let (p, disk, written) = run(&mut burst(n, true), 2);
        assert_eq!(p.read, n);
        assert!(
            p.dropped > 0,
            "a burst of {n} into a 2 ms disk must overflow the queue"
        );
        assert_eq!(written + p.dropped, n);
        // What was written is in order, with gaps only where frames were dropped.
        assert_eq!(disk.got.len() as u64, written);
        assert!(disk.got.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn a_source_that_waits_for_its_reader_loses_nothing() {
        let n = QUEUE_FRAMES as u64 * 2;
        let (p, disk, written) = run(&mut burst(n, false), 1);
        assert_eq!((p.read, p.dropped, written), (n, 0, n));
        assert_eq!(disk.got, (0..n).collect::<Vec<_>>());
    }

    #[test]
    fn a_failing_source_keeps_what_came_before_and_reports_the_error() {
        let mut src = burst(10, false);
        src.fail_at = Some(6);
        let dir = tempfile::tempdir().expect("tmp");
        let out = dir.path().join("rec");
        let stop = AtomicBool::new(false);
        let s = record(
            &mut src,
            &out,
            None,
            &stop,
            Replace::Ours,
            None,
            &mut |_, _| {},
        )
        .expect("record");
        assert_eq!((s.frames_read, s.frames_written), (6, 6));
        assert!(matches!(s.error, Some(SourceError::Disconnected { .. })));
        let rec = vts_camera::recording::Recording::open(&out).expect("recording");
        assert_eq!(rec.len(), 6);
        assert!((s.span_s - 5.0 / 30.0).abs() < 1e-9);
    }

    #[test]
    fn stop_and_frame_limits_end_the_recording_whole() {
        let dir = tempfile::tempdir().expect("tmp");
        let out = dir.path().join("rec");
        let s = record(
            &mut burst(50, false),
            &out,
            Some("name = \"x\"\n"),
            &AtomicBool::new(false),
            Replace::Ours,
            Some(8),
            &mut |_, _| {},
        )
        .expect("record");
        assert_eq!(s.frames_written, 8);
        assert!(out.join("scenario.toml").is_file());
        let stopped = AtomicBool::new(true);
        let s = record(
            &mut burst(50, false),
            &out,
            None,
            &stopped,
            Replace::Ours,
            None,
            &mut |_, _| {},
        )
        .expect("record");
        assert_eq!(s.frames_written, 0);
        let e = record(
            &mut burst(0, false),
            &out,
            None,
            &stopped,
            Replace::Ours,
            None,
            &mut |_, _| {},
        )
        .expect_err("empty source");
        assert!(e.to_string().contains("no frames"), "{e}");
    }
}
