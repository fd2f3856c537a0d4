//! `vts track`: run the tracker over a recording and write one JSON line per frame.
//!
//! Its settings come in layers ([`crate::settings`]). The output file is written whole or
//! not at all (see `vts_camera::output`).

use std::io::Write;
use std::path::{Path, PathBuf};

use vts_camera::recording::Recording;
use vts_tracker::{Tracker, TrackerConfig};

use vts_camera::output::write_output_file;

use crate::output::{is_tracks, Writing};
use crate::HarnessError;

/// What a tracking run did.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackSummary {
    /// The output file.
    pub out: PathBuf,
    /// Frames processed.
    pub frames: usize,
    /// Events emitted, all kinds.
    pub events: usize,
    /// Touch downs.
    pub touch_downs: usize,
    /// Valid samples in all frames, and how many of them lie in the tracker's depth window.
    pub valid_in_window: (u64, u64),
    /// Why the tracker could see nothing (no sample in its window: a wrong unit, planes
    /// far from the scene), when that is so.
    pub warning: Option<String>,
}

/// The tally of valid samples and those in the key's window, for [`window_warning`].
pub fn count_in_window(frame: &vts_camera::DepthFrame, window_m: (f32, f32)) -> (u64, u64) {
    let enc = frame.encoding();
    let (mut valid, mut within) = (0u64, 0u64);
    let mut tally = |raw: u16| {
        if let Some(m) = enc.decode(raw) {
            valid += 1;
            within += (m >= window_m.0 && m <= window_m.1) as u64;
        }
    };
    match frame.samples() {
        vts_camera::DepthSamples::Codes8(v) => v.iter().for_each(|&c| tally(c as u16)),
        vts_camera::DepthSamples::Unit16(v) => v.iter().for_each(|&c| tally(c)),
    }
    (valid, within)
}

/// A warning when no valid sample of a recording reaches the tracker's window.
pub fn window_warning((valid, within): (u64, u64), window_m: (f32, f32)) -> Option<String> {
    let (near, far) = window_m;
    if valid == 0 {
        Some("no frame holds a single valid depth sample; check the recording".into())
    } else if within == 0 {
        Some(format!(
            "0 of {valid} valid pixels fall within {near:.2}–{far:.2} m, the tracker's depth \
             window: it can find no hand; check the depth unit (encoding.unit_m) and the \
             touch planes"
        ))
    } else {
        None
    }
}

/// Tracks every frame of the recording at `dir` with `cfg`, writing JSON lines to `out`
/// (whole or not at all; `writing` says what an existing `out` may be).
pub fn track_recording(
    dir: &Path,
    cfg: TrackerConfig,
    out: &Path,
    writing: Writing,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<TrackSummary, HarnessError> {
    vts_camera::output::check_file_target(out, writing.replace, is_tracks)?;
    let rec = Recording::open(dir)?;
    let m = rec.meta().clone();
    let mut tracker = Tracker::new(cfg, m.intrinsics, m.width, m.height)?;
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| HarnessError::Io { path, source }
    };
    let (mut events, mut downs) = (0, 0);
    let (near_mm, far_mm) = cfg.key_window_mm();
    let window_m = (near_mm / 1000.0, far_mm / 1000.0);
    let mut tally = (0u64, 0u64);
    write_output_file(out, writing.replace, is_tracks, |tmp| {
        let file = std::fs::File::create(tmp).map_err(io(tmp))?;
        let mut w = std::io::BufWriter::new(file);
        for i in 0..rec.len() {
            writing.check_stop()?;
            let frame = rec.frame(i)?;
            let (valid, within) = count_in_window(&frame, window_m);
            tally = (tally.0 + valid, tally.1 + within);
            let o = tracker.process(&frame)?;
            events += o.events.len();
            downs += o
                .events
                .iter()
                .filter(|e| e.kind == vts_tracker::EventKind::TouchDown)
                .count();
            serde_json::to_writer(&mut w, o).map_err(|e| HarnessError::Io {
                path: tmp.to_path_buf(),
                source: std::io::Error::other(e),
            })?;
            writeln!(w).map_err(io(tmp))?;
            progress(i as u64 + 1, rec.len() as u64);
        }
        w.flush().map_err(io(tmp))
    })?;
    Ok(TrackSummary {
        out: out.to_path_buf(),
        frames: rec.len(),
        events,
        touch_downs: downs,
        valid_in_window: tally,
        warning: window_warning(tally, window_m),
    })
}
