//! The `vts` command line.

use std::path::PathBuf;

use anyhow::Context;
use clap::{Parser, Subcommand};
use vts::scenario::{Scenario, DEFAULT_NAME, DEFAULT_SCENARIO};

#[derive(Parser)]
#[command(
    name = "vts",
    version,
    about = "Virtual TOF camera + spatial-touch tracker + harness"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a scenario and write a recording with its ground truth.
    Generate {
        /// Scenario file (TOML); the built-in default scenario when omitted.
        scenario: Option<PathBuf>,
        /// Output folder (replaced only once the new one is complete).
        #[arg(long, default_value = "vts-out")]
        out: PathBuf,
        /// Worker threads for ray casting (0: all cores). Output is the same for any count.
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Run the tracker over a recording and write one JSON line per frame.
    Track {
        /// The recording folder (as `vts generate` writes it).
        recording: PathBuf,
        /// Output file (JSON Lines: hands and events per frame).
        #[arg(long, default_value = "tracks.jsonl")]
        out: PathBuf,
        /// Tracker settings (TOML, any subset of the keys), laid over the defaults and the
        /// recording's touch planes.
        #[arg(long)]
        config: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
}

fn progress_bar(quiet: bool, what: &str) -> anyhow::Result<indicatif::ProgressBar> {
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(0)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} frames ({per_sec}, eta {eta})",
        )
        .context("progress bar template")?
        .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    Ok(bar)
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Generate {
            scenario,
            out,
            threads,
            quiet,
        } => {
            let (text, origin) = match &scenario {
                Some(path) => (
                    std::fs::read_to_string(path)
                        .with_context(|| format!("reading scenario {}", path.display()))?,
                    path.display().to_string(),
                ),
                None => (DEFAULT_SCENARIO.to_string(), DEFAULT_NAME.to_string()),
            };
            let sc = Scenario::parse(&text, &origin)?;
            let bar = progress_bar(quiet, &format!("generating {}", sc.name))?;
            let started = std::time::Instant::now();
            let summary = vts::generate::generate(&sc, &text, &out, threads, &mut |done, total| {
                bar.set_length(total);
                bar.set_position(done);
            })
            .with_context(|| format!("generating {origin} into {}", out.display()))?;
            bar.finish_and_clear();
            println!(
                "wrote {} frames of `{}` ({} triangles) to {} in {:.1} s",
                summary.frames,
                sc.name,
                summary.triangles,
                summary.out.display(),
                started.elapsed().as_secs_f64()
            );
        }
        Command::Track {
            recording,
            out,
            config,
            quiet,
        } => {
            let cfg = vts::track::config_for_recording(&recording, config.as_deref())?;
            let bar = progress_bar(quiet, &format!("tracking {}", recording.display()))?;
            let s = vts::track::track_recording(&recording, cfg, &out, &mut |done, total| {
                bar.set_length(total);
                bar.set_position(done);
            })
            .with_context(|| format!("tracking {}", recording.display()))?;
            bar.finish_and_clear();
            println!(
                "tracked {} frames: {} events, {} touch downs; wrote {}",
                s.frames,
                s.events,
                s.touch_downs,
                s.out.display()
            );
        }
    }
    Ok(())
}
