//! `vts track`: run the tracker over a recording and write one JSON line per frame.
//!
//! Settings come from, in increasing precedence: the tracker's defaults; the touch planes of
//! the recording's `scenario.toml` (when `vts generate` made it); a settings file (TOML, any
//! subset of [`TrackerConfig`]'s keys). Errors in the settings file name its line and
//! column. The output file is written whole or not at all (see `vts_camera::output`).

use std::io::Write;
use std::path::{Path, PathBuf};

use vts_camera::recording::Recording;
use vts_tracker::{Plane, Tracker, TrackerConfig};

use vts_camera::output::write_output_file;

use crate::output::{is_tracks, Writing};
use crate::scenario::{check_finite, line_col, toml_error, Scenario};
use crate::HarnessError;

/// Merges `over` into `base`, table by table (`over`'s values win).
fn merge(base: &mut toml::Value, over: toml::Value) {
    match (base, over) {
        (toml::Value::Table(b), toml::Value::Table(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    // A filter's parameters belong to its kind: a new kind replaces them.
                    Some(slot) if k != "filter" => merge(slot, v),
                    _ => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, o) => *b = o,
    }
}

/// `base` with the settings in `text` (TOML; `origin` names it in errors) laid over it.
pub fn apply_settings(
    base: &TrackerConfig,
    text: &str,
    origin: &str,
) -> Result<TrackerConfig, HarnessError> {
    let located = |e: toml::de::Error| toml_error(text, origin, "", &e);
    check_finite(text, origin)?;
    // Alone first: unknown keys and wrong types are reported where they stand.
    let _: TrackerConfig = toml::from_str(text).map_err(located)?;
    let over: toml::Value = toml::from_str(text).map_err(located)?;
    let mut value = toml::Value::try_from(base).map_err(|e| HarnessError::Scenario {
        path: origin.into(),
        line: 1,
        column: 1,
        message: format!("tracker settings do not serialise: {e}"),
    })?;
    merge(&mut value, over);
    let cfg: TrackerConfig =
        value
            .try_into()
            .map_err(|e: toml::de::Error| HarnessError::Scenario {
                path: origin.into(),
                line: 1,
                column: 1,
                message: e.message().trim().to_string(),
            })?;
    cfg.validate().map_err(|e| {
        let key = match &e {
            vts_tracker::TrackerError::Config { key, .. } => key.rsplit('.').next().unwrap_or(key),
            _ => "",
        };
        let (line, column) = text
            .find(&format!("{key} "))
            .or_else(|| text.find(&format!("{key}=")))
            .map_or((1, 1), |o| line_col(text, o));
        HarnessError::Scenario {
            path: origin.into(),
            line,
            column,
            message: e.to_string(),
        }
    })?;
    Ok(cfg)
}

/// The tracker settings for a scenario's touch planes (metres in the scenario, mm here).
pub fn config_for_scenario(base: &TrackerConfig, scenario: &Scenario) -> TrackerConfig {
    let mut cfg = *base;
    let planes = scenario.planes();
    if let [hover, touch] = planes.as_slice() {
        cfg.touch.hover = Plane {
            normal: hover.normal,
            offset_mm: hover.offset_m * 1000.0,
        };
        cfg.touch.touch = Plane {
            normal: touch.normal,
            offset_mm: touch.offset_m * 1000.0,
        };
    }
    cfg
}

/// Where a tracking run's touch planes came from.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanesFrom {
    /// The settings file (`--config`) set them.
    Settings(PathBuf),
    /// The recording's `scenario.toml`.
    Scenario(PathBuf),
    /// What a live run reads (its `--source` or `--config`, named here).
    Source(String),
    /// Neither: the tracker's defaults, which say nothing about this setup.
    Defaults,
}

/// One line saying which touch planes `cfg` uses and where they came from; for the
/// defaults, what to do about it.
pub fn describe_planes(cfg: &TrackerConfig, from: &PlanesFrom) -> String {
    let plane = |p: &Plane| {
        let at = format!("{:.3} m", p.offset_mm.abs() / 1000.0);
        if p.normal == [0.0, 0.0, 1.0] {
            at
        } else {
            let [x, y, z] = p.normal;
            format!("{at} along ({x:.3}, {y:.3}, {z:.3})")
        }
    };
    let facing = if cfg.touch.touch.faces_camera() {
        " facing the camera (a touch surface: the hand comes from the camera's side)"
    } else {
        ""
    };
    let planes = format!(
        "touch planes{facing}: hover at {}, touch at {}",
        plane(&cfg.touch.hover),
        plane(&cfg.touch.touch)
    );
    match from {
        PlanesFrom::Settings(p) | PlanesFrom::Scenario(p) => {
            format!("{planes} (from {})", p.display())
        }
        PlanesFrom::Source(s) => format!("{planes} (from {s})"),
        PlanesFrom::Defaults => format!(
            "{planes}: the tracker's defaults (no scenario.toml and no settings file sets \
             [touch] hover / touch); a hand touches only where it crosses them, so set the \
             planes for this setup in a settings file (--config)"
        ),
    }
}

/// The settings `vts track` uses for `recording`, in layers: the base (`settings` naming
/// `default` or `paper`, else the defaults), the recording's `scenario.toml` (its touch
/// planes and its `[tracker]`, as `vts run` tracked it), then `settings` when it is a
/// file (any subset of the keys, laid over everything).
pub fn config_for_recording(
    recording: &Path,
    settings: Option<&Path>,
) -> Result<TrackerConfig, HarnessError> {
    Ok(config_and_planes_for_recording(recording, settings)?.0)
}

/// [`config_for_recording`], and where its touch planes came from.
pub fn config_and_planes_for_recording(
    recording: &Path,
    settings: Option<&Path>,
) -> Result<(TrackerConfig, PlanesFrom), HarnessError> {
    // `default` and `paper` name the base the recording's settings are laid over.
    let named = settings.and_then(|p| match p.to_str() {
        Some("default") => Some(TrackerConfig::default()),
        Some("paper") => Some(TrackerConfig::paper()),
        _ => None,
    });
    let file = settings.filter(|_| named.is_none());
    let mut cfg = named.unwrap_or_default();
    let mut from = PlanesFrom::Defaults;
    let scenario_path = recording.join("scenario.toml");
    let planes = |c: &TrackerConfig| (c.touch.hover, c.touch.touch);
    if scenario_path.is_file() {
        // Its planes and its `[tracker]`, as `vts run` tracks it.
        cfg = Scenario::load(&scenario_path)?.tracker_config(&cfg)?;
        from = PlanesFrom::Scenario(scenario_path);
    }
    if let Some(path) = file {
        let text = std::fs::read_to_string(path).map_err(|source| HarnessError::Io {
            path: path.into(),
            source,
        })?;
        let before = planes(&cfg);
        cfg = apply_settings(&cfg, &text, &path.display().to_string())?;
        if planes(&cfg) != before {
            from = PlanesFrom::Settings(path.into());
        }
    }
    Ok((cfg, from))
}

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
