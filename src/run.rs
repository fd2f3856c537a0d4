//! `vts run`: the main job. Simulate a scenario, track it, score the tracker against the
//! truth, and write everything into one folder:
//!
//! ```text
//! OUT/
//!   recording/        what `vts generate` writes (depth frames, truth, labels, …)
//!   tracks.jsonl      what `vts track` writes
//!   metrics.json      the metrics (see `crate::score`) and the scenario's [expect] checks
//!   trajectories.png, error.png, touch.png, overlay.gif   (see `crate::report`)
//!   interaction.json, interaction.gif, interaction.png   with an `[interaction]` (see `crate::interact`)
//! ```
//!
//! The folder is built under a hidden name beside `OUT` and renamed into place when
//! complete; an older `OUT` is replaced only then, and only when vts wrote it (see
//! `vts_camera::output`).

use std::path::{Path, PathBuf};

use vts_camera::output::StagedDir;

use crate::evaluate::{self, Check};
use crate::output::{Replace, Writing};
use crate::scenario::Scenario;
use crate::score::Metrics;
use crate::HarnessError;

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// Frames.
    pub frames: u64,
    /// The metrics.
    pub metrics: Metrics,
    /// The `[expect]` checks.
    pub checks: Vec<Check>,
    /// Report files written (plots, GIF).
    pub files: Vec<PathBuf>,
    /// Why plots were skipped, if they were.
    pub note: Option<String>,
    /// The interaction runs, when the scenario has an `[interaction]` section.
    pub interaction: Option<crate::interact::InteractionScore>,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> HarnessError + '_ {
    move |source| HarnessError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Runs `sc` (its text `text`) into `out` with `settings` laid round the scenario's;
/// `progress(stage, done, total)` reports the simulation and the tracking.
pub fn run(
    sc: &Scenario,
    text: &str,
    out: &Path,
    settings: &crate::settings::Settings,
    threads: usize,
    writing: Writing,
    progress: &mut dyn FnMut(&str, u64, u64),
) -> Result<RunSummary, HarnessError> {
    let cfg = settings.for_scenario(sc)?;
    let dir = StagedDir::create(out, writing.replace)?;
    let staging = dir.path();
    // Inside the staging folder nothing exists yet: only the stop flag carries over.
    let inner = Writing {
        replace: Replace::Ours,
        ..writing
    };
    let rec = staging.join("recording");
    let summary = crate::generate::generate(sc, text, &rec, threads, inner, &mut |d, t| {
        progress("simulating", d, t)
    })?;
    let tracks = staging.join("tracks.jsonl");
    crate::track::track_recording(&rec, cfg, &tracks, inner, &mut |d, t| {
        progress("tracking", d, t)
    })?;
    // Scored from the files, as a user's own pipeline would.
    let (truth, outputs) = evaluate::load_paired(&rec, &tracks)?;
    let p = sc.profile()?;
    let evaluate::ScenarioResult {
        metrics,
        checks,
        interaction,
        ..
    } = evaluate::score_run(sc, &truth, &outputs, &cfg, &p);
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "scenario": sc.name,
        "metrics": metrics,
        "interaction": interaction.as_ref().map(|i| serde_json::json!({
            "phone_turn_deg": { "truth": i.truth.phone_turn_deg, "tracked": i.tracked.phone_turn_deg },
            "box_drop_mm": { "truth": i.truth.box_drop_m * 1000.0, "tracked": i.tracked.box_drop_m * 1000.0 },
            "phone_turned": { "truth": i.truth.phone_turned(), "tracked": i.tracked.phone_turned() },
            "box_pushed_off": { "truth": i.truth.box_pushed_off(), "tracked": i.tracked.box_pushed_off() },
            "phone_angle_error_rms_deg": i.phone_angle_error_rms_deg,
            "phone_angle_error_max_deg": i.phone_angle_error_max_deg,
            "box_error_rms_mm": i.box_position_error_rms_mm,
            "box_error_max_mm": i.box_position_error_max_mm,
            "outcomes_agree": i.outcomes_agree,
        })),
        "checks": checks,
    }))
    .map_err(|e| HarnessError::Io {
        path: staging.join("metrics.json"),
        source: std::io::Error::other(e),
    })?;
    let metrics_path = staging.join("metrics.json");
    std::fs::write(&metrics_path, json).map_err(io(&metrics_path))?;
    let window = (
        p.min_range_m,
        (cfg.key_window_mm().1 / 1000.0).min(p.max_range_m),
    );
    let (mut files, note) =
        crate::report::write_report(staging, &rec, &truth, &outputs, p.fps, window)?;
    if let (Some(spec), Some(score)) = (&sc.interaction, &interaction) {
        let states = staging.join("interaction.json");
        let json = serde_json::to_string(&serde_json::json!({
            "truth": score.truth.states,
            "tracked": score.tracked.states,
        }))
        .map_err(|e| HarnessError::Io {
            path: states.clone(),
            source: std::io::Error::other(e),
        })?;
        std::fs::write(&states, json).map_err(io(&states))?;
        let gif = staging.join("interaction.gif");
        crate::interact::view::write_gif(&gif, &rec, &spec.layout, score, window)?;
        files.extend([states, gif]);
        let plot = staging.join("interaction.png");
        if crate::report::interaction_plot(&plot, score, p.fps as f64)? {
            files.push(plot);
        }
    }
    writing.check_stop()?;
    dir.commit()?;
    let files = files
        .iter()
        .filter_map(|f| f.file_name().map(|n| out.join(n)))
        .collect();
    Ok(RunSummary {
        frames: summary.frames,
        metrics,
        checks,
        files,
        note,
        interaction,
    })
}
