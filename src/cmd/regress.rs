//! `vts regress`: the library on several seeds, its goals, and regressions against the
//! baseline (see [`vts::gate`]).

use std::path::Path;

use anyhow::Context;
use vts::gate::{self, Baseline};

/// `vts regress`'s options.
#[derive(Debug, clap::Args)]
pub struct RegressArgs {
    /// The library's folder.
    #[arg(long, default_value = "scenarios")]
    pub dir: std::path::PathBuf,
    #[command(flatten)]
    pub config: super::ConfigArg,
    /// Only scenarios whose name contains this.
    #[arg(long)]
    pub only: Option<String>,
    /// Noise seeds each scenario runs on (the first is the scenario's own `seed`).
    #[arg(long, default_value_t = gate::DEFAULT_SEEDS, value_parser = clap::value_parser!(usize))]
    pub seeds: usize,
    /// Write today's means into DIR/baseline.json (the scenarios run; others are kept).
    #[arg(long)]
    pub update_baseline: bool,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

use super::fmt;

/// Runs `vts regress`.
pub fn regress(a: RegressArgs) -> anyhow::Result<()> {
    if a.seeds == 0 {
        anyhow::bail!("--seeds 0; expected at least 1 (3 or more give an interval)");
    }
    let only = a.only.as_deref();
    let lib: Vec<_> = vts::evaluate::library(&a.dir)?
        .into_iter()
        .filter(|(_, s)| only.is_none_or(|o| s.name.contains(o)))
        .collect();
    let real_cases = vts::real::library(&a.dir.join("real"))?;
    let any_real = real_cases
        .iter()
        .any(|(_, c)| only.is_none_or(|o| c.name.contains(o)));
    if lib.is_empty() && !any_real {
        anyhow::bail!(
            "no scenario in {} {}; nothing was checked",
            a.dir.display(),
            only.map_or("at all".to_string(), |o| format!(
                "has a name containing {o:?}"
            ))
        );
    }
    // Read before the runs, so a spoilt baseline is reported before a minute of work.
    let known = known_baseline(&a)?;
    let threads = vts::workers(a.threads);
    let started = std::time::Instant::now();
    let runs = gate::run(&lib, &a.config, a.seeds, threads).map_err(|failed| {
        let (path, e) = *failed;
        anyhow::Error::new(e).context(format!("scenario {}", path.display()))
    })?;
    println!(
        "| scenario | metric | goal | mean over {} seeds | 95 % | seeds met | |\n|---|---|---|---|---|---|---|",
        a.seeds
    );
    let (mut goals, mut missed, mut short) = (0, 0, 0);
    for r in &runs {
        for g in &r.goals {
            goals += 1;
            // A goal the baseline already misses is a known shortfall: listed, not failed.
            // Rewriting the baseline records today's shortfalls instead of failing on them.
            let known_short = !g.met
                && (a.update_baseline
                    || known
                        .as_ref()
                        .is_some_and(|b| gate::short_in(b, &r.name, g.metric, g.bound, g.side)));
            missed += (!g.met && !known_short) as usize;
            short += known_short as usize;
            let k = vts::bounds::lookup(g.key).context("a goal's key is a key")?;
            let per_seed = g
                .values
                .iter()
                .filter(|v| v.is_some_and(|v| k.holds(g.bound, v)))
                .count();
            let iv = g.stat.map_or("–".into(), |s| {
                let (lo, hi) = s.interval95();
                // Clipped to what the metric can be: a t interval of three seeds is wide.
                let (lo, hi) = match k.range() {
                    vts::bounds::Range::Fraction => (lo.max(0.0), hi.min(1.0)),
                    vts::bounds::Range::NonNegative => (lo.max(0.0), hi),
                };
                format!("{lo:.3} – {hi:.3}")
            });
            println!(
                "| {} | {} | {} {} | {} | {iv} | {per_seed} / {} | {} |",
                r.name,
                k.metric(),
                if g.side == vts::bounds::Side::Min {
                    "≥"
                } else {
                    "≤"
                },
                g.bound,
                fmt(g.stat.map(|s| s.mean)),
                g.values.len(),
                match (g.met, known_short) {
                    (true, _) => "ok",
                    (false, true) if a.update_baseline => "short (into the baseline)",
                    (false, true) => "short (as in the baseline)",
                    (false, false) => "MISSED",
                }
            );
        }
    }
    let regressions = baseline(&a, &runs, known.as_ref())?;
    let real = regress_real(&a.dir.join("real"), &a.config, only)?;
    println!(
        "\n{} scenarios on {} seeds, {goals} goals: {} met, {short} short of them as in the \
         baseline, {missed} newly missed; {} regressions against the baseline; {} real cases, \
         {} failed; in {:.1} s",
        lib.len(),
        a.seeds,
        goals - short - missed,
        regressions,
        real.0,
        real.1,
        started.elapsed().as_secs_f64()
    );
    if missed > 0 || real.1 > 0 || regressions > 0 {
        anyhow::bail!(
            "{missed} of {goals} goals missed, {regressions} regressions, {} of {} real cases failed",
            real.1,
            real.0
        );
    }
    Ok(())
}

/// The baseline goals are compared with: none while it is being rewritten, for other
/// settings than the default, or when there is no file.
fn known_baseline(a: &RegressArgs) -> anyhow::Result<Option<Baseline>> {
    let path = a.dir.join(gate::BASELINE_FILE);
    if a.update_baseline || !a.config.is_default() || !path.exists() {
        return Ok(None);
    }
    Ok(Some(Baseline::load(&path)?))
}

/// Compares `runs` with the baseline `known` (or, with `--update-baseline`, writes it); the
/// number of regressions.
fn baseline(
    a: &RegressArgs,
    runs: &[gate::Seeded],
    known: Option<&Baseline>,
) -> anyhow::Result<usize> {
    let path = a.dir.join(gate::BASELINE_FILE);
    if a.update_baseline {
        if !a.config.is_default() {
            anyhow::bail!(
                "--update-baseline with --config {}; the baseline is of the default settings",
                a.config.label()
            );
        }
        let mut b = if path.exists() {
            Baseline::load(&path)?
        } else {
            Baseline::of(&[], a.seeds)
        };
        b.seeds = a.seeds;
        b.scenarios.extend(Baseline::of(runs, a.seeds).scenarios);
        write_baseline(&path, &b)?;
        println!(
            "\nbaseline written: {} ({} scenarios)",
            path.display(),
            b.scenarios.len()
        );
        return Ok(0);
    }
    if !a.config.is_default() {
        println!("\nregressions not checked: the baseline is of the default settings");
        return Ok(0);
    }
    let Some(b) = known else {
        println!(
            "\nregressions not checked: no {} (vts regress --update-baseline writes it)",
            path.display()
        );
        return Ok(0);
    };
    let absent: Vec<&str> = runs
        .iter()
        .filter(|r| !b.scenarios.contains_key(&r.name))
        .map(|r| r.name.as_str())
        .collect();
    if !absent.is_empty() {
        println!(
            "\nnot in the baseline (no regression check; vts regress --update-baseline adds them): {}",
            absent.join(", ")
        );
    }
    let found = gate::regressions(runs, b);
    if !found.is_empty() {
        println!(
            "\n| regression | metric | baseline mean (sd, n) | now (sd, n) |\n|---|---|---|---|"
        );
        for r in &found {
            println!(
                "| {} | {} | {:.3} ({:.3}, {}) | {:.3} ({:.3}, {}) |",
                r.scenario, r.key, r.was.mean, r.was.sd, r.was.n, r.now.mean, r.now.sd, r.now.n
            );
        }
    }
    Ok(found.len())
}

fn write_baseline(path: &Path, b: &Baseline) -> anyhow::Result<()> {
    let text = b.to_json();
    vts_camera::output::write_output_file(
        path,
        vts::output::Replace::Ours,
        gate::is_baseline,
        |tmp| {
            std::fs::write(tmp, &text).map_err(|source| vts::HarnessError::Io {
                path: tmp.into(),
                source,
            })
        },
    )
    .with_context(|| format!("writing {}", path.display()))
}

/// Runs the real-frame cases of `dir`: (cases run, cases failed).
fn regress_real(
    dir: &Path,
    settings: &vts::settings::Settings,
    only: Option<&str>,
) -> anyhow::Result<(usize, usize)> {
    let cases = vts::real::library(dir)?;
    let cases: Vec<_> = cases
        .into_iter()
        .filter(|(_, c)| only.is_none_or(|o| c.name.contains(o)))
        .collect();
    if cases.is_empty() {
        return Ok((0, 0));
    }
    println!(
        "\n| real case | frame | hands | found | false | missed | |\n|---|---|---|---|---|---|---|"
    );
    let (mut run, mut failed) = (0, 0);
    for (path, case) in &cases {
        let Some(loaded) = vts::real::load(path, case)? else {
            println!(
                "| {} | SKIPPED: {} is absent | | | | | |",
                case.name,
                case.folder.display()
            );
            continue;
        };
        let cfg = settings.over(&case.tracker_config(&settings.base())?)?;
        let score = loaded
            .score(cfg)
            .with_context(|| format!("real case {}", path.display()))?;
        run += 1;
        failed += (!score.passed()) as usize;
        for f in &score.frames {
            let ok = f.found == f.annotated && f.false_hands == 0;
            println!(
                "| {} | {} | {} | {} | {} | {} | {} |",
                score.name,
                f.frame,
                f.annotated,
                f.found,
                f.false_hands,
                f.missed,
                if ok { "ok" } else { "MISSED" }
            );
        }
        if score.touch_downs > 0 {
            println!(
                "| {} | all | touch-downs: {} (expected 0) | | | | MISSED |",
                score.name, score.touch_downs
            );
        }
    }
    Ok((run, failed))
}
