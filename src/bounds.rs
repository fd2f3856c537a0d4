//! The `[expect]` keys: one table that parsing, validation, the checks and the printers
//! all read.
//!
//! A key is a metric's name with `_min` or `_max` (which side it bounds). [`KEYS`] follows
//! from the metrics table ([`crate::metric`]), whose rows say which sides may be bounded,
//! the unit, the range a bound may take, whether it needs the scenario's `[interaction]`,
//! and how to read the measured value from the score. Bounding a metric is `.bounded(…)` on
//! its row and a line in `scenarios/README.md` (a test holds the two together).

use std::collections::BTreeMap;
use std::sync::LazyLock;

use serde::{Deserialize, Serialize};

use crate::interact::InteractionScore;
use crate::metric::{self, Kind, Metric};
use crate::score::Metrics;

pub use crate::metric::Side;

/// What a bound may be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Range {
    /// A fraction, 0 to 1.
    Fraction,
    /// Any finite value ≥ 0.
    NonNegative,
}

/// One `[expect]` key: a bound on one side of a metric ([`crate::metric`]).
#[derive(Debug, Clone, Copy)]
pub struct Key {
    /// The key as written in `[expect]`: the metric's name with `_min` or `_max`.
    pub key: &'static str,
    /// Which side it bounds.
    pub side: Side,
    /// The metric it bounds.
    pub of: &'static Metric,
}

impl Key {
    /// The measured value this key bounds.
    pub fn measured(&self, m: &Metrics, interaction: Option<&InteractionScore>) -> Option<f64> {
        self.of.read(m, interaction)
    }

    /// The metric's name (the key without `_min` / `_max`).
    pub fn metric(&self) -> &'static str {
        self.of.name
    }

    /// What a bound may be: a fraction bounds a fraction, anything else is ≥ 0.
    pub fn range(&self) -> Range {
        match self.of.kind {
            Kind::Fraction => Range::Fraction,
            Kind::Count | Kind::Value => Range::NonNegative,
        }
    }

    /// Whether `measured` meets `bound` (within 1e-9 for rounding in the printed bounds).
    pub fn holds(&self, bound: f64, measured: f64) -> bool {
        match self.side {
            Side::Min => measured >= bound - 1e-9,
            Side::Max => measured <= bound + 1e-9,
        }
    }
}

/// Every `[expect]` key, in the order checks are made and printed: each metric of
/// [`metric::METRICS`] on each side its row allows.
pub static KEYS: LazyLock<Vec<Key>> = LazyLock::new(|| {
    metric::METRICS
        .iter()
        .flat_map(|&of| {
            of.bounds.iter().map(move |&side| {
                let suffix = match side {
                    Side::Min => "_min",
                    Side::Max => "_max",
                };
                // Built once per process: the keys live as long as the table.
                let key: &'static str = Box::leak(format!("{}{suffix}", of.name).into_boxed_str());
                Key { key, side, of }
            })
        })
        .collect()
});

/// The row of `key`, if it is one.
pub fn lookup(key: &str) -> Option<&'static Key> {
    KEYS.iter().find(|k| k.key == key)
}

/// A scenario's `[expect]` table: bounds by key (see [`KEYS`]); absent keys are not
/// checked. Read as written; [`Expect::unknown_key`] says which key is not one.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Expect {
    bounds: BTreeMap<String, f64>,
}

impl Expect {
    /// An `[expect]` table of `bounds` (key, bound), as if written in a scenario.
    pub fn from_pairs<'a>(bounds: impl IntoIterator<Item = (&'a str, f64)>) -> Self {
        Self {
            bounds: bounds.into_iter().map(|(k, v)| (k.to_owned(), v)).collect(),
        }
    }

    /// The first key that is not an `[expect]` key, with the nearest one there is.
    pub fn unknown_key(&self) -> Option<(&str, &'static str)> {
        let k = self.bounds.keys().find(|k| lookup(k).is_none())?;
        let nearest = KEYS
            .iter()
            .min_by_key(|c| edit_distance(k, c.key))
            .map_or("", |c| c.key);
        Some((k, nearest))
    }

    /// The bounds present, in [`KEYS`] order (keys that are not one are left out).
    pub fn bounds(&self) -> Vec<(&'static Key, f64)> {
        KEYS.iter()
            .filter_map(|k| self.bounds.get(k.key).map(|&v| (k, v)))
            .collect()
    }
}

/// Levenshtein distance, for "did you mean".
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let up = row[j + 1];
            row[j + 1] = (diag + (ca != cb) as usize).min(up + 1).min(row[j] + 1);
            diag = up;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_unique_and_name_their_side() {
        for (i, k) in KEYS.iter().enumerate() {
            assert!(KEYS[..i].iter().all(|o| o.key != k.key), "{} twice", k.key);
            let suffix = match k.side {
                Side::Min => "_min",
                Side::Max => "_max",
            };
            assert_eq!(
                k.key,
                format!("{}{suffix}", k.of.name),
                "a key is its metric's name and the side it bounds"
            );
        }
    }

    #[test]
    fn the_scenario_readme_documents_every_key() {
        let readme = include_str!("../scenarios/README.md");
        for k in KEYS.iter() {
            assert!(
                readme.contains(&format!("`{}`", k.key)),
                "scenarios/README.md lacks `{}`",
                k.key
            );
        }
    }

    #[test]
    fn a_misspelt_key_is_named_with_the_nearest_one() {
        let e = Expect::from_pairs([("recal_min", 0.5), ("recall_min", 0.9)]);
        assert_eq!(e.unknown_key(), Some(("recal_min", "recall_min")));
        assert_eq!(e.bounds().len(), 1);
        assert_eq!(e.bounds()[0].0.key, "recall_min");
    }

    #[test]
    fn the_side_decides_what_holds() {
        let min = lookup("recall_min").expect("key");
        let max = lookup("jitter_px_max").expect("key");
        assert!(min.holds(0.9, 0.9) && min.holds(0.9, 1.0) && !min.holds(0.9, 0.89));
        assert!(max.holds(2.0, 2.0) && max.holds(2.0, 1.0) && !max.holds(2.0, 2.1));
        assert_eq!(max.metric(), "jitter_px");
    }
}
