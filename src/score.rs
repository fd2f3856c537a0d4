//! Scoring a tracker's output against the ground truth, frame by frame.
//!
//! Usable on its own (from a user's tests): [`score`] takes the truth frames, the tracker's
//! outputs for the same frames and the tracker's settings, and returns [`Metrics`].
//!
//! Definitions:
//! - A truth hand is *visible* when at least `min_visible_px` of its pixels are in view and
//!   its fingertip is inside the image, and *scored* when its fingertip is also not hidden
//!   (the truth's `fingertip_visible`) and the hand is raised: not hanging at rest (the
//!   truth's `at_rest`), its fingertip nearer than `raised_m` behind the hover plane and at
//!   least `clear_of_body_m` (10 cm) clear of the torso, head and legs (the truth's
//!   `body_clearance_m`): a hand on its way up past the hip or the belly, where no depth
//!   step parts it from the body, is not yet held up to the screen (10 cm is two thirds of
//!   the close-to-body scenario's 15 cm; a hand hanging at rest is 5 cm from the thigh). The
//!   tracker's measured hands are matched to the visible truth hands each frame by the least
//!   total 3D fingertip distance within `gate_mm`. A match with a scored hand is a true
//!   positive; a match with a visible hand that is not scored (a hand at rest, say, or one
//!   whose fingertip its own palm hides) counts neither way, and so does an unmatched
//!   measured hand within 2.5 gates of such a hand's fingertip or palm; any other unmatched
//!   measured hand is a false positive; an unmatched scored hand a miss.
//! - Position errors (raw = the measured fingertip, filtered = the pointer) over true
//!   positives, in mm (3D) and px: RMSE, median, 95th percentile.
//! - MOTA = 1 − (misses + false positives + id switches) / scored hands; MOTP = mean 3D
//!   distance of the true positives (mm); an id switch is a true positive whose track id
//!   differs from the last one matched to the same truth hand; IDF1 = 2·IDTP divided by the
//!   scored hands plus the matched-or-false measured hands, with IDTP from the best
//!   one-to-one map of truth hands to track ids.
//! - Touch downs in the truth: a fingertip's signed distance to the touch plane going from
//!   ≥ 0 to < 0. Tracker touch downs are matched to them in time order within
//!   ±`touch_window` frames; precision, recall, F1, mean latency (tracker − truth, frames),
//!   unmatched tracker downs per minute, and the median distance on the touch plane between
//!   the event's position and the truth fingertip at its crossing (mm, screen axes).
//!   Touch downs by the hand the tracker gave them to, and the matched ones it gave to the
//!   other hand than the truth's.
//! - Clicks in the truth: a touch down whose touch up (back through the plane) follows
//!   within the tracker's `click_max_s`; tracker clicks are matched to them once each,
//!   within `touch_window` frames of the touch up.
//! - Phantom hands: false positives with no hand there, their centroid more than
//!   2.5 gates ([`PHANTOM_GATES`]) from every truth hand's palm and fingertip (visible or
//!   not): a body part, a wall or a second person reported as a hand, as a real frame's
//!   false hand is one whose centre lies outside every annotated box. The other false
//!   positives are a real hand whose fingertip was measured beyond the gate.
//! - False hands per minute: the false positives over the scored time; ids per hand: the
//!   distinct track ids ever matched to a truth hand, averaged over the hands that were
//!   matched at all (1: one id the whole time).
//! - Jitter: RMS frame-to-frame motion of the pointer (px) while the truth fingertip moves
//!   less than `still_mm` between frames (same truth hand, same track, both frames matched).
//! - Lag: the shift `s` (frames, searched in steps of 0.05, the truth interpolated linearly
//!   between frames) that minimises the mean squared distance between the pointer at frame
//!   `t` and the truth at `t − s`, over frames where the truth moves faster than `fast_mps`.

use serde::{Deserialize, Serialize};
use vts_sim::{HandTruth, Side as TruthSide, Truth};
use vts_tracker::assoc::{assign, MAX};
use vts_tracker::touch::ScreenMap;
use vts_tracker::{EventKind, Output, Side as TrackerSide, TrackerConfig};

/// An unmatched measured hand within this many gates of a truth hand's palm or fingertip
/// is that hand, measured badly: a hand's centroid lies within a hand's length (17–21 cm,
/// ANSUR II 2012) of its fingertip.
pub const PHANTOM_GATES: f64 = 2.5;

/// Scoring settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScoreConfig {
    /// Largest 3D fingertip distance of a match, mm.
    pub gate_mm: f32,
    /// Pixels of a hand needed for it to count as visible.
    pub min_visible_px: u32,
    /// A hand is scored while its fingertip is nearer than this behind the hover plane, m.
    pub raised_m: f32,
    /// A scored hand's fingertip is also at least this clear of the body (the truth's
    /// `body_clearance_m`, which reads at most `vts_sim::CLEARANCE_MAX_M`, 0.25 m), m; 0
    /// counts a hand on the body too.
    pub clear_of_body_m: f32,
    /// Touch downs match within this many frames.
    pub touch_window: u64,
    /// The truth is still while its fingertip moves less than this per frame, mm.
    pub still_mm: f32,
    /// The truth is fast above this speed, m/s.
    pub fast_mps: f32,
    /// Largest lag searched, frames.
    pub max_lag_frames: usize,
}

impl Default for ScoreConfig {
    fn default() -> Self {
        Self {
            gate_mm: 60.0,
            min_visible_px: 30,
            raised_m: 0.25,
            clear_of_body_m: 0.1,
            touch_window: 2,
            still_mm: 1.0,
            fast_mps: 0.5,
            max_lag_frames: 8,
        }
    }
}

/// RMSE, median and 95th percentile of a set of errors.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ErrorStats {
    /// Samples.
    pub n: usize,
    /// Root mean square.
    pub rmse: f64,
    /// Median.
    pub median: f64,
    /// 95th percentile (nearest rank).
    pub p95: f64,
}

impl ErrorStats {
    /// The statistics of `v` (reordered); all zero for no samples.
    pub fn of(v: &mut [f64]) -> Self {
        if v.is_empty() {
            return Self::default();
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let rank = |q: f64| v[((q * n as f64).ceil() as usize).clamp(1, n) - 1];
        Self {
            n,
            rmse: (v.iter().map(|e| e * e).sum::<f64>() / n as f64).sqrt(),
            median: rank(0.5),
            p95: rank(0.95),
        }
    }
}

/// Everything [`score`] measures.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Metrics {
    /// Frames scored.
    pub frames: usize,
    /// Scored truth hands over all frames.
    pub truth_hands: usize,
    /// True positives.
    pub matched: usize,
    /// Misses.
    pub misses: usize,
    /// False positives.
    pub false_positives: usize,
    /// False positives with no truth hand near their centroid (see [`PHANTOM_GATES`]).
    pub phantom_hands: usize,
    /// Id switches.
    pub id_switches: usize,
    /// matched / truth hands.
    pub recall: Option<f64>,
    /// matched / (matched + false positives).
    pub precision: Option<f64>,
    /// Multiple-object tracking accuracy.
    pub mota: Option<f64>,
    /// Multiple-object tracking precision, mm.
    pub motp_mm: Option<f64>,
    /// Identity F1.
    pub idf1: Option<f64>,
    /// Measured fingertip error, mm (3D).
    pub tip_raw_mm: ErrorStats,
    /// Measured fingertip error, px.
    pub tip_raw_px: ErrorStats,
    /// Pointer (filtered fingertip) error, mm (3D).
    pub tip_filtered_mm: ErrorStats,
    /// Pointer error, px.
    pub tip_filtered_px: ErrorStats,
    /// Touch downs in the truth.
    pub truth_touch_downs: usize,
    /// Touch downs the tracker reported.
    pub touch_downs: usize,
    /// Tracker touch downs matched to the truth's.
    pub touch_matched: usize,
    /// Touch-down precision.
    pub touch_precision: Option<f64>,
    /// Touch-down recall.
    pub touch_recall: Option<f64>,
    /// Touch-down F1.
    pub touch_f1: Option<f64>,
    /// Mean touch-down latency, frames (positive: the tracker is late).
    pub touch_latency_frames: Option<f64>,
    /// Unmatched tracker touch downs per minute.
    pub false_touches_per_min: f64,
    /// Tracker touch downs the tracker gave to the user's left hand.
    pub touch_downs_left: usize,
    /// Tracker touch downs it gave to the right hand.
    pub touch_downs_right: usize,
    /// Matched touch downs the tracker gave to the other hand than the truth's.
    pub touch_wrong_hand: usize,
    /// Clicks in the truth: a touch down whose touch up follows within the tracker's
    /// `click_max_s`.
    pub truth_clicks: usize,
    /// Clicks the tracker reported.
    pub clicks: usize,
    /// Tracker clicks within `touch_window` frames of a truth click's touch up, one each.
    pub clicks_matched: usize,
    /// Median distance on the touch plane between a matched touch down and the truth, mm.
    pub touch_position_error_mm: Option<f64>,
    /// RMS pointer motion while the truth is still, px.
    pub jitter_px: Option<f64>,
    /// Frame pairs the jitter is over.
    pub jitter_samples: usize,
    /// Reported hands no truth hand matched, per minute.
    pub false_hands_per_min: f64,
    /// Phantom hands per minute of the scored time.
    pub phantom_hands_per_min: f64,
    /// Track ids per scored truth hand (1: one id for as long as it was in view).
    pub ids_per_hand: Option<f64>,
    /// Lag of the pointer behind fast truth motion, frames.
    pub lag_frames: Option<f64>,
    /// Fast frames the lag is over.
    pub lag_samples: usize,
}

fn ratio(a: usize, b: usize) -> Option<f64> {
    (b > 0).then(|| a as f64 / b as f64)
}

fn side_index(s: TruthSide) -> usize {
    match s {
        TruthSide::Left => 0,
        TruthSide::Right => 1,
    }
}

fn dist3(a: [f32; 3], b: [f32; 3]) -> f64 {
    (0..3)
        .map(|k| (a[k] as f64 - b[k] as f64).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn dist2(a: [f32; 2], b: [f32; 2]) -> f64 {
    ((a[0] - b[0]) as f64).hypot((a[1] - b[1]) as f64)
}

fn mm(p: [f32; 3]) -> [f32; 3] {
    p.map(|v| v * 1000.0)
}

/// One truth hand's matched sample in one frame.
#[derive(Debug, Clone, Copy)]
struct Sample {
    frame: usize,
    track: u32,
    truth_mm: [f32; 3],
    truth_px: [f32; 2],
    pointer_px: [f32; 2],
}

/// Scores `outputs` against `truth` (the same frames, in order) at `fps` frames a second,
/// with the tracker settings `tracker` (for the planes and the screen) and `screen`.
pub fn score(
    truth: &[Truth],
    outputs: &[Output],
    tracker: &TrackerConfig,
    screen: &ScreenMap,
    fps: f32,
    cfg: &ScoreConfig,
) -> Metrics {
    let mut m = Metrics {
        frames: truth.len().min(outputs.len()),
        ..Metrics::default()
    };
    let (mut raw_mm, mut raw_px, mut fil_mm, mut fil_px) = (vec![], vec![], vec![], vec![]);
    let mut last_id: [Option<u32>; 2] = [None; 2];
    let mut id_pairs: Vec<((usize, u32), usize)> = vec![];
    let mut samples: [Vec<Sample>; 2] = [vec![], vec![]];
    let mut hyps = 0usize;
    let hover = tracker.touch.hover;
    for (fi, (t, o)) in truth.iter().zip(outputs).enumerate() {
        let visible: Vec<_> = t
            .hands
            .iter()
            .filter(|h| h.visible_pixels >= cfg.min_visible_px && h.fingertip_px.is_some())
            .collect();
        let scored = |th: &HandTruth| {
            th.fingertip_visible
                && !th.at_rest
                && th.body_clearance_m >= cfg.clear_of_body_m
                && hover.signed_distance(mm(th.fingertip_m)) < cfg.raised_m * 1000.0
        };
        let measured: Vec<_> = o
            .hands
            .iter()
            .filter_map(|h| h.measured.map(|x| (h, x)))
            .take(MAX)
            .collect();
        let mut cost = [[None; MAX]; MAX];
        for (ti, th) in visible.iter().take(MAX).enumerate() {
            for (mi, (_, meas)) in measured.iter().enumerate() {
                let d = dist3(meas.tip_mm, mm(th.fingertip_m));
                if d <= cfg.gate_mm as f64 {
                    cost[ti][mi] = Some(d as f32);
                }
            }
        }
        let a = assign(&cost, visible.len().min(MAX), measured.len());
        let mut taken = vec![false; measured.len()];
        for (ti, th) in visible.iter().take(MAX).enumerate() {
            let scored = scored(th);
            match a[ti] {
                Some(mi) => {
                    taken[mi] = true;
                    if !scored {
                        continue;
                    }
                    m.truth_hands += 1;
                    m.matched += 1;
                    hyps += 1;
                    let (h, meas) = measured[mi];
                    let tpx = th.fingertip_px.unwrap_or([0.0; 2]);
                    raw_mm.push(dist3(meas.tip_mm, mm(th.fingertip_m)));
                    raw_px.push(dist2(meas.tip_px, tpx));
                    fil_mm.push(dist3(h.filtered_mm, mm(th.fingertip_m)));
                    fil_px.push(dist2(h.filtered_px, tpx));
                    let s = side_index(th.side);
                    if let Some(prev) = last_id[s] {
                        if prev != h.id {
                            m.id_switches += 1;
                        }
                    }
                    last_id[s] = Some(h.id);
                    match id_pairs.iter_mut().find(|(k, _)| *k == (s, h.id)) {
                        Some((_, n)) => *n += 1,
                        None => id_pairs.push(((s, h.id), 1)),
                    }
                    samples[s].push(Sample {
                        frame: fi,
                        track: h.id,
                        truth_mm: mm(th.fingertip_m),
                        truth_px: tpx,
                        pointer_px: h.filtered_px,
                    });
                }
                None => {
                    if scored {
                        m.truth_hands += 1;
                        m.misses += 1;
                    }
                }
            }
        }
        // A measured hand near a visible hand that is not scored (a hand at rest, one on its
        // way up, one with its fingertip hidden) is that hand, not a false positive, though it
        // is not scored either.
        let near = |th: &HandTruth, p: [f32; 3]| {
            [th.fingertip_m, th.palm_m]
                .iter()
                .any(|q| dist3(p, mm(*q)) <= PHANTOM_GATES * cfg.gate_mm as f64)
        };
        for ((_, meas), _) in measured.iter().zip(&taken).filter(|(_, &t)| !t) {
            if visible
                .iter()
                .any(|th| !scored(th) && near(th, meas.tip_mm))
            {
                continue;
            }
            m.false_positives += 1;
            hyps += 1;
            // No hand of the truth near its centroid, visible or not: a phantom.
            if !t.hands.iter().any(|th| near(th, meas.centroid_mm)) {
                m.phantom_hands += 1;
            }
        }
    }
    m.recall = ratio(m.matched, m.truth_hands);
    m.precision = ratio(m.matched, m.matched + m.false_positives);
    if m.truth_hands > 0 {
        m.mota = Some(
            1.0 - (m.misses + m.false_positives + m.id_switches) as f64 / m.truth_hands as f64,
        );
    }
    m.motp_mm = (!raw_mm.is_empty()).then(|| raw_mm.iter().sum::<f64>() / raw_mm.len() as f64);
    // IDF1: the best one-to-one map of the two truth hands to track ids.
    let mut idtp = 0;
    for &((s0, id0), n0) in &id_pairs {
        idtp = idtp.max(n0);
        for &((s1, id1), n1) in &id_pairs {
            if s0 != s1 && id0 != id1 {
                idtp = idtp.max(n0 + n1);
            }
        }
    }
    if m.truth_hands + hyps > 0 {
        m.idf1 = Some(2.0 * idtp as f64 / (m.truth_hands + hyps) as f64);
    }
    let minutes = m.frames as f64 / fps.max(1e-3) as f64 / 60.0;
    m.false_hands_per_min = per_minute(m.false_positives, minutes);
    m.phantom_hands_per_min = per_minute(m.phantom_hands, minutes);
    let hands: Vec<usize> = (0..2)
        .map(|s| id_pairs.iter().filter(|((side, _), _)| *side == s).count())
        .filter(|&n| n > 0)
        .collect();
    m.ids_per_hand =
        (!hands.is_empty()).then(|| hands.iter().sum::<usize>() as f64 / hands.len() as f64);
    m.tip_raw_mm = ErrorStats::of(&mut raw_mm);
    m.tip_raw_px = ErrorStats::of(&mut raw_px);
    m.tip_filtered_mm = ErrorStats::of(&mut fil_mm);
    m.tip_filtered_px = ErrorStats::of(&mut fil_px);
    touch_metrics(&mut m, truth, outputs, screen, fps, cfg);
    click_metrics(
        &mut m,
        truth,
        outputs,
        tracker.touch.click_max_s as f64 * fps as f64,
        cfg,
    );
    jitter_and_lag(&mut m, &samples, fps, cfg);
    m
}

fn per_minute(n: usize, minutes: f64) -> f64 {
    if minutes > 0.0 {
        n as f64 / minutes
    } else {
        0.0
    }
}

fn side_index_of(s: TrackerSide) -> usize {
    match s {
        TrackerSide::Left => 0,
        TrackerSide::Right => 1,
    }
}

/// A truth fingertip crossing the touch plane: down (through it) or up (back out).
#[derive(Debug, Clone, Copy)]
struct Crossing {
    /// The first frame on the new side.
    frame: u64,
    side: usize,
    down: bool,
    /// Where the fingertip met the plane: linear between the frames either side (a hand
    /// sweeping in moves several cm a frame along the plane).
    fingertip_mm: [f32; 3],
}

/// Every truth crossing of the touch plane, in frame order.
fn truth_crossings(truth: &[Truth]) -> Vec<Crossing> {
    let mut out = vec![];
    // Each side's last distance to the touch plane (m) and fingertip (mm).
    let mut prev: [Option<(f32, [f32; 3])>; 2] = [None; 2];
    for (fi, t) in truth.iter().enumerate() {
        for h in &t.hands {
            let s = side_index(h.side);
            let Some(&d) = h.plane_distance_m.get(1) else {
                continue;
            };
            let tip = mm(h.fingertip_m);
            if let Some((p, prev_tip)) = prev[s] {
                if (p >= 0.0) != (d >= 0.0) {
                    let f = p / (p - d);
                    out.push(Crossing {
                        frame: fi as u64,
                        side: s,
                        down: d < 0.0,
                        fingertip_mm: [0, 1, 2].map(|a| prev_tip[a] + f * (tip[a] - prev_tip[a])),
                    });
                }
            }
            prev[s] = Some((d, tip));
        }
    }
    out
}

/// Clicks: truth taps (down, then up within `click_frames`) against the tracker's clicks,
/// each matched once within `touch_window` frames of the tap's touch up.
fn click_metrics(
    m: &mut Metrics,
    truth: &[Truth],
    outputs: &[Output],
    click_frames: f64,
    cfg: &ScoreConfig,
) {
    let crossings = truth_crossings(truth);
    let mut taps = vec![];
    for (i, c) in crossings.iter().enumerate() {
        if !c.down {
            continue;
        }
        let up = crossings[i + 1..]
            .iter()
            .find(|u| u.side == c.side && !u.down);
        if let Some(u) = up {
            if (u.frame - c.frame) as f64 <= click_frames {
                taps.push(u.frame);
            }
        }
    }
    let first = outputs.first().map_or(0, |o| o.frame);
    let clicks: Vec<u64> = outputs
        .iter()
        .flat_map(|o| o.events.iter().filter(|e| e.kind == EventKind::Click))
        .map(|e| e.frame.saturating_sub(first))
        .collect();
    let mut used = vec![false; clicks.len()];
    for up in &taps {
        let hit =
            (0..clicks.len()).find(|&k| !used[k] && clicks[k].abs_diff(*up) <= cfg.touch_window);
        if let Some(k) = hit {
            used[k] = true;
            m.clicks_matched += 1;
        }
    }
    m.truth_clicks = taps.len();
    m.clicks = clicks.len();
}

fn touch_metrics(
    m: &mut Metrics,
    truth: &[Truth],
    outputs: &[Output],
    screen: &ScreenMap,
    fps: f32,
    cfg: &ScoreConfig,
) {
    let downs: Vec<_> = truth_crossings(truth)
        .into_iter()
        .filter(|c| c.down)
        .map(|c| (c.frame, c.side, screen.map(c.fingertip_mm).0))
        .collect();
    let events: Vec<_> = outputs
        .iter()
        .flat_map(|o| o.events.iter().filter(|e| e.kind == EventKind::TouchDown))
        .collect();
    let first = outputs.first().map_or(0, |o| o.frame);
    let mut used = vec![false; events.len()];
    let (mut latency, mut pos_err) = (vec![], vec![]);
    for (tf, side, tp) in &downs {
        let hit = events.iter().enumerate().find(|(k, e)| {
            !used[*k] && (e.frame.saturating_sub(first)).abs_diff(*tf) <= cfg.touch_window
        });
        if let Some((k, e)) = hit {
            used[k] = true;
            latency.push(e.frame.saturating_sub(first) as f64 - *tf as f64);
            pos_err.push(dist2(e.plane_mm, *tp));
            if side_index_of(e.side) != *side {
                m.touch_wrong_hand += 1;
            }
        }
    }
    m.touch_downs_left = events
        .iter()
        .filter(|e| e.side == TrackerSide::Left)
        .count();
    m.touch_downs_right = events.len() - m.touch_downs_left;
    m.truth_touch_downs = downs.len();
    m.touch_downs = events.len();
    m.touch_matched = latency.len();
    m.touch_precision = ratio(m.touch_matched, m.touch_downs);
    m.touch_recall = ratio(m.touch_matched, m.truth_touch_downs);
    m.touch_f1 = match (m.touch_precision, m.touch_recall) {
        (Some(p), Some(r)) if p + r > 0.0 => Some(2.0 * p * r / (p + r)),
        (Some(_), Some(_)) => Some(0.0),
        _ => None,
    };
    m.touch_latency_frames =
        (!latency.is_empty()).then(|| latency.iter().sum::<f64>() / latency.len() as f64);
    let minutes = m.frames as f64 / fps.max(1e-3) as f64 / 60.0;
    m.false_touches_per_min = per_minute(m.touch_downs - m.touch_matched, minutes);
    m.touch_position_error_mm = (!pos_err.is_empty()).then(|| ErrorStats::of(&mut pos_err).median);
}

fn jitter_and_lag(m: &mut Metrics, samples: &[Vec<Sample>; 2], fps: f32, cfg: &ScoreConfig) {
    let (mut jit, mut jn) = (0.0f64, 0usize);
    let mut fast: Vec<(usize, usize)> = vec![]; // (side, index into samples)
    for (s, v) in samples.iter().enumerate() {
        for k in 1..v.len() {
            let (a, b) = (&v[k - 1], &v[k]);
            if b.frame != a.frame + 1 {
                continue;
            }
            let moved = dist3(a.truth_mm, b.truth_mm);
            if moved < cfg.still_mm as f64 && a.track == b.track {
                jit += dist2(a.pointer_px, b.pointer_px).powi(2);
                jn += 1;
            }
            if moved / 1000.0 * fps as f64 > cfg.fast_mps as f64 {
                fast.push((s, k));
            }
        }
    }
    m.jitter_samples = jn;
    m.jitter_px = (jn > 0).then(|| (jit / jn as f64).sqrt());
    m.lag_samples = fast.len();
    if fast.is_empty() {
        return;
    }
    // Mean squared distance between the pointer at t and the truth at t − shift, the truth
    // interpolated linearly between frames; searched in steps of 0.05 frame.
    let truth_at = |v: &[Sample], k: usize, back: usize| -> Option<[f32; 2]> {
        let target = v[k].frame.checked_sub(back)?;
        v[..=k]
            .iter()
            .rev()
            .find(|x| x.frame == target)
            .map(|x| x.truth_px)
    };
    let cost = |shift: f64| -> Option<f64> {
        let (whole, frac) = (shift.floor() as usize, (shift - shift.floor()) as f32);
        let (mut sum, mut n) = (0.0, 0usize);
        for &(s, k) in &fast {
            let v = &samples[s];
            let (Some(a), Some(b)) = (truth_at(v, k, whole), truth_at(v, k, whole + 1)) else {
                continue;
            };
            let past = [a[0] + (b[0] - a[0]) * frac, a[1] + (b[1] - a[1]) * frac];
            sum += dist2(v[k].pointer_px, past).powi(2);
            n += 1;
        }
        (n > 0).then(|| sum / n as f64)
    };
    let steps = cfg.max_lag_frames * 20;
    let best = (0..=steps)
        .filter_map(|i| {
            let s = i as f64 / 20.0;
            cost(s).map(|c| (s, c))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1));
    let Some((lag, _)) = best else {
        return;
    };
    m.lag_frames = Some(lag.max(0.0));
}
