//! `vts track` (the tracker over a recording, one JSON line a frame) and `vts cloud` (a
//! frame of a recording as a point cloud).

use std::path::{Path, PathBuf};

use anyhow::Context;
use vts_tracker::TrackerConfig;

use super::{progress_bar, writing};

/// `vts track`'s options.
#[derive(clap::Args)]
pub struct TrackArgs {
    /// The recording folder (as `vts generate` writes it).
    pub recording: PathBuf,
    /// Output file (JSON Lines: hands and events per frame).
    #[arg(long, default_value = "tracks.jsonl")]
    pub out: PathBuf,
    /// Replace `--out` even when vts did not write what is there.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub config: super::ConfigArg,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// `vts cloud`'s options.
#[derive(clap::Args)]
pub struct CloudArgs {
    /// The recording folder.
    pub recording: PathBuf,
    /// The frame's index in the recording (0 is the first).
    #[arg(long, default_value_t = 0)]
    pub frame: usize,
    /// The PLY file to write.
    #[arg(long, default_value = "cloud.ply")]
    pub out: PathBuf,
    /// Replace `--out` even when vts did not write what is there.
    #[arg(long)]
    pub force: bool,
    /// ASCII PLY instead of binary little-endian.
    #[arg(long)]
    pub ascii: bool,
    /// Only the pixels the tracker segments as hands.
    #[arg(long)]
    pub hands: bool,
    #[command(flatten)]
    pub config: super::ConfigArg,
}

/// `vts track`.
pub fn track(a: TrackArgs) -> anyhow::Result<()> {
    let (cfg, from) = a.config.for_recording(&a.recording)?;
    say_planes(&a.recording, &cfg, &from);
    let writing = writing(a.force)?;
    let bar = progress_bar(a.quiet, &format!("tracking {}", a.recording.display()))?;
    let s = vts::track::track_recording(&a.recording, cfg, &a.out, writing, &mut |done, total| {
        bar.set_length(total);
        bar.set_position(done);
    })
    .with_context(|| format!("tracking {}", a.recording.display()))?;
    bar.finish_and_clear();
    if let Some(w) = &s.warning {
        eprintln!("warning: {}: {w}", a.recording.display());
    }
    println!(
        "tracked {} frames: {} events, {} touch downs; wrote {}",
        s.frames,
        s.events,
        s.touch_downs,
        s.out.display()
    );

    Ok(())
}

/// `vts cloud`.
pub fn cloud(a: CloudArgs) -> anyhow::Result<()> {
    let cfg = match a.hands {
        true => Some(a.config.for_recording(&a.recording)?.0),
        false => None,
    };
    let format = if a.ascii {
        vts_camera::PlyFormat::Ascii
    } else {
        vts_camera::PlyFormat::BinaryLittleEndian
    };
    let n = vts::cloud::write_cloud(
        &a.recording,
        a.frame,
        cfg,
        &a.out,
        format,
        vts::output::Replace::forced(a.force),
    )
    .with_context(|| {
        format!(
            "point cloud of frame {} of {}",
            a.frame,
            a.recording.display()
        )
    })?;
    println!("wrote {n} points to {}", a.out.display());

    Ok(())
}

/// Says which touch planes a command tracks with: a line on stdout, or a warning on stderr
/// when they are the defaults.
pub fn say_planes(recording: &Path, cfg: &TrackerConfig, from: &vts::settings::PlanesFrom) {
    let line = vts::settings::describe_planes(cfg, from);
    match from {
        vts::settings::PlanesFrom::Defaults => {
            eprintln!("warning: {}: {line}", recording.display())
        }
        _ => println!("{line}"),
    }
}
