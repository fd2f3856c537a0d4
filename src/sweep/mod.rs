//! `vts sweep`: the tracker over a population of users and setups instead of one run.
//!
//! A [sweep file](spec) names a base scenario and distributions over its parameters; each
//! run draws a scenario, simulates, tracks and scores it. The runs are independent, so they
//! run in parallel on one machine (a worker a core) and split into [shards](Shard) across machines:
//! shard `i` of `n` runs the `i`-th of `n` contiguous blocks of runs and writes only its
//! part; [`merge`] joins the parts into exactly (byte for byte) what an unsharded run writes.
//!
//! An unsharded sweep (or a merge) writes, whole or not at all:
//!
//! ```text
//! OUT/
//!   sweep.toml, base.toml   the sweep file and its base scenario, as run
//!   runs.csv, runs.parquet  one row a run: run, noise_seed, the parameters, every metric, error
//!   summary.md, summary.csv mean and median per metric with 95 % intervals; goals met
//!   plots/                  each key metric against each parameter
//! ```
//!
//! A shard writes `OUT/shard-IIII-of-NNNN/` with `sweep.toml`, `base.toml`, `runs.csv` and
//! `shard.txt`.

pub mod path;
pub mod plot;
pub mod spec;
pub mod summary;
pub mod table;

use std::path::{Path, PathBuf};

use crate::settings::Settings;
use vts_camera::output::{Replace, StagedDir};

use crate::metric::METRICS;
use crate::output::Writing;
use crate::HarnessError;

use spec::read;
pub use spec::Sweep;
use table::{Cell, Table};

/// Which block of a sweep's runs this process runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0-based index.
    pub index: u64,
    /// How many shards there are.
    pub count: u64,
}

impl Shard {
    /// The runs of this shard among `runs`: the `index`-th of `count` contiguous blocks.
    pub fn runs(&self, runs: u64) -> std::ops::Range<u64> {
        let at = |i: u64| (runs as u128 * i as u128 / self.count as u128) as u64;
        at(self.index)..at(self.index + 1)
    }

    /// Parses `i/n`.
    pub fn parse(text: &str) -> Result<Self, HarnessError> {
        let bad = |message: &str| HarnessError::Usage {
            what: "--shard",
            value: text.into(),
            message: message.into(),
        };
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| bad("expected i/n, e.g. 0/4"))?;
        let (i, n) = (
            i.trim()
                .parse::<u64>()
                .map_err(|_| bad("i is not a whole number"))?,
            n.trim()
                .parse::<u64>()
                .map_err(|_| bad("n is not a whole number"))?,
        );
        Self::new(i, n).map_err(|m| bad(&m))
    }

    fn new(index: u64, count: u64) -> Result<Self, String> {
        if count == 0 || index >= count {
            return Err(format!("shard {index} of {count}; expected 0 <= i < n"));
        }
        Ok(Self { index, count })
    }

    /// The shard to run: `--shard i/n` when given; else from a Slurm job array
    /// (`SLURM_ARRAY_TASK_ID` less `SLURM_ARRAY_TASK_MIN`, over `SLURM_ARRAY_TASK_STEP`, of
    /// `SLURM_ARRAY_TASK_COUNT`, or of `--shards n`); else from a Kubernetes Indexed Job
    /// (`JOB_COMPLETION_INDEX` of `--shards n`). `None`: the whole sweep.
    pub fn resolve(
        shard: Option<Shard>,
        shards: Option<u64>,
        env: &dyn Fn(&str) -> Option<String>,
    ) -> Result<Option<Self>, HarnessError> {
        if let Some(s) = shard {
            return Ok(Some(s));
        }
        let var = |name: &'static str| -> Result<Option<u64>, HarnessError> {
            env(name)
                .map(|v| {
                    v.trim().parse::<u64>().map_err(|_| HarnessError::Usage {
                        what: name,
                        value: v.clone(),
                        message: "expected a whole number ≥ 0".into(),
                    })
                })
                .transpose()
        };
        let usage = |what: &'static str, value: String, message: String| HarnessError::Usage {
            what,
            value,
            message,
        };
        if let Some(id) = var("SLURM_ARRAY_TASK_ID")? {
            let min = var("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let step = var("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
            let count = match (shards, var("SLURM_ARRAY_TASK_COUNT")?) {
                (Some(n), _) | (None, Some(n)) => n,
                (None, None) => {
                    return Err(usage(
                        "SLURM_ARRAY_TASK_COUNT",
                        String::new(),
                        "unset; expected the array's task count, or give --shards n".into(),
                    ))
                }
            };
            if id < min || (id - min) % step != 0 {
                return Err(usage(
                    "SLURM_ARRAY_TASK_ID",
                    id.to_string(),
                    format!("not a task of the array from {min} in steps of {step}"),
                ));
            }
            let s = Self::new((id - min) / step, count)
                .map_err(|m| usage("SLURM_ARRAY_TASK_ID", id.to_string(), m))?;
            return Ok(Some(s));
        }
        if let Some(i) = var("JOB_COMPLETION_INDEX")? {
            let n = shards.ok_or_else(|| {
                usage(
                    "JOB_COMPLETION_INDEX",
                    i.to_string(),
                    "set, but --shards n is not given (the Job's completions)".into(),
                )
            })?;
            let s = Self::new(i, n).map_err(|m| usage("JOB_COMPLETION_INDEX", i.to_string(), m))?;
            return Ok(Some(s));
        }
        match shards {
            Some(n) => Err(usage(
                "--shards",
                n.to_string(),
                "given without a shard index; expected --shard i/n, or SLURM_ARRAY_TASK_ID or \
                 JOB_COMPLETION_INDEX in the environment"
                    .into(),
            )),
            None => Ok(None),
        }
    }

    /// The shard's folder under a sweep's `--out`.
    pub fn folder(&self) -> String {
        format!("shard-{:04}-of-{:04}", self.index, self.count)
    }
}

/// What a sweep (or a shard of one) did.
#[derive(Debug)]
pub struct SweepSummary {
    /// The folder written.
    pub out: PathBuf,
    /// Runs made.
    pub runs: u64,
    /// Runs that failed (their error is in the table).
    pub failed: u64,
    /// The summary (not for a shard).
    pub summary: Option<summary::Summary>,
    /// Why the plots were not written, if they were not.
    pub note: Option<String>,
}

/// One run's row: drawn, simulated, tracked and scored (a run that fails has its error in
/// the row instead of metrics).
fn one_run(sweep: &Sweep, settings: &Settings, k: u64) -> Result<Vec<Cell>, HarnessError> {
    let (values, sc) = sweep.draw(k)?;
    Ok(match crate::evaluate::evaluate(&sc, settings) {
        Ok(r) => {
            let m: Vec<Option<f64>> = METRICS
                .iter()
                .map(|m| m.read(&r.metrics, r.interaction.as_ref()))
                .collect();
            table::row(k, sc.seed, &values, Some(&m), None)
        }
        Err(e) => table::row(k, sc.seed, &values, None, Some(&e.to_string())),
    })
}

/// Runs `runs` of `sweep` on `threads` workers (0: one per core), calling `progress` after
/// each; the rows in run order.
///
/// Plain threads pulling run indices, not a rayon pool: each run's simulator waits on its
/// own pool, and a rayon worker that waits steals more runs onto its stack.
fn run_all(
    sweep: &Sweep,
    settings: &Settings,
    runs: std::ops::Range<u64>,
    threads: usize,
    writing: Writing,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Vec<Cell>>, HarnessError> {
    use std::sync::atomic::{AtomicU64, Ordering};
    use std::sync::Mutex;
    let n = (runs.end - runs.start) as usize;
    let threads = crate::workers(threads);
    let next = AtomicU64::new(runs.start);
    type Slot = Option<Result<Vec<Cell>, HarnessError>>;
    let slots: Mutex<Vec<Slot>> = Mutex::new((0..n).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..threads.min(n).max(1) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= runs.end || writing.check_stop().is_err() {
                    break;
                }
                let row = one_run(sweep, settings, k);
                slots.lock().unwrap_or_else(|e| e.into_inner())[(k - runs.start) as usize] =
                    Some(row);
                progress();
            });
        }
    });
    writing.check_stop()?;
    slots
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .into_iter()
        .map(|r| r.unwrap_or(Err(HarnessError::Interrupted)))
        .collect()
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), HarnessError> {
    std::fs::write(path, bytes).map_err(|source| HarnessError::Io {
        path: path.into(),
        source,
    })
}

fn copies(dir: &Path, sweep: &Sweep) -> Result<(), HarnessError> {
    write(&dir.join("sweep.toml"), sweep.text.as_bytes())?;
    write(&dir.join("base.toml"), sweep.base_text.as_bytes())
}

/// Runs `sweep` (or its `shard`) with the tracker settings `settings` on `threads` workers (0:
/// one per core) and writes its folder (see the module's doc) at `out`.
pub fn run(
    sweep: &Sweep,
    settings: &Settings,
    shard: Option<Shard>,
    out: &Path,
    threads: usize,
    writing: Writing,
    progress: &(dyn Fn() + Sync),
) -> Result<SweepSummary, HarnessError> {
    let runs = shard.map_or(0..sweep.runs, |s| s.runs(sweep.runs));
    sweep.check_runs(runs.clone())?;
    let target = match shard {
        Some(s) => {
            std::fs::create_dir_all(out).map_err(|source| HarnessError::Io {
                path: out.into(),
                source,
            })?;
            out.join(s.folder())
        }
        None => out.to_path_buf(),
    };
    let dir = StagedDir::create(&target, writing.replace)?;
    let rows = run_all(sweep, settings, runs.clone(), threads, writing, progress)?;
    let table = Table {
        columns: table::columns(sweep),
        rows,
    };
    let failed = table.failed();
    let (summary, note) = match shard {
        Some(s) => {
            copies(dir.path(), sweep)?;
            write(&dir.path().join("runs.csv"), table.to_csv().as_bytes())?;
            let about = format!(
                "shard {} of {}: runs {} to {} of {}\n",
                s.index, s.count, runs.start, runs.end, sweep.runs
            );
            write(&dir.path().join("shard.txt"), about.as_bytes())?;
            (None, None)
        }
        None => {
            let (s, note) = write_whole(dir.path(), sweep, &table)?;
            (Some(s), note)
        }
    };
    writing.check_stop()?;
    let out = dir.commit()?;
    Ok(SweepSummary {
        out,
        runs: runs.end - runs.start,
        failed,
        summary,
        note,
    })
}

/// Writes an unsharded sweep's files for `table` into `dir`.
fn write_whole(
    dir: &Path,
    sweep: &Sweep,
    table: &Table,
) -> Result<(summary::Summary, Option<String>), HarnessError> {
    copies(dir, sweep)?;
    write(&dir.join("runs.csv"), table.to_csv().as_bytes())?;
    let parquet = table.to_parquet().map_err(|e| HarnessError::Io {
        path: dir.join("runs.parquet"),
        source: std::io::Error::other(e),
    })?;
    write(&dir.join("runs.parquet"), &parquet)?;
    let s = summary::summarise(table, &sweep.base_scenario.expect.bounds(), sweep.seed);
    write(
        &dir.join("summary.md"),
        s.to_markdown(&sweep.name).as_bytes(),
    )?;
    write(&dir.join("summary.csv"), s.to_csv().as_bytes())?;
    let note = match plot::write_plots(&dir.join("plots"), table, &sweep.params)? {
        Some(_) => None,
        None => Some("plots skipped: no TrueType font (fonts-dejavu-core, or VTS_FONT)".into()),
    };
    Ok((s, note))
}

/// The shard folders `paths` name: each is a shard's folder, or a folder holding them.
fn shard_folders(paths: &[PathBuf]) -> Result<Vec<PathBuf>, HarnessError> {
    let mut found = Vec::new();
    for p in paths {
        if p.join("shard.txt").is_file() {
            found.push(p.clone());
            continue;
        }
        let entries = std::fs::read_dir(p).map_err(|source| HarnessError::Io {
            path: p.clone(),
            source,
        })?;
        let mut inner: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|d| {
                d.file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with("shard-"))
                    && d.join("shard.txt").is_file()
            })
            .collect();
        if inner.is_empty() {
            return Err(HarnessError::MissingData {
                path: p.clone(),
                message: "neither a shard's folder (with shard.txt) nor a folder holding \
                          shard-*-of-* folders"
                    .into(),
            });
        }
        inner.sort();
        found.extend(inner);
    }
    Ok(found)
}

/// Joins the shard parts under `paths` into the folder an unsharded run of their sweep
/// writes, at `out`. Refused, writing nothing, when the parts are of different sweeps, a
/// shard is missing or twice, or a part's table does not hold exactly its runs.
pub fn merge(
    paths: &[PathBuf],
    out: &Path,
    replace: Replace,
) -> Result<SweepSummary, HarnessError> {
    let folders = shard_folders(paths)?;
    let first = &folders[0];
    let sweep = Sweep::from_copies(first)?;
    let bad = |path: &Path, message: String| HarnessError::Sweep {
        path: path.into(),
        at: "merge".into(),
        message,
    };
    let mut parts: Vec<(Shard, Table, &PathBuf)> = Vec::new();
    for f in &folders {
        if read(&f.join("sweep.toml"))? != sweep.text
            || read(&f.join("base.toml"))? != sweep.base_text
        {
            return Err(bad(
                f,
                format!("a part of another sweep than {}", first.display()),
            ));
        }
        let about = read(&f.join("shard.txt"))?;
        let shard = parse_about(&about).ok_or_else(|| {
            bad(
                &f.join("shard.txt"),
                format!("{:?}; expected \"shard i of n: …\"", about.trim()),
            )
        })?;
        let csv = f.join("runs.csv");
        let t = Table::from_csv(&read(&csv)?, table::columns(&sweep)).map_err(|m| bad(&csv, m))?;
        let want: Vec<i64> = shard.runs(sweep.runs).map(|k| k as i64).collect();
        let got: Vec<i64> = t
            .rows
            .iter()
            .map(|r| r[0].number().unwrap_or(-1.0) as i64)
            .collect();
        if got != want {
            return Err(bad(
                &csv,
                format!(
                    "holds runs {:?}…; expected exactly runs {:?} of shard {} of {}",
                    got.iter().take(3).collect::<Vec<_>>(),
                    shard.runs(sweep.runs),
                    shard.index,
                    shard.count
                ),
            ));
        }
        if let Some((_, _, other)) = parts.iter().find(|(s, _, _)| *s == shard) {
            return Err(bad(
                f,
                format!(
                    "shard {} of {} twice (also {})",
                    shard.index,
                    shard.count,
                    other.display()
                ),
            ));
        }
        parts.push((shard, t, f));
    }
    let count = parts[0].0.count;
    if let Some((s, _, f)) = parts.iter().find(|(s, _, _)| s.count != count) {
        return Err(bad(
            f,
            format!(
                "shard {} of {}; the others are of {count}",
                s.index, s.count
            ),
        ));
    }
    parts.sort_by_key(|(s, _, _)| s.index);
    if parts.len() as u64 != count {
        let missing: Vec<u64> = (0..count)
            .filter(|i| !parts.iter().any(|(s, _, _)| s.index == *i))
            .collect();
        return Err(bad(
            first,
            format!("shards {missing:?} of {count} are missing; expected all {count}"),
        ));
    }
    let mut rows = Vec::with_capacity(sweep.runs as usize);
    for (_, t, _) in parts {
        rows.extend(t.rows);
    }
    let table = Table {
        columns: table::columns(&sweep),
        rows,
    };
    let failed = table.failed();
    let dir = StagedDir::create(out, replace)?;
    let (s, note) = write_whole(dir.path(), &sweep, &table)?;
    let out = dir.commit()?;
    Ok(SweepSummary {
        out,
        runs: sweep.runs,
        failed,
        summary: Some(s),
        note,
    })
}

fn parse_about(text: &str) -> Option<Shard> {
    let rest = text.strip_prefix("shard ")?;
    let (i, rest) = rest.split_once(" of ")?;
    let (n, _) = rest.split_once(':')?;
    Shard::new(i.parse().ok()?, n.parse().ok()?).ok()
}
