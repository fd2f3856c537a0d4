//! A sweep's summary: per metric the mean and the median over the runs with 95 %
//! bootstrap intervals, and per `[expect]` bound of the base scenario the share of runs
//! that meet it with its 95 % Wilson interval.
//!
//! The run is the unit of independence: frames of one run share a person, a motion and a
//! noise stream, so counts pooled over frames would claim far more certainty than the
//! runs give. A metric's interval is therefore a bootstrap over runs (percentile method,
//! 2,000 resamples, drawn from the sweep's seed so the summary is the same bytes on every
//! machine), and a goal's share of runs is a proportion of independent trials, for which
//! the Wilson score interval (Wilson 1927) keeps its coverage at 0 and 1 where the normal
//! approximation collapses.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::metric::METRICS;

use super::table::{Cell, Table};

/// Bootstrap resamples.
pub const RESAMPLES: usize = 2000;
/// z for a two-sided 95 % interval.
const Z95: f64 = 1.959_963_984_540_054;

/// An estimate with its 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// The estimate.
    pub value: f64,
    /// Lower end.
    pub low: f64,
    /// Upper end.
    pub high: f64,
}

/// One metric over the runs where it is defined.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricSummary {
    /// The metric.
    pub name: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// Runs where it is defined.
    pub n: usize,
    /// Mean with its bootstrap interval.
    pub mean: Option<Interval>,
    /// Median with its bootstrap interval.
    pub median: Option<Interval>,
}

/// One goal (an `[expect]` bound) over the runs.
#[derive(Debug, Clone, PartialEq)]
pub struct GoalSummary {
    /// The key.
    pub key: &'static str,
    /// The bound.
    pub bound: f64,
    /// Runs that meet it (an undefined value does not).
    pub met: usize,
    /// Runs that ran (failed runs are left out).
    pub runs: usize,
    /// Share of runs meeting it, with its Wilson interval.
    pub share: Interval,
}

/// The whole summary.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Runs in the table.
    pub runs: usize,
    /// Runs that failed (an error instead of metrics).
    pub failed: usize,
    /// Per metric.
    pub metrics: Vec<MetricSummary>,
    /// Per goal.
    pub goals: Vec<GoalSummary>,
}

/// The Wilson score interval of `k` successes in `n` trials (95 %).
pub fn wilson(k: usize, n: usize) -> Interval {
    if n == 0 {
        return Interval {
            value: f64::NAN,
            low: 0.0,
            high: 1.0,
        };
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = Z95 * Z95;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z95 / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    Interval {
        value: p,
        low: (centre - half).max(0.0),
        high: (centre + half).min(1.0),
    }
}

fn median_of(v: &mut [f64]) -> f64 {
    let n = v.len();
    let (_, hi, _) = v.select_nth_unstable_by(n / 2, f64::total_cmp);
    let hi = *hi;
    if n % 2 == 1 {
        hi
    } else {
        let lo = v[..n / 2].iter().copied().fold(f64::MIN, f64::max);
        (lo + hi) / 2.0
    }
}

fn mean_of(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// The estimate of `stat` on `v` and its 95 % percentile-bootstrap interval.
pub fn bootstrap(v: &[f64], stat: fn(&mut [f64]) -> f64, rng: &mut ChaCha8Rng) -> Interval {
    let value = stat(&mut v.to_vec());
    let mut sample = vec![0.0; v.len()];
    let mut stats: Vec<f64> = (0..RESAMPLES)
        .map(|_| {
            for s in sample.iter_mut() {
                *s = v[rng.random_range(0..v.len())];
            }
            stat(&mut sample)
        })
        .collect();
    stats.sort_by(f64::total_cmp);
    let at = |q: f64| stats[((q * RESAMPLES as f64) as usize).min(RESAMPLES - 1)];
    Interval {
        value,
        low: at(0.025),
        high: at(0.975),
    }
}

/// Summarises `table` against `goals` (the base scenario's bounds), with bootstrap draws
/// from `seed`.
pub fn summarise(
    table: &Table,
    goals: &[(&'static crate::bounds::Key, f64)],
    seed: u64,
) -> Summary {
    let col = |name: &str| table.columns.iter().position(|c| c.name == name);
    let error = col(super::table::ERROR).expect("every table has an error column");
    let ran: Vec<&Vec<Cell>> = table
        .rows
        .iter()
        .filter(|r| r[error] == Cell::Null)
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5355_4d4d);
    let values = |name: &str| -> Vec<Option<f64>> {
        let i = col(name).expect("every metric has a column");
        ran.iter().map(|r| r[i].number()).collect()
    };
    let metrics = METRICS
        .iter()
        .map(|m| {
            let v: Vec<f64> = values(m.name).into_iter().flatten().collect();
            let (mean, median) = if v.is_empty() {
                (None, None)
            } else {
                (
                    Some(bootstrap(&v, |s| mean_of(s), &mut rng)),
                    Some(bootstrap(&v, median_of, &mut rng)),
                )
            };
            MetricSummary {
                name: m.name,
                unit: m.unit,
                n: v.len(),
                mean,
                median,
            }
        })
        .collect();
    let goals = goals
        .iter()
        .map(|&(k, bound)| {
            let met = values(k.of.name)
                .into_iter()
                .filter(|v| v.is_some_and(|v| k.holds(bound, v)))
                .count();
            GoalSummary {
                key: k.key,
                bound,
                met,
                runs: ran.len(),
                share: wilson(met, ran.len()),
            }
        })
        .collect();
    Summary {
        runs: table.rows.len(),
        failed: table.rows.len() - ran.len(),
        metrics,
        goals,
    }
}

fn num(v: f64) -> String {
    if v.is_nan() {
        "—".into()
    } else {
        format!("{v:.4}")
    }
}

impl Summary {
    /// The summary as Markdown tables.
    pub fn to_markdown(&self, title: &str) -> String {
        let mut s = format!(
            "# Sweep {title}: {} runs, {} failed\n\nMean and median over the runs where the \
             metric is defined, each with a 95 % bootstrap interval over runs \
             ({RESAMPLES} resamples).\n\n| metric | unit | runs | mean | 95 % | median | 95 % |\n\
             |---|---|---|---|---|---|---|\n",
            self.runs, self.failed
        );
        for m in &self.metrics {
            let iv = |i: Option<Interval>| {
                i.map_or(("—".into(), "—".into()), |i| {
                    (num(i.value), format!("{} – {}", num(i.low), num(i.high)))
                })
            };
            let ((mean, mean_ci), (median, median_ci)) = (iv(m.mean), iv(m.median));
            s += &format!(
                "| {} | {} | {} | {mean} | {mean_ci} | {median} | {median_ci} |\n",
                m.name, m.unit, m.n
            );
        }
        if !self.goals.is_empty() {
            s += "\nThe base scenario's `[expect]` bounds as goals: the share of runs that meet \
                  each, with its 95 % Wilson interval.\n\n| goal | bound | runs met | share | 95 % |\n\
                  |---|---|---|---|---|\n";
            for g in &self.goals {
                s += &format!(
                    "| {} | {} | {} / {} | {} | {} – {} |\n",
                    g.key,
                    g.bound,
                    g.met,
                    g.runs,
                    num(g.share.value),
                    num(g.share.low),
                    num(g.share.high)
                );
            }
        }
        s
    }

    /// The metric rows as CSV (`metric,unit,runs,mean,mean_low,mean_high,median,…`).
    pub fn to_csv(&self) -> String {
        let mut s = String::from(
            "metric,unit,runs,mean,mean_low,mean_high,median,median_low,median_high\n",
        );
        let f = |i: Option<Interval>| {
            i.map_or(",,".to_string(), |i| {
                format!("{:?},{:?},{:?}", i.value, i.low, i.high)
            })
        };
        for m in &self.metrics {
            s += &format!(
                "{},\"{}\",{},{},{}\n",
                m.name,
                m.unit,
                m.n,
                f(m.mean),
                f(m.median)
            );
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_the_published_example() {
        // Newcombe (1998), Statistics in Medicine 17:857, table I: 81/263 → 0.2553–0.3662;
        // 0/10 → 0–0.2775; 10/10 → 0.7225–1.
        let close = |a: f64, b: f64| (a - b).abs() < 5e-5;
        let i = wilson(81, 263);
        assert!(close(i.low, 0.2553) && close(i.high, 0.3662), "{i:?}");
        let i = wilson(0, 10);
        assert!(close(i.low, 0.0) && close(i.high, 0.2775), "{i:?}");
        let i = wilson(10, 10);
        assert!(close(i.low, 0.7225) && close(i.high, 1.0), "{i:?}");
    }

    #[test]
    fn the_bootstrap_interval_of_a_mean_is_near_the_normal_one() {
        // 400 draws of a uniform(0, 1): the mean's standard error is 1/sqrt(12·400).
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let v: Vec<f64> = (0..400).map(|_| rng.random::<f64>()).collect();
        let i = bootstrap(&v, |s| mean_of(s), &mut rng);
        let half = Z95 / (12.0f64 * 400.0).sqrt();
        let width = (i.high - i.low) / 2.0;
        assert!((width / half - 1.0).abs() < 0.15, "{width} against {half}");
        assert!(i.low < i.value && i.value < i.high);
    }

    #[test]
    fn the_median_is_the_middle() {
        assert_eq!(median_of(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median_of(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
    }
}
