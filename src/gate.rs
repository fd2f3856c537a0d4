//! The statistical gate: every scenario of the library on several noise seeds, its
//! `[expect]` goals checked against the mean over the seeds (with its 95 % interval), and
//! each bounded metric compared with a reviewed baseline of earlier means.
//!
//! One run is one realisation of the sensor's noise: a bound checked on it passes or fails
//! with the draw. Here the noise of seed 0 is seeded by the scenario's own `seed` and that
//! of seed `j > 0` by a seed drawn from it (SplitMix64), so the seeds are the same on every
//! machine and a change that alters only the draws moves the means by their noise, not by
//! a whole realisation. The scene (the room's clutter included) is the scenario's, the
//! same under every seed, so the seeds share each frame's ray cast
//! ([`evaluate_noise_seeds`]); a sweep varies the scene.
//!
//! - A **goal** is met when the mean over the seeds meets its bound; the printed interval is
//!   the mean's two-sided 95 % Student-t interval over the seeds.
//! - A goal the baseline already misses (today's tracker is short of what the user needs) is
//!   listed as short and does not fail the gate; missing a goal the baseline meets does.
//! - A **regression** is a bounded metric whose mean moved the wrong way (by the bound's
//!   side) from the baseline's, by more than both the noise can explain (Welch's one-sided
//!   test at 1 %: the difference exceeds t₀.₉₉(ν)·√(s₁²/n₁ + s₂²/n₂)) and 2 % of the
//!   baseline's magnitude (smaller moves are not worth a red build).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::settings::Settings;
use serde::{Deserialize, Serialize};

use crate::bounds::Side;
use crate::evaluate::{evaluate_noise_seeds, ScenarioResult};
use crate::scenario::Scenario;
use crate::HarnessError;

/// Seeds a scenario runs on unless told otherwise.
pub const DEFAULT_SEEDS: usize = 3;

/// The file holding the baseline, in the library's folder.
pub const BASELINE_FILE: &str = "baseline.json";

/// Noise seed `j` of a scenario whose own seed is `seed` (`j = 0`: its own).
pub fn seed(seed: u64, j: usize) -> u64 {
    if j == 0 {
        return seed;
    }
    // SplitMix64 (Steele et al. 2014) of the seed and the index.
    let mut z = seed.wrapping_add((j as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    (z ^ (z >> 31)) >> 11
}

/// Mean, sample standard deviation and count of a metric over seeds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stat {
    /// Seeds where the metric is defined.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (0 for one seed).
    pub sd: f64,
}

impl Stat {
    /// Of the defined values; `None` when none is.
    pub fn of(values: &[Option<f64>]) -> Option<Self> {
        let v: Vec<f64> = values.iter().flatten().copied().collect();
        if v.is_empty() {
            return None;
        }
        let n = v.len();
        let mean = v.iter().sum::<f64>() / n as f64;
        let sd = if n > 1 {
            (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        Some(Self { n, mean, sd })
    }

    /// The mean's two-sided 95 % Student-t interval (the mean itself for one value).
    pub fn interval95(&self) -> (f64, f64) {
        if self.n < 2 {
            return (self.mean, self.mean);
        }
        let half = t_quantile(0.975, (self.n - 1) as f64) * self.sd / (self.n as f64).sqrt();
        (self.mean - half, self.mean + half)
    }
}

/// Student-t quantiles for 1–30 degrees of freedom (Fisher & Yates tables), then the
/// normal's; `p` is 0.975 or 0.99.
fn t_quantile(p: f64, df: f64) -> f64 {
    const Q975: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    // t(0.99, 11) = 2.718 is a table value, not Euler's number.
    #[allow(clippy::approx_constant)]
    const Q99: [f64; 30] = [
        31.821, 6.965, 4.541, 3.747, 3.365, 3.143, 2.998, 2.896, 2.821, 2.764, 2.718, 2.681, 2.650,
        2.624, 2.602, 2.583, 2.567, 2.552, 2.539, 2.528, 2.518, 2.508, 2.500, 2.492, 2.485, 2.479,
        2.473, 2.467, 2.462, 2.457,
    ];
    let (table, z) = if p > 0.98 {
        (&Q99, 2.326)
    } else {
        (&Q975, 1.960)
    };
    // Rounded down: the larger, safer quantile for a fractional Welch ν.
    let k = df.floor().max(1.0) as usize;
    table.get(k - 1).copied().unwrap_or(z)
}

/// One goal over the seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Goal {
    /// The `[expect]` key.
    pub key: &'static str,
    /// The metric it bounds (its name in the baseline).
    pub metric: &'static str,
    /// The bound.
    pub bound: f64,
    /// Which side it bounds.
    #[serde(skip)]
    pub side: Side,
    /// The value on each seed.
    pub values: Vec<Option<f64>>,
    /// Over the seeds where it is defined.
    pub stat: Option<Stat>,
    /// Whether the mean meets the bound (undefined on every seed: not met).
    pub met: bool,
}

/// A scenario on its seeds.
#[derive(Debug, Clone)]
pub struct Seeded {
    /// The scenario's name.
    pub name: String,
    /// The seeds run.
    pub seeds: Vec<u64>,
    /// One result a seed.
    pub results: Vec<ScenarioResult>,
    /// Its goals.
    pub goals: Vec<Goal>,
    /// Every metric of the table defined on some seed, by name, over the seeds.
    pub stats: BTreeMap<&'static str, Stat>,
}

/// Every metric of [`crate::metric::METRICS`] over `results` (one a seed), by name; a
/// metric undefined on every seed is left out.
pub fn stats(results: &[ScenarioResult]) -> BTreeMap<&'static str, Stat> {
    crate::metric::METRICS
        .iter()
        .filter_map(|m| {
            let values: Vec<Option<f64>> = results
                .iter()
                .map(|r| m.read(&r.metrics, r.interaction.as_ref()))
                .collect();
            Stat::of(&values).map(|s| (m.name, s))
        })
        .collect()
}

/// The goals of `sc` over `results` (one a seed).
pub fn goals(sc: &Scenario, results: &[ScenarioResult]) -> Vec<Goal> {
    sc.expect
        .bounds()
        .into_iter()
        .map(|(k, bound)| {
            let values: Vec<Option<f64>> = results
                .iter()
                .map(|r| k.measured(&r.metrics, r.interaction.as_ref()))
                .collect();
            let stat = Stat::of(&values);
            Goal {
                key: k.key,
                metric: k.metric(),
                bound,
                side: k.side,
                met: stat.is_some_and(|s| k.holds(bound, s.mean)),
                values,
                stat,
            }
        })
        .collect()
}

/// Runs each scenario of `lib` on `seeds` seeds with the tracker settings `settings`, on
/// `threads` workers (plain threads taking the longest scenarios first). A scenario that
/// cannot run is returned with its file.
pub fn run(
    lib: &[(PathBuf, Scenario)],
    settings: &Settings,
    seeds: usize,
    threads: usize,
) -> Result<Vec<Seeded>, Box<(PathBuf, HarnessError)>> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Mutex;
    // One job a scenario: its seeds share each frame's ray cast.
    let mut jobs: Vec<usize> = (0..lib.len()).collect();
    jobs.sort_by(|&a, &b| lib[b].1.duration_s.total_cmp(&lib[a].1.duration_s));
    type Slot = Option<Result<Vec<ScenarioResult>, HarnessError>>;
    let slots: Mutex<Vec<Slot>> = Mutex::new((0..lib.len()).map(|_| None).collect());
    let next = AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..threads.clamp(1, jobs.len().max(1)) {
            s.spawn(|| {
                while let Some(&i) = jobs.get(next.fetch_add(1, Ordering::Relaxed)) {
                    let sc = &lib[i].1;
                    let noise: Vec<u64> = (0..seeds).map(|j| seed(sc.seed, j)).collect();
                    let r = evaluate_noise_seeds(sc, settings, &noise);
                    slots.lock().unwrap_or_else(|e| e.into_inner())[i] = Some(r);
                }
            });
        }
    });
    let slots = slots.into_inner().unwrap_or_else(|e| e.into_inner());
    lib.iter()
        .zip(slots)
        .map(|((path, sc), r)| {
            // Every job fills its slot before the threads end.
            let results = r
                .unwrap_or(Err(HarnessError::Interrupted))
                .map_err(|e| Box::new((path.clone(), e)))?;
            Ok(Seeded {
                name: sc.name.clone(),
                seeds: (0..seeds).map(|j| seed(sc.seed, j)).collect(),
                goals: goals(sc, &results),
                stats: stats(&results),
                results,
            })
        })
        .collect()
}

/// Today's means of every metric, by scenario and metric name (bounded or not, so a goal
/// added later is judged against what the tracker did before it): the file
/// `vts regress --update-baseline` writes and a review reads in the diff.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Baseline {
    /// What the file is (`vts regress baseline`), so it is never taken for another file.
    pub vts_baseline: String,
    /// Seeds each scenario ran on.
    pub seeds: usize,
    /// By scenario name, by metric name ([`crate::metric::METRICS`]).
    pub scenarios: BTreeMap<String, BTreeMap<String, Stat>>,
}

/// The value of [`Baseline::vts_baseline`].
pub const BASELINE_KIND: &str = "vts regress baseline";

impl Baseline {
    /// The baseline of `runs`.
    pub fn of(runs: &[Seeded], seeds: usize) -> Self {
        let scenarios = runs
            .iter()
            .map(|r| {
                let stats = r.stats.iter().map(|(k, s)| (k.to_string(), *s)).collect();
                (r.name.clone(), stats)
            })
            .collect();
        Self {
            vts_baseline: BASELINE_KIND.into(),
            seeds,
            scenarios,
        }
    }

    /// Reads a baseline; the error names the file and what is wrong.
    pub fn load(path: &Path) -> Result<Self, HarnessError> {
        let text = crate::sweep::spec::read(path)?;
        let b: Self = serde_json::from_str(&text).map_err(|e| HarnessError::Scenario {
            path: path.display().to_string(),
            line: e.line(),
            column: e.column(),
            message: format!("{e}; expected a baseline written by vts regress --update-baseline"),
        })?;
        if b.vts_baseline != BASELINE_KIND {
            return Err(HarnessError::Scenario {
                path: path.display().to_string(),
                line: 1,
                column: 1,
                message: format!(
                    "vts_baseline = {:?}; expected {BASELINE_KIND:?}",
                    b.vts_baseline
                ),
            });
        }
        Ok(b)
    }

    /// The file's text (stable: sorted keys, one line a key).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default() + "\n"
    }
}

/// The first bytes of a baseline file.
pub fn is_baseline(head: &[u8]) -> bool {
    String::from_utf8_lossy(head).contains(BASELINE_KIND)
}

/// Whether `baseline` already misses the goal on `metric` (at `bound` on `side`) of
/// `scenario`: its mean is on the wrong side, or the metric was undefined on every seed
/// there (a bound on an undefined metric is missed: no touch matched, no latency).
pub fn short_in(baseline: &Baseline, scenario: &str, metric: &str, bound: f64, side: Side) -> bool {
    baseline
        .scenarios
        .get(scenario)
        .is_some_and(|m| match m.get(metric) {
            None => true,
            Some(s) => match side {
                Side::Min => s.mean < bound - 1e-9,
                Side::Max => s.mean > bound + 1e-9,
            },
        })
}

/// A bounded metric that got significantly worse than its baseline.
#[derive(Debug, Clone, PartialEq)]
pub struct Regression {
    /// The scenario.
    pub scenario: String,
    /// The `[expect]` key.
    pub key: &'static str,
    /// The baseline.
    pub was: Stat,
    /// Now.
    pub now: Stat,
}

/// Whether `now` is significantly worse than `was` for a metric bounded on `side`.
pub fn worse(side: Side, was: &Stat, now: &Stat) -> bool {
    let drop = match side {
        Side::Min => was.mean - now.mean,
        Side::Max => now.mean - was.mean,
    };
    let se = (was.sd.powi(2) / was.n as f64 + now.sd.powi(2) / now.n as f64).sqrt();
    let df = welch_df(was, now);
    drop > t_quantile(0.99, df) * se && drop > 0.02 * was.mean.abs() && drop > 1e-9
}

/// The Welch–Satterthwaite degrees of freedom.
fn welch_df(a: &Stat, b: &Stat) -> f64 {
    let (va, vb) = (a.sd.powi(2) / a.n as f64, b.sd.powi(2) / b.n as f64);
    let den = va.powi(2) / (a.n as f64 - 1.0).max(1.0) + vb.powi(2) / (b.n as f64 - 1.0).max(1.0);
    if den > 0.0 {
        (va + vb).powi(2) / den
    } else {
        (a.n + b.n).saturating_sub(2).max(1) as f64
    }
}

/// The regressions of `runs` against `baseline` (metrics the baseline lacks are new, not
/// regressions).
pub fn regressions(runs: &[Seeded], baseline: &Baseline) -> Vec<Regression> {
    let mut out = Vec::new();
    for r in runs {
        let Some(was) = baseline.scenarios.get(&r.name) else {
            continue;
        };
        for g in &r.goals {
            if let (Some(w), Some(n)) = (was.get(g.metric), g.stat) {
                if worse(g.side, w, &n) {
                    out.push(Regression {
                        scenario: r.name.clone(),
                        key: g.key,
                        was: *w,
                        now: n,
                    });
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stat(n: usize, mean: f64, sd: f64) -> Stat {
        Stat { n, mean, sd }
    }

    #[test]
    fn a_goal_is_short_in_the_baseline_when_its_mean_misses_or_it_was_undefined() {
        let mut metrics = BTreeMap::new();
        metrics.insert("recall".to_string(), stat(3, 0.8, 0.01));
        let mut scenarios = BTreeMap::new();
        scenarios.insert("s".to_string(), metrics);
        let b = Baseline {
            vts_baseline: BASELINE_KIND.into(),
            seeds: 3,
            scenarios,
        };
        assert!(short_in(&b, "s", "recall", 0.9, Side::Min));
        assert!(!short_in(&b, "s", "recall", 0.7, Side::Min));
        // Undefined on every baseline seed (absent): the baseline missed it too.
        assert!(short_in(&b, "s", "touch_latency_frames", 2.0, Side::Max));
        // A scenario the baseline never ran is not short: its goals are new.
        assert!(!short_in(&b, "new", "recall", 0.9, Side::Min));
    }

    #[test]
    fn the_interval_is_student_t() {
        // 1, 2, 3: mean 2, sd 1, t(0.975, 2) = 4.303 → 2 ± 2.484.
        let s = Stat::of(&[Some(1.0), None, Some(2.0), Some(3.0)]).expect("defined");
        assert_eq!((s.n, s.mean, s.sd), (3, 2.0, 1.0));
        let (lo, hi) = s.interval95();
        assert!((lo - (2.0 - 4.303 / 3f64.sqrt())).abs() < 1e-12 && (hi + lo - 4.0).abs() < 1e-12);
        assert_eq!(Stat::of(&[None]), None);
    }

    #[test]
    fn only_a_drop_beyond_the_noise_and_two_percent_is_a_regression() {
        let was = stat(3, 0.95, 0.01);
        // Within the noise of three seeds.
        assert!(!worse(Side::Min, &was, &stat(3, 0.93, 0.01)));
        // Far beyond it.
        assert!(worse(Side::Min, &was, &stat(3, 0.80, 0.01)));
        // Better is never a regression; a max-bounded metric is worse upwards.
        assert!(!worse(Side::Min, &was, &stat(3, 0.99, 0.0)));
        assert!(worse(Side::Max, &stat(3, 5.0, 0.1), &stat(3, 7.0, 0.1)));
        // Noise-free but tiny: under 2 % of the baseline.
        assert!(!worse(Side::Max, &stat(3, 5.0, 0.0), &stat(3, 5.05, 0.0)));
        assert!(worse(Side::Max, &stat(3, 5.0, 0.0), &stat(3, 5.2, 0.0)));
    }

    #[test]
    fn seeds_start_at_the_scenarios_own_and_differ() {
        assert_eq!(seed(7, 0), 7);
        let s: Vec<u64> = (0..5).map(|j| seed(7, j)).collect();
        for (i, a) in s.iter().enumerate() {
            assert!(s[..i].iter().all(|b| b != a));
        }
        assert!(
            s.iter().all(|&x| x < 1 << 53),
            "a TOML integer and an exact f64"
        );
    }

    #[test]
    fn a_baseline_reads_back_and_another_file_is_refused() {
        let mut b = Baseline {
            vts_baseline: BASELINE_KIND.into(),
            seeds: 3,
            ..Default::default()
        };
        b.scenarios
            .entry("tap".into())
            .or_default()
            .insert("recall".into(), stat(3, 0.9, 0.01));
        // Means a fast float parser reads back 1 ulp off (a rewritten baseline then
        // changed every scenario it kept).
        for (i, m) in [0.9934640522875817, 10.577570020257623, 0.9878048780487805]
            .into_iter()
            .enumerate()
        {
            b.scenarios
                .entry("tap".into())
                .or_default()
                .insert(format!("m{i}"), stat(3, m, 0.009297862649989575));
        }
        let dir = tempfile::tempdir().expect("tmp");
        let p = dir.path().join("baseline.json");
        std::fs::write(&p, b.to_json()).expect("write");
        assert_eq!(Baseline::load(&p).expect("load"), b);
        assert!(is_baseline(b.to_json().as_bytes()));
        std::fs::write(
            &p,
            "{\"vts_baseline\": \"x\", \"seeds\": 1, \"scenarios\": {}}",
        )
        .expect("write");
        let e = Baseline::load(&p).expect_err("refused").to_string();
        assert!(e.contains("baseline.json") && e.contains("\"x\""), "{e}");
    }
}
