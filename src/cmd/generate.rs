//! `vts generate`: simulate a scenario and write a recording with its ground truth.

use std::path::PathBuf;

use anyhow::Context;

use super::{load_scenario, progress_bar, writing};

/// `vts generate`'s options.
#[derive(clap::Args)]
pub struct GenerateArgs {
    /// Scenario file (TOML); the built-in default scenario when omitted.
    pub scenario: Option<PathBuf>,
    /// Output folder: appears only once complete; an existing one is replaced then, and only
    /// when vts wrote it (see --force).
    #[arg(long, default_value = "vts-out")]
    pub out: PathBuf,
    /// Replace `--out` even when vts did not write what is there.
    #[arg(long)]
    pub force: bool,
    /// Worker threads for ray casting (0: all cores). Output is the same for any count.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// `vts generate`.
pub fn generate(a: GenerateArgs) -> anyhow::Result<()> {
    let (sc, text, origin) = load_scenario(a.scenario.as_deref())?;
    let writing = writing(a.force)?;
    let bar = progress_bar(a.quiet, &format!("generating {}", sc.name))?;
    let started = std::time::Instant::now();
    let summary = vts::generate::generate(
        &sc,
        &text,
        &a.out,
        a.threads,
        writing,
        &mut |done, total| {
            bar.set_length(total);
            bar.set_position(done);
        },
    )
    .with_context(|| format!("generating {origin} into {}", a.out.display()))?;
    bar.finish_and_clear();
    println!(
        "wrote {} frames of `{}` ({} triangles) to {} in {:.1} s",
        summary.frames,
        sc.name,
        summary.triangles,
        summary.out.display(),
        started.elapsed().as_secs_f64()
    );

    Ok(())
}
