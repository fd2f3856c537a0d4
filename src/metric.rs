//! The metrics of a run: one table that the `[expect]` keys ([`crate::bounds`]), the
//! printers, sweeps' tables and their Parquet schema all read.
//!
//! Each row names a metric, says what kind of number it is, its unit, what it measures and
//! how to read it from a score, and which sides an `[expect]` bound may hold it on. Adding a
//! metric is one `static` and one entry of [`METRICS`] here (and its computation in
//! [`crate::score`]); bounding it is `.bounded(MIN)` on its row (the keys follow) and a line
//! of `scenarios/README.md` (a test holds the two together). A value is
//! `None` where the metric is undefined in a run (no touches, no truth hands, no
//! `[interaction]`), and a table writes it as empty (CSV) or null (Parquet).

use crate::interact::InteractionScore;
use crate::score::Metrics;

/// What kind of number a metric is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A ratio of counts, at most 1 (MOTA may go below 0).
    Fraction,
    /// A whole number of things (frames, hands, touches).
    Count,
    /// A measured quantity in the metric's unit.
    Value,
}

/// Reads a metric from a run's score; `None` when it is undefined in that run.
pub type Read = fn(&Metrics, Option<&InteractionScore>) -> Option<f64>;

/// One metric.
#[derive(Debug)]
pub struct Metric {
    /// Its name: a column of a sweep's table, the stem of its `[expect]` keys.
    pub name: &'static str,
    /// What kind of number it is.
    pub kind: Kind,
    /// Its unit (empty: none).
    pub unit: &'static str,
    /// What it measures, for a reader.
    pub doc: &'static str,
    /// Whether it measures the tracker-driven interaction run (needs `[interaction]`).
    pub interaction: bool,
    /// The sides an `[expect]` bound may hold it on: each gives the key `NAME_min` or
    /// `NAME_max` ([`crate::bounds::KEYS`]); none, no key.
    pub bounds: &'static [Side],
    read: Read,
}

/// Which side of the measured value a bound holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The measured value must be at least the bound (the key `NAME_min`).
    Min,
    /// At most the bound (`NAME_max`).
    Max,
}

/// Bounded from below: the more the better.
const MIN: &[Side] = &[Side::Min];
/// Bounded from above: the less the better.
const MAX: &[Side] = &[Side::Max];
/// Either way (a count a scenario states exactly).
const BOTH: &[Side] = &[Side::Min, Side::Max];

impl Metric {
    /// The metric with `[expect]` keys on `sides`.
    const fn bounded(self, sides: &'static [Side]) -> Self {
        Metric {
            bounds: sides,
            ..self
        }
    }

    /// Its value in a run.
    pub fn read(&self, m: &Metrics, interaction: Option<&InteractionScore>) -> Option<f64> {
        (self.read)(m, interaction)
    }

    /// A value for a printed table: counts whole, fractions to 3 decimals, measured values
    /// to 2; `–` where it is undefined.
    pub fn show(&self, v: Option<f64>) -> String {
        match (v, self.kind) {
            (None, _) => "–".into(),
            (Some(v), Kind::Count) => format!("{v:.0}"),
            (Some(v), Kind::Fraction) => format!("{v:.3}"),
            (Some(v), Kind::Value) => format!("{v:.2}"),
        }
    }
}

const fn of(
    name: &'static str,
    kind: Kind,
    unit: &'static str,
    doc: &'static str,
    read: Read,
) -> Metric {
    Metric {
        name,
        kind,
        unit,
        doc,
        interaction: false,
        bounds: &[],
        read,
    }
}

const fn of_interaction(
    name: &'static str,
    unit: &'static str,
    doc: &'static str,
    read: Read,
) -> Metric {
    Metric {
        interaction: true,
        ..of(name, Kind::Value, unit, doc, read)
    }
}

use Kind::{Count, Fraction, Value};

fn count(n: usize) -> Option<f64> {
    Some(n as f64)
}

/// Scored frames.
pub static FRAMES: Metric = of("frames", Count, "", "frames scored", |m, _| count(m.frames));
/// Truth hands over all frames.
pub static TRUTH_HANDS: Metric = of(
    "truth_hands",
    Count,
    "",
    "scored truth hands over all frames",
    |m, _| count(m.truth_hands),
);
/// Misses.
pub static MISSES: Metric = of(
    "misses",
    Count,
    "",
    "truth hands no track matched",
    |m, _| count(m.misses),
);
/// False hands.
pub static FALSE_HANDS: Metric = of(
    "false_hands",
    Count,
    "",
    "reported hands no truth hand matched",
    |m, _| count(m.false_positives),
);
/// False hands per minute.
pub static FALSE_HANDS_PER_MIN: Metric = of(
    "false_hands_per_min",
    Value,
    "1/min",
    "reported hands no truth hand matched, per minute (a hand in one frame counts once)",
    |m, _| Some(m.false_hands_per_min),
)
.bounded(MAX);
/// Phantom hands.
pub static PHANTOM_HANDS: Metric = of(
    "phantom_hands",
    Count,
    "",
    "false hands with no hand there (the centroid 2.5 gates from every hand)",
    |m, _| count(m.phantom_hands),
);
/// Phantom hands per minute.
pub static PHANTOM_HANDS_PER_MIN: Metric = of(
    "phantom_hands_per_min",
    Value,
    "1/min",
    "false hands with no hand there (the centroid 2.5 gates from every hand), per minute",
    |m, _| Some(m.phantom_hands_per_min),
)
.bounded(MAX);
/// Recall.
pub static RECALL: Metric = of(
    "recall",
    Fraction,
    "",
    "matched / scored truth hands",
    |m, _| m.recall,
)
.bounded(MIN);
/// Precision.
pub static PRECISION: Metric = of(
    "precision",
    Fraction,
    "",
    "matched / measured hands (a false hand lowers it)",
    |m, _| m.precision,
)
.bounded(MIN);
/// MOTA.
pub static MOTA: Metric = of("mota", Fraction, "", "MOTA", |m, _| m.mota).bounded(MIN);
/// MOTP.
pub static MOTP: Metric = of(
    "motp_mm",
    Value,
    "mm",
    "MOTP: mean matched distance",
    |m, _| m.motp_mm,
);
/// IDF1.
pub static IDF1: Metric = of("idf1", Fraction, "", "IDF1", |m, _| m.idf1).bounded(MIN);
/// Id switches.
pub static ID_SWITCHES: Metric = of("id_switches", Count, "", "id switches", |m, _| {
    count(m.id_switches)
})
.bounded(MAX);
/// Track fragmentation.
pub static IDS_PER_HAND: Metric = of(
    "ids_per_hand",
    Value,
    "",
    "track ids per truth hand (1: one id for as long as it was in view)",
    |m, _| m.ids_per_hand,
)
.bounded(MAX);
/// Median fingertip error.
pub static TIP_ERROR_MEDIAN: Metric = of(
    "tip_error_median_mm",
    Value,
    "mm",
    "median measured-fingertip error",
    |m, _| (m.tip_raw_mm.n > 0).then_some(m.tip_raw_mm.median),
)
.bounded(MAX);
/// 95th-percentile fingertip error.
pub static TIP_ERROR_P95: Metric = of(
    "tip_error_p95_mm",
    Value,
    "mm",
    "95th-percentile measured-fingertip error",
    |m, _| (m.tip_raw_mm.n > 0).then_some(m.tip_raw_mm.p95),
)
.bounded(MAX);
/// Median pointer error.
pub static POINTER_ERROR_MEDIAN: Metric = of(
    "pointer_error_median_mm",
    Value,
    "mm",
    "median filtered-fingertip (pointer) error",
    |m, _| (m.tip_filtered_mm.n > 0).then_some(m.tip_filtered_mm.median),
);
/// Truth touch downs.
pub static TRUTH_TOUCH_DOWNS: Metric = of(
    "truth_touch_downs",
    Count,
    "",
    "touch downs in the truth",
    |m, _| count(m.truth_touch_downs),
);
/// Tracker touch downs.
pub static TOUCH_DOWNS: Metric = of("touch_downs", Count, "", "tracker touch downs", |m, _| {
    count(m.touch_downs)
})
.bounded(BOTH);
/// Touch downs by the left hand.
pub static TOUCH_DOWNS_LEFT: Metric = of(
    "touch_downs_left",
    Count,
    "",
    "tracker touch downs by the user's left hand",
    |m, _| count(m.touch_downs_left),
)
.bounded(BOTH);
/// Touch downs by the right hand.
pub static TOUCH_DOWNS_RIGHT: Metric = of(
    "touch_downs_right",
    Count,
    "",
    "tracker touch downs by the user's right hand",
    |m, _| count(m.touch_downs_right),
)
.bounded(BOTH);
/// Touch downs given to the wrong hand.
pub static TOUCH_WRONG_HAND: Metric = of(
    "touch_wrong_hand",
    Count,
    "",
    "matched touch downs given to the other hand than the truth's",
    |m, _| count(m.touch_wrong_hand),
)
.bounded(MAX);
/// Truth clicks.
pub static TRUTH_CLICKS: Metric = of(
    "truth_clicks",
    Count,
    "",
    "taps in the truth (touch up within the click time)",
    |m, _| count(m.truth_clicks),
);
/// Tracker clicks.
pub static CLICKS: Metric = of("clicks", Count, "", "tracker clicks", |m, _| {
    count(m.clicks)
})
.bounded(BOTH);
/// Clicks that match a truth tap.
pub static CLICKS_MATCHED: Metric = of(
    "clicks_matched",
    Count,
    "",
    "tracker clicks that match a truth tap",
    |m, _| count(m.clicks_matched),
)
.bounded(MIN);
/// Touch-down recall.
pub static TOUCH_RECALL: Metric = of(
    "touch_recall",
    Fraction,
    "",
    "truth touch downs the tracker matched",
    |m, _| m.touch_recall,
);
/// Touch-down precision.
pub static TOUCH_PRECISION: Metric = of(
    "touch_precision",
    Fraction,
    "",
    "tracker touch downs that match the truth's",
    |m, _| m.touch_precision,
);
/// Touch-down F1.
pub static TOUCH_F1: Metric =
    of("touch_f1", Fraction, "", "touch-down F1", |m, _| m.touch_f1).bounded(MIN);
/// False touches per minute.
pub static FALSE_TOUCHES: Metric = of(
    "false_touches_per_min",
    Value,
    "1/min",
    "unmatched touch downs per minute",
    |m, _| Some(m.false_touches_per_min),
)
.bounded(MAX);
/// Touch-down position error.
pub static TOUCH_POSITION_ERROR: Metric = of(
    "touch_position_error_mm",
    Value,
    "mm",
    "median touch-down position error on the plane",
    |m, _| m.touch_position_error_mm,
)
.bounded(MAX);
/// Touch-down latency.
pub static TOUCH_LATENCY: Metric = of(
    "touch_latency_frames",
    Value,
    "frames",
    "mean touch-down latency (positive: late)",
    |m, _| m.touch_latency_frames,
)
.bounded(MAX);
/// Jitter.
pub static JITTER: Metric = of("jitter_px", Value, "px", "jitter while still", |m, _| {
    m.jitter_px
})
.bounded(MAX);
/// Lag.
pub static LAG: Metric = of(
    "lag_frames",
    Value,
    "frames",
    "lag on fast motion",
    |m, _| m.lag_frames,
)
.bounded(MAX);
/// Phone turn.
pub static PHONE_TURN: Metric = of_interaction(
    "phone_turn_deg",
    "°",
    "turn of the phone in the tracker-driven run",
    |_, i| i.map(|i| i.tracked.phone_turn_deg as f64),
)
.bounded(MIN);
/// Box drop.
pub static BOX_DROP: Metric = of_interaction(
    "box_drop_mm",
    "mm",
    "drop of the box's centre in the tracker-driven run (over 100: off the table)",
    |_, i| i.map(|i| i.tracked.box_drop_m as f64 * 1000.0),
)
.bounded(MIN);
/// Phone angle error.
pub static PHONE_ANGLE_ERROR: Metric = of_interaction(
    "phone_angle_error_rms_deg",
    "°",
    "RMS difference of the phone's angle, tracker- against truth-driven",
    |_, i| i.map(|i| i.phone_angle_error_rms_deg as f64),
)
.bounded(MAX);
/// Box position error.
pub static BOX_ERROR: Metric = of_interaction(
    "box_error_rms_mm",
    "mm",
    "RMS distance between the two runs' box centres",
    |_, i| i.map(|i| i.box_position_error_rms_mm as f64),
)
.bounded(MAX);

/// Every metric, in the order tables list them.
pub static METRICS: &[&Metric] = &[
    &FRAMES,
    &TRUTH_HANDS,
    &MISSES,
    &FALSE_HANDS,
    &FALSE_HANDS_PER_MIN,
    &PHANTOM_HANDS,
    &PHANTOM_HANDS_PER_MIN,
    &RECALL,
    &PRECISION,
    &MOTA,
    &MOTP,
    &IDF1,
    &ID_SWITCHES,
    &IDS_PER_HAND,
    &TIP_ERROR_MEDIAN,
    &TIP_ERROR_P95,
    &POINTER_ERROR_MEDIAN,
    &TRUTH_TOUCH_DOWNS,
    &TOUCH_DOWNS,
    &TOUCH_DOWNS_LEFT,
    &TOUCH_DOWNS_RIGHT,
    &TOUCH_WRONG_HAND,
    &TRUTH_CLICKS,
    &CLICKS,
    &CLICKS_MATCHED,
    &TOUCH_RECALL,
    &TOUCH_PRECISION,
    &TOUCH_F1,
    &FALSE_TOUCHES,
    &TOUCH_POSITION_ERROR,
    &TOUCH_LATENCY,
    &JITTER,
    &LAG,
    &PHONE_TURN,
    &BOX_DROP,
    &PHONE_ANGLE_ERROR,
    &BOX_ERROR,
];

/// The metric called `name`, if there is one.
pub fn lookup(name: &str) -> Option<&'static Metric> {
    METRICS.iter().copied().find(|m| m.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_fit_a_column() {
        for (i, m) in METRICS.iter().enumerate() {
            assert!(
                METRICS[..i].iter().all(|o| o.name != m.name),
                "{} twice",
                m.name
            );
            assert!(
                m.name
                    .chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_'),
                "{} is not a plain column name",
                m.name
            );
        }
    }

    #[test]
    fn an_empty_score_leaves_rates_undefined_and_counts_zero() {
        let m = Metrics::default();
        assert_eq!(FRAMES.read(&m, None), Some(0.0));
        assert_eq!(RECALL.read(&m, None), None);
        assert_eq!(TIP_ERROR_MEDIAN.read(&m, None), None);
        assert_eq!(BOX_DROP.read(&m, None), None);
    }
}
