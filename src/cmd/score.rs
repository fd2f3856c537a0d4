//! `vts score`: tracks scored against a recording's ground truth.

use std::path::{Path, PathBuf};

use vts::evaluate;

/// `vts score`'s options.
#[derive(clap::Args)]
pub struct ScoreArgs {
    /// The recording folder (with `truth.jsonl` and `scenario.toml`).
    pub recording: PathBuf,
    /// The tracks (`vts track`'s output).
    #[arg(long, default_value = "tracks.jsonl")]
    pub tracks: PathBuf,
    #[command(flatten)]
    pub config: super::ConfigArg,
    /// Where to write the metrics (JSON); printed only when omitted.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace `--out` even when vts did not write what is there.
    #[arg(long)]
    pub force: bool,
}

/// `vts score`.
pub fn score(a: ScoreArgs) -> anyhow::Result<()> {
    let (cfg, from) = a.config.for_recording(&a.recording)?;
    super::track::say_planes(&a.recording, &cfg, &from);
    let rec = vts_camera::recording::Recording::open(&a.recording)?;
    let m = rec.meta();
    let (truth, outputs) = evaluate::load_paired(&a.recording, &a.tracks)?;
    let screen = evaluate::screen_for(&cfg, m.width, m.height, &m.intrinsics);
    let metrics = vts::score::score(&truth, &outputs, &cfg, &screen, m.fps, &Default::default());
    super::print_metrics(&metrics);
    if let Some(out) = &a.out {
        write_metrics(out, &metrics, a.force)?;
        println!("\nwrote {}", out.display());
    }
    Ok(())
}

/// Writes the metrics as JSON (whole or not at all; only over a metrics file vts wrote,
/// unless `force`).
fn write_metrics(path: &Path, metrics: &vts::score::Metrics, force: bool) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(metrics)?;
    let replace = vts::output::Replace::forced(force);
    vts_camera::output::write_output_file(path, replace, vts::output::is_metrics, |tmp| {
        std::fs::write(tmp, &text).map_err(|source| vts_camera::CameraError::Io {
            path: tmp.to_path_buf(),
            source,
        })
    })?;
    Ok(())
}
