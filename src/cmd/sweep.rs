//! `vts sweep SWEEP.toml` and `vts sweep merge PART...`.

use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, Subcommand};
use vts::sweep::{self, Shard, Sweep};

/// `vts sweep`'s arguments.
#[derive(Args)]
pub struct SweepArgs {
    /// The sweep file (TOML: a base scenario, distributions over its parameters, runs; see
    /// scenarios/README.md).
    pub sweep: Option<PathBuf>,
    /// Output folder (a shard writes its part into `OUT/shard-IIII-of-NNNN`).
    #[arg(long, default_value = "vts-sweep")]
    pub out: PathBuf,
    /// Run only shard `i` of `n` (0-based), e.g. `--shard 3/10`.
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<Shard>,
    /// How many shards, when the index comes from the scheduler (`JOB_COMPLETION_INDEX` of a
    /// Kubernetes Indexed Job; overrides `SLURM_ARRAY_TASK_COUNT`).
    #[arg(long)]
    pub shards: Option<u64>,
    #[command(flatten)]
    pub config: super::ConfigArg,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Replace `--out` even when vts did not write what is there.
    #[arg(long)]
    pub force: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Print run `K`'s scenario (a scenario file: `vts run` on it runs what the sweep ran)
    /// and run nothing, to look into a run that missed a goal (`runs.csv`'s `run` column).
    #[arg(long, value_name = "K")]
    pub print_run: Option<u64>,
}

/// `vts sweep merge`.
#[derive(Subcommand)]
pub enum SweepCommand {
    /// Join the parts of a sharded sweep into what one unsharded run writes.
    Merge {
        /// Shard folders, or folders holding `shard-*-of-*` folders.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Replace `--out` even when vts did not write what is there.
        #[arg(long)]
        force: bool,
    },
}

fn parse_shard(text: &str) -> Result<Shard, String> {
    Shard::parse(text).map_err(|e| e.to_string())
}

fn env(name: &str) -> Option<String> {
    std::env::var(name).ok().filter(|v| !v.is_empty())
}

/// Runs `vts sweep`; `Ok(false)` when some run failed (its error is in the table).
pub fn sweep(a: SweepArgs) -> anyhow::Result<bool> {
    let Some(path) = a.sweep else {
        anyhow::bail!("vts sweep needs a sweep file (or `vts sweep merge PART... --out DIR`)");
    };
    let sw = Sweep::load(&path)?;
    if let Some(k) = a.print_run {
        print!("{}", sw.run_file(k)?);
        return Ok(true);
    }
    let shard = Shard::resolve(a.shard, a.shards, &env)?;
    let writing = super::writing(a.force)?;
    let runs = shard.map_or(sw.runs, |s| s.runs(sw.runs).count() as u64);
    let what = match shard {
        Some(s) => format!("sweep {} shard {}/{}", sw.name, s.index, s.count),
        None => format!("sweep {}", sw.name),
    };
    let bar = super::progress_bar(a.quiet, &what)?;
    bar.set_length(runs);
    let threads = vts::workers(a.threads);
    let started = std::time::Instant::now();
    let r = sweep::run(&sw, &a.config, shard, &a.out, threads, writing, &|| {
        bar.inc(1)
    })
    .with_context(|| format!("sweeping {} into {}", path.display(), a.out.display()))?;
    bar.finish_and_clear();
    let secs = started.elapsed().as_secs_f64();
    println!(
        "{what}: {} runs in {secs:.1} s ({:.2} runs/s on {} threads), {} failed → {}",
        r.runs,
        r.runs as f64 / secs,
        threads,
        r.failed,
        r.out.display()
    );
    report(&r);
    Ok(r.failed == 0)
}

/// Runs `vts sweep merge`.
pub fn merge(command: SweepCommand) -> anyhow::Result<bool> {
    let SweepCommand::Merge { parts, out, force } = command;
    let r = sweep::merge(&parts, &out, vts::output::Replace::forced(force))
        .with_context(|| format!("merging into {}", out.display()))?;
    println!(
        "merged {} runs ({} failed) → {}",
        r.runs,
        r.failed,
        r.out.display()
    );
    report(&r);
    Ok(r.failed == 0)
}

fn report(r: &sweep::SweepSummary) {
    if let Some(s) = &r.summary {
        let goals: Vec<String> = s
            .goals
            .iter()
            .map(|g| {
                format!(
                    "{} {}/{} ({:.2}, 95 % {:.2}–{:.2})",
                    g.key, g.met, g.runs, g.share.value, g.share.low, g.share.high
                )
            })
            .collect();
        if !goals.is_empty() {
            println!("goals met by runs: {}", goals.join("; "));
        }
        println!("summary: {}", r.out.join("summary.md").display());
    }
    if let Some(n) = &r.note {
        println!("{n}");
    }
}
