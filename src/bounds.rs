//! The `[expect]` keys: one table that parsing, validation, the checks and the printers
//! all read.
//!
//! A key is a metric's name with `_min` or `_max` (which side it bounds). Each row of
//! [`KEYS`] says what the key bounds, its unit, the range a bound may take, whether it
//! needs the scenario's `[interaction]`, and how to read the measured value from the score.
//! Adding a bound is one row here and a line in `scenarios/README.md` (a test holds the two
//! together).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::interact::InteractionScore;
use crate::score::Metrics;

/// Which side of the measured value a bound holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The measured value must be at least the bound.
    Min,
    /// At most the bound.
    Max,
}

/// What a bound may be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Range {
    /// A fraction, 0 to 1.
    Fraction,
    /// Any finite value ≥ 0.
    NonNegative,
}

/// Reads a key's measured value; `None` when the metric is undefined (no touches, say).
type Read = fn(&Metrics, Option<&InteractionScore>) -> Option<f64>;

/// One `[expect]` key.
#[derive(Debug, Clone, Copy)]
pub struct Key {
    /// The key as written in `[expect]`.
    pub key: &'static str,
    /// Which side it bounds.
    pub side: Side,
    /// What a bound may be.
    pub range: Range,
    /// Unit of the bound and the measured value (empty: none).
    pub unit: &'static str,
    /// Whether it bounds the tracker-driven interaction run (needs `[interaction]`).
    pub interaction: bool,
    /// What it bounds, for a reader.
    pub doc: &'static str,
    read: Read,
}

impl Key {
    /// The measured value this key bounds.
    pub fn measured(&self, m: &Metrics, interaction: Option<&InteractionScore>) -> Option<f64> {
        (self.read)(m, interaction)
    }

    /// The metric's name (the key without `_min` / `_max`).
    pub fn metric(&self) -> &'static str {
        self.key
            .strip_suffix("_min")
            .or_else(|| self.key.strip_suffix("_max"))
            .unwrap_or(self.key)
    }

    /// Whether `measured` meets `bound` (within 1e-9 for rounding in the printed bounds).
    pub fn holds(&self, bound: f64, measured: f64) -> bool {
        match self.side {
            Side::Min => measured >= bound - 1e-9,
            Side::Max => measured <= bound + 1e-9,
        }
    }
}

/// A key on the tracking score.
const fn key(
    key: &'static str,
    side: Side,
    range: Range,
    unit: &'static str,
    doc: &'static str,
    read: Read,
) -> Key {
    Key {
        key,
        side,
        range,
        unit,
        interaction: false,
        doc,
        read,
    }
}

/// A key on the tracker-driven interaction run (any bound ≥ 0; needs `[interaction]`).
const fn interaction(
    key: &'static str,
    side: Side,
    unit: &'static str,
    doc: &'static str,
    read: Read,
) -> Key {
    Key {
        interaction: true,
        ..self::key(key, side, Range::NonNegative, unit, doc, read)
    }
}

use Range::{Fraction, NonNegative};
use Side::{Max, Min};

/// Every `[expect]` key, in the order checks are made and printed.
pub static KEYS: &[Key] = &[
    key(
        "recall_min",
        Min,
        Fraction,
        "",
        "matched / scored truth hands",
        |m, _| m.recall,
    ),
    key(
        "precision_min",
        Min,
        Fraction,
        "",
        "matched / measured hands (a false hand lowers it)",
        |m, _| m.precision,
    ),
    key("mota_min", Min, Fraction, "", "MOTA", |m, _| m.mota),
    key("idf1_min", Min, Fraction, "", "IDF1", |m, _| m.idf1),
    key(
        "id_switches_max",
        Max,
        NonNegative,
        "",
        "id switches",
        |m, _| Some(m.id_switches as f64),
    ),
    key(
        "tip_error_median_mm_max",
        Max,
        NonNegative,
        "mm",
        "median measured-fingertip error",
        |m, _| (m.tip_raw_mm.n > 0).then_some(m.tip_raw_mm.median),
    ),
    key(
        "tip_error_p95_mm_max",
        Max,
        NonNegative,
        "mm",
        "95th-percentile measured-fingertip error",
        |m, _| (m.tip_raw_mm.n > 0).then_some(m.tip_raw_mm.p95),
    ),
    key(
        "touch_f1_min",
        Min,
        Fraction,
        "",
        "touch-down F1",
        |m, _| m.touch_f1,
    ),
    key(
        "touch_downs_min",
        Min,
        NonNegative,
        "",
        "tracker touch downs",
        |m, _| Some(m.touch_downs as f64),
    ),
    key(
        "touch_downs_max",
        Max,
        NonNegative,
        "",
        "tracker touch downs",
        |m, _| Some(m.touch_downs as f64),
    ),
    key(
        "false_touches_per_min_max",
        Max,
        NonNegative,
        "1/min",
        "unmatched touch downs per minute",
        |m, _| Some(m.false_touches_per_min),
    ),
    key(
        "touch_position_error_mm_max",
        Max,
        NonNegative,
        "mm",
        "median touch-down position error on the plane",
        |m, _| m.touch_position_error_mm,
    ),
    key(
        "touch_latency_frames_max",
        Max,
        NonNegative,
        "frames",
        "mean touch-down latency",
        |m, _| m.touch_latency_frames,
    ),
    key(
        "jitter_px_max",
        Max,
        NonNegative,
        "px",
        "jitter while still",
        |m, _| m.jitter_px,
    ),
    key(
        "lag_frames_max",
        Max,
        NonNegative,
        "frames",
        "lag on fast motion",
        |m, _| m.lag_frames,
    ),
    interaction(
        "phone_turn_deg_min",
        Min,
        "°",
        "turn of the phone in the tracker-driven run",
        |_, i| i.map(|i| i.tracked.phone_turn_deg as f64),
    ),
    interaction(
        "box_drop_mm_min",
        Min,
        "mm",
        "drop of the box's centre in the tracker-driven run (over 100: off the table)",
        |_, i| i.map(|i| i.tracked.box_drop_m as f64 * 1000.0),
    ),
    interaction(
        "phone_angle_error_rms_deg_max",
        Max,
        "°",
        "RMS difference of the phone's angle, tracker- against truth-driven",
        |_, i| i.map(|i| i.phone_angle_error_rms_deg as f64),
    ),
    interaction(
        "box_error_rms_mm_max",
        Max,
        "mm",
        "RMS distance between the two runs' box centres",
        |_, i| i.map(|i| i.box_position_error_rms_mm as f64),
    ),
];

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
            assert!(
                k.key.ends_with(suffix),
                "{} bounds the {:?} side",
                k.key,
                k.side
            );
        }
    }

    #[test]
    fn the_scenario_readme_documents_every_key() {
        let readme = include_str!("../scenarios/README.md");
        for k in KEYS {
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
