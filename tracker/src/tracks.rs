//! Track lifecycle: spawn, confirm, coast, re-acquire, retire.
//!
//! A measured hand no track continues spawns a *tentative* track. Measured
//! `confirm_frames` frames in a row (`confirm_frames_at_body` while it stands at the body's
//! depth, where a moving elbow or leg can pass for a hand for a moment), it is *confirmed*:
//! reported, with `entered`; a tentative track that misses a frame was a fragment and goes
//! without a word. Its frames before that already fill its touch history. A confirmed
//! track that misses frames *coasts* on its filter's prediction while its gate widens
//! ([`crate::assoc::Gate`]); a hand seen where it predicts within `coast_s` re-acquires it
//! and keeps its id and side. After `coast_s`, or as soon as it is predicted outside the
//! image (the hand has left the view), it *retires* with `left` (and `touch_up` if it was
//! touching); a track *hidden* by a hand still measured beside it (crossing hands)
//! coasts up to `hidden_coast_s` instead. Ids count up and are never reused, not even
//! after [`Tracks::clear`]. Each measured frame gives the track's pointer filter the
//! fingertip, or its last offset from the centroid when it hopped for the frame
//! (`association.tip_hop_mm`). Of the two ends of one limb that the segmentation found
//! both of ([`Blob::far_end_of`]), a track may hold either, but no new track starts on the
//! other, and a tentative one there gives way: one limb has one hand ([`claimed`],
//! [`Tracks::one_per_limb`]). A still track that lost its hand where a region's other end
//! lies, the region's fingertip read far off at its elbow, finds the hand there
//! ([`take_other_ends`]). A weak blob ([`Blob::weak`]: a hand only where a track expects
//! it) starts no track; only a confirmed track whose gate, as measured last frame, holds it
//! continues on it ([`crate::assoc::Gate::admits`]).

use crate::assoc::{Candidate, DepthGate, Gate, MAX};
use crate::config::TrackerConfig;
use crate::events::{EventKind, EventSink, Side};
use crate::filter::{DepthFilter, PointFilter};
use crate::geometry::PixelRays;
use crate::moments::Blob;
use crate::screen::ScreenMap;
use crate::touch::TouchTracker;

/// One hand's track.
#[derive(Debug, Clone, Copy)]
pub struct Track {
    /// Stable id (from 1).
    pub id: u32,
    /// The user's hand it is, settled at confirmation and kept.
    pub side: Side,
    /// The fingertip's image position.
    pub filter: PointFilter,
    /// The fingertip's depth.
    pub depth: DepthFilter,
    /// Hover / touch state.
    pub touch: TouchTracker,
    /// Frames since the last measurement.
    pub missed: u32,
    /// Time since the last measurement, less the frame it was taken in, s.
    pub lost_s: f32,
    /// Lost next to a hand measured this frame (see `association.hidden_coast_s`).
    pub hidden: bool,
    /// Frames measured in a row while tentative.
    pub seen: u32,
    /// Reported (after `confirm_frames`).
    pub confirmed: bool,
    /// This frame's prediction, pixels.
    pub predicted: [f32; 2],
    /// The estimate at the last measurement, pixels (where a coasting track's gate starts).
    pub last_px: [f32; 2],
    /// The last measured fingertip, camera frame, mm.
    pub last_tip_mm: [f32; 3],
    /// Where the pointer last was on the plane and the screen.
    pub last_mapped: ([f32; 2], [f32; 2]),
    /// This frame's measurement, an index into the blobs.
    pub matched: Option<usize>,
    /// The fingertip's offset from the hand's centroid at the last measurement the pointer
    /// took, pixels (see `association.tip_hop_mm`).
    pub tip_offset_px: [f32; 2],
    /// The area of the region that offset was measured on, pixels.
    pub tip_offset_area_px: u32,
    /// The offset of last frame's fingertip, when it was held as a hop.
    pub hopped: Option<[f32; 2]>,
}

impl Track {
    /// What this frame's blob `b` (its image scale `mm_per_px`) gives the pointer's filter:
    /// its fingertip, or, when the fingertip hopped (`hop_mm`, see
    /// `association.tip_hop_mm`), the centroid plus the fingertip's last offset from it.
    /// The fingertip's depth is still the frame's (the depth filter's own gate judges it:
    /// holding it on such frames too gave tall-user-far a false touch).
    fn pointer_measurement(&mut self, hop_mm: f32, b: &Blob, mm_per_px: f32) -> [f32; 2] {
        let offset = tip_offset(b);
        let held = self.hopped.take();
        let mm = |p: [f32; 2], q: [f32; 2]| (p[0] - q[0]).hypot(p[1] - q[1]) * mm_per_px;
        let kept = [0, 1].map(|a| b.centroid_px[a] + self.tip_offset_px[a]);
        let (d_raw, d_kept) = (mm(b.tip_px, self.predicted), mm(kept, self.predicted));
        let again = held.is_some_and(|h| mm(h, offset) <= hop_mm);
        let (a, last) = (b.area_px as f32, self.tip_offset_area_px as f32);
        let same_region = a <= HOP_AREA_RATIO * last && last <= HOP_AREA_RATIO * a;
        if hop_mm > 0.0 && d_raw > hop_mm && 2.0 * d_kept < d_raw && !again && same_region {
            self.hopped = Some(offset);
            return kept;
        }
        self.tip_offset_px = offset;
        self.tip_offset_area_px = b.area_px;
        b.tip_px
    }

    /// Who an event is about.
    pub fn who(&self) -> (u32, Side) {
        (self.id, self.side)
    }

    /// An event at the track's pointer and last screen position.
    pub fn emit(&self, sink: &mut EventSink, kind: EventKind) {
        sink.push(kind, self.who(), self.filter.position(), self.last_mapped);
    }
}

/// The fingertip's offset from the centroid of blob `b`, pixels.
/// Largest change of a hand's region area between frames, as a ratio, over which its
/// centroid still tells where the fingertip is (`association.tip_hop_mm`): a region that
/// grows or shrinks by half again took in or lost a part of the hand or arm (far-hover: a
/// hand 2.2 m away measured as its fingertip alone, 132 px, then with its forearm, 427 px),
/// and its centroid moved for that, not the hand.
const HOP_AREA_RATIO: f32 = 2.0;

fn tip_offset(b: &Blob) -> [f32; 2] {
    [0, 1].map(|a| b.tip_px[a] - b.centroid_px[a])
}

/// Every track, and the next id.
#[derive(Debug, Clone)]
pub struct Tracks {
    list: Vec<Track>,
    next_id: u32,
}

fn other(side: Side) -> Side {
    match side {
        Side::Left => Side::Right,
        Side::Right => Side::Left,
    }
}

impl Tracks {
    /// Room for `n` tracks.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            list: Vec::with_capacity(n),
            next_id: 1,
        }
    }

    /// Forgets every track; ids go on counting.
    pub fn clear(&mut self) {
        self.list.clear();
    }

    /// The tracks, by id once [`Tracks::confirm`] has run.
    pub fn iter_mut(&mut self) -> impl Iterator<Item = &mut Track> {
        self.list.iter_mut()
    }

    /// Predicts every track by `dt` and writes its gate into `gates`.
    pub fn predict(&mut self, cfg: &TrackerConfig, dt: f32, gates: &mut [Gate; MAX]) -> usize {
        for (g, tr) in gates.iter_mut().zip(&mut self.list) {
            if tr.missed == 0 {
                tr.last_px = tr.filter.position();
            }
            tr.predicted = tr.filter.predict(dt);
            tr.depth.predict(dt);
            *g = Gate::new(
                tr.last_px,
                tr.predicted,
                &cfg.association,
                tr.lost_s,
                tr.confirmed,
            );
            g.last_area_px = tr.tip_offset_area_px;
            g.depth = Some(DepthGate {
                last_mm: tr.last_tip_mm[2],
                predicted_mm: tr.depth.depth_mm(),
                sd_mm: tr.depth.sd_mm().hypot(tr.depth.noise_mm()),
                scatter_mm: tr.depth.noise_mm(),
                sigmas: cfg.association.depth_gate_sigmas,
            });
        }
        self.list.len().min(MAX)
    }

    /// Keeps a tentative track off either end of a limb ([`Blob::far_end_of`]) whose other
    /// end another track holds in `assignment` (by track, the blob each takes): it loses its
    /// measurement this frame, and so goes (a tentative track that misses a frame was a
    /// fragment). One limb has one hand. Two confirmed tracks both keep theirs: each has
    /// been a hand of its own for frames (two hands crossing, one lying against the other's
    /// forearm at its depth, can look like one limb for a moment). Two ends joined only by a
    /// forearm's surface ([`Blob::arm_of`]) are held to it only when a confirmed track holds
    /// one of them.
    pub fn one_per_limb(&self, assignment: &mut [Option<usize>; MAX], blobs: &[Blob]) {
        let n = self.list.len().min(MAX);
        for a in 0..n {
            for b in a + 1..n {
                let (Some(ia), Some(ib)) = (assignment[a], assignment[b]) else {
                    continue;
                };
                let ends = |i: usize, j: usize| blobs[i].far_end_of == Some(blobs[j].hand);
                let joined = |i: usize, j: usize| blobs[i].arm_of == Some(blobs[j].hand);
                let confirmed = (self.list[a].confirmed, self.list[b].confirmed);
                if ends(ia, ib) || ends(ib, ia) {
                    // The list is in id order: of two tentative tracks, the younger `b` yields.
                    match confirmed {
                        (true, true) => {}
                        (false, true) => assignment[a] = None,
                        _ => assignment[b] = None,
                    }
                } else if joined(ia, ib) || joined(ib, ia) {
                    // Joined by a forearm only: a confirmed track says which end is the hand;
                    // two tentative ones both stay until one is (a raised arm's elbow swings
                    // out in front of the hand for a frame or two: far-user-raise).
                    match confirmed {
                        (true, false) => assignment[b] = None,
                        (false, true) => assignment[a] = None,
                        _ => {}
                    }
                }
            }
        }
    }

    /// Which blobs the confirmed tracks took this frame (after [`Tracks::update`]).
    pub fn held(&self) -> [bool; MAX] {
        let mut held = [false; MAX];
        for tr in self.list.iter().filter(|t| t.confirmed) {
            if let Some(mi) = tr.matched.filter(|&mi| mi < MAX) {
                held[mi] = true;
            }
        }
        held
    }

    /// Takes this frame's assignment; returns which blobs were taken.
    pub fn update(
        &mut self,
        cfg: &TrackerConfig,
        assignment: &[Option<usize>; MAX],
        (blobs, cands): (&[Blob], &[Candidate]),
        dt: f32,
    ) -> [bool; MAX] {
        let mut taken = [false; MAX];
        let hop_mm = cfg.association.tip_hop_mm;
        for (tr, &m) in self.list.iter_mut().zip(assignment) {
            tr.matched = m;
            match m {
                Some(mi) => {
                    taken[mi] = true;
                    let scale = cands.get(mi).map_or(1.0, |c| c.mm_per_px);
                    let z = tr.pointer_measurement(hop_mm, &blobs[mi], scale);
                    tr.filter.update(Some(z));
                    tr.depth
                        .update(Some(blobs[mi].tip_mm[2]), blobs[mi].tip_noise_mm);
                    tr.missed = 0;
                    tr.lost_s = 0.0;
                    tr.last_tip_mm = blobs[mi].tip_mm;
                }
                None => {
                    tr.filter.update(None);
                    tr.depth.update(None, 0.0);
                    tr.hopped = None;
                    tr.missed += 1;
                    tr.lost_s += dt;
                }
            }
        }
        taken
    }

    /// Marks each track lost this frame that is hidden by a measured hand: its last
    /// position or its prediction within `gate_mm` of the hand's box.
    pub fn mark_hidden(
        &mut self,
        cfg: &TrackerConfig,
        blobs: &[Blob],
        cands: &[Candidate],
        taken: &[bool; MAX],
    ) {
        for tr in &mut self.list {
            tr.hidden = tr.matched.is_none()
                && blobs.iter().zip(cands).zip(taken).any(|((b, c), &t)| {
                    let margin = cfg.association.gate_mm / c.mm_per_px;
                    t && (in_box(b.bbox_px, margin, tr.last_px)
                        || in_box(b.bbox_px, margin, tr.predicted))
                });
        }
    }

    /// Drops tentative tracks that missed, and retires confirmed ones lost longer than
    /// `coast_s` or predicted outside the `image` (width, height, pixels: the hand has left
    /// the view, and cannot be seen again where the track predicts it); a coasting track
    /// also gives way to a new hand when every slot is taken (the hand it stood for is more
    /// likely that new one). `fresh`: measurements no track took.
    pub fn retire(
        &mut self,
        cfg: &TrackerConfig,
        image: [f32; 2],
        fresh: usize,
        sink: &mut EventSink,
    ) {
        let coast_s = cfg.association.coast_s;
        let hidden_coast_s = cfg.association.hidden_coast_s.max(coast_s);
        let outside =
            |p: [f32; 2]| !(0.0..image[0]).contains(&p[0]) || !(0.0..image[1]).contains(&p[1]);
        let expired = |t: &Track| {
            t.missed > 0
                && (outside(t.predicted)
                    || t.lost_s > if t.hidden { hidden_coast_s } else { coast_s })
        };
        self.list.retain(|tr| tr.confirmed || tr.missed == 0);
        let live = self.list.iter().filter(|t| !expired(t)).count();
        for _ in 0..(live + fresh).saturating_sub(cfg.max_hands) {
            let coasting = self
                .list
                .iter_mut()
                .filter(|t| t.missed > 0 && !expired(t))
                .max_by(|a, b| a.lost_s.total_cmp(&b.lost_s));
            match coasting {
                Some(t) => t.lost_s = f32::INFINITY,
                None => break,
            }
        }
        for tr in self.list.iter_mut().filter(|t| expired(t)) {
            if tr.touch.lost() {
                tr.emit(sink, EventKind::TouchUp);
            }
            tr.emit(sink, EventKind::Left);
        }
        self.list.retain(|t| !expired(t));
    }

    /// New tentative tracks for measurements nobody took, while there is room. Their side
    /// is settled when they are confirmed ([`Tracks::confirm`]).
    pub fn spawn(
        &mut self,
        cfg: &TrackerConfig,
        blobs: &[Blob],
        taken: &[bool; MAX],
        screen: &ScreenMap,
    ) {
        for (mi, b) in blobs.iter().enumerate() {
            if taken[mi] || self.list.len() >= cfg.max_hands {
                continue;
            }
            // Provisional: `confirm` settles it from where the hand is then.
            let side = Side::Right;
            let id = self.next_id;
            self.next_id += 1;
            self.list.push(Track {
                id,
                side,
                filter: PointFilter::new(&cfg.filter, b.tip_px),
                depth: DepthFilter::new(cfg.depth_filter, b.tip_mm[2], b.tip_noise_mm),
                touch: TouchTracker::default(),
                missed: 0,
                lost_s: 0.0,
                hidden: false,
                seen: 0,
                confirmed: false,
                predicted: b.tip_px,
                last_px: b.tip_px,
                last_tip_mm: b.tip_mm,
                last_mapped: screen.map(b.tip_mm),
                matched: Some(mi),
                tip_offset_px: tip_offset(b),
                tip_offset_area_px: b.area_px,
                hopped: None,
            });
        }
    }

    /// Counts a measured frame for each tentative track and confirms those measured
    /// `confirm_frames` in a row (`entered`); then orders the tracks by id.
    ///
    /// A confirmed track's side is settled then, and kept: the user faces the camera, so a
    /// hand on the image's right of `body_x` (the keyed body's mean column) is their left;
    /// a side a confirmed track holds goes to the other hand. Tentative tracks claim no side,
    /// so a fragment that never confirms (an elbow before the hand) cannot push the hand
    /// onto the wrong one.
    ///
    /// A track is confirmed after `confirm_frames` when its blob this frame stands clearly
    /// in front of the body (`body_mm`, none: not known), after `confirm_frames_at_body`
    /// otherwise (see [`crate::config::AssocConfig`]).
    pub fn confirm(
        &mut self,
        cfg: &TrackerConfig,
        (body_x, body_mm): (f32, Option<u16>),
        blobs: &[Blob],
        sink: &mut EventSink,
    ) {
        let a = &cfg.association;
        for i in 0..self.list.len() {
            let tr = &mut self.list[i];
            if tr.confirmed {
                continue;
            }
            tr.seen += 1;
            let at_body = body_mm.is_some_and(|body| {
                tr.matched.and_then(|mi| blobs.get(mi)).is_some_and(|b| {
                    (body as f32 - b.nearest_mm as f32) < cfg.depth_step.close_gap_mm
                })
            });
            let needed = if at_body {
                a.confirm_frames_at_body.max(a.confirm_frames)
            } else {
                a.confirm_frames
            };
            if tr.seen < needed {
                continue;
            }
            let by_position = if tr.last_px[0] > body_x {
                Side::Left
            } else {
                Side::Right
            };
            let held = self
                .list
                .iter()
                .any(|t| t.confirmed && t.side == by_position);
            let tr = &mut self.list[i];
            tr.side = if held {
                other(by_position)
            } else {
                by_position
            };
            tr.confirmed = true;
            tr.emit(sink, EventKind::Entered);
        }
        self.list.sort_unstable_by_key(|t| t.id);
    }
}

/// Which blobs no new track may start on: those `taken`, and one end of each limb whose
/// two ends were both segmented ([`Blob::far_end_of`]): its far end, or its first end when
/// a track took the far end. One limb has one hand; which end it is, the track that holds
/// one says (the nearer end changes from frame to frame with depth noise). With no track
/// on either, a new one starts on the end found first, the nearer.
///
/// Two ends joined only by a forearm's surface ([`Blob::arm_of`]: a hand held close in
/// front of the chest, its elbow bent forward below it, the wrist parted off by the band)
/// are held to one hand only by a confirmed track (`held`, by blob) on one of them: with
/// none, each may start a track of its own, as two unconnected regions would.
pub fn claimed(blobs: &[Blob], taken: &[bool; MAX], held: &[bool; MAX]) -> [bool; MAX] {
    let mut claimed = *taken;
    let index = |v: Option<u8>| v.and_then(|v| blobs.iter().position(|o| o.hand == v));
    for (i, b) in blobs.iter().enumerate().take(MAX) {
        claimed[i] |= b.weak;
        if let Some(j) = index(b.far_end_of) {
            if taken[i] {
                claimed[j] = true;
            } else {
                claimed[i] = true;
            }
        }
        if let Some(j) = index(b.arm_of).filter(|&j| j < MAX) {
            if held[j] {
                claimed[i] = true;
            } else if held[i] {
                claimed[j] = true;
            }
        }
    }
    claimed
}

/// Whether `p` lies in `bbox` (inclusive pixels) grown by `margin` pixels.
fn in_box(bbox: [u32; 4], margin: f32, p: [f32; 2]) -> bool {
    let [x0, y0, x1, y1] = bbox.map(|v| v as f32);
    p[0] >= x0 - margin && p[0] <= x1 + margin && p[1] >= y0 - margin && p[1] <= y1 + margin
}

/// A region's other end, as `take_other_ends` is given it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OtherEnd {
    /// The fingertip there, pixels.
    pub px: [f32; 2],
    /// The fingertip there, camera frame, mm.
    pub mm: [f32; 3],
    /// Its depth noise, as [`Blob::tip_noise_mm`], mm.
    pub noise_mm: f32,
    /// The pixel the region was grown from (its nearest sample), if known.
    pub seed_px: Option<[f32; 2]>,
}

/// Reads a blob's fingertip at its region's other end for a confirmed track that lost its
/// hand there, when that end lies within `hop_mm` of where the track predicts its hand. The
/// fingertip was read at the wrong end of one region: a forearm raised with its hand close
/// in front of the body bends the elbow toward the camera, and where the hand ramps into
/// the body through mixed pixels the region looks cut there, so the elbow looks like its
/// distal end (elbow-in-front). Two cases:
/// - the track is still (moving less than `hop_mm` a frame) and no blob's fingertip lies in
///   its gate: a short forearm's region, grown from the elbow (its nearest point), took in
///   the hand it goes on to;
/// - the blob's region more than doubled (`HOP_AREA_RATIO`) since the track's last one, its
///   fingertip lies beyond the hop, and the region was grown from its other end (its seed,
///   the nearest sample, within `hop_mm` of it): grown from the hand, the region took in the
///   forearm, and the fingertip was read at the forearm's end. Moving or not: the hand
///   decelerates as it comes to rest there.
///
/// Otherwise the region's other end is as likely where its extent cut it: near a moving hand
/// in a region grown from elsewhere (far-hover's raised forearm grown from its elbow, its
/// other end the wrist 70 mm behind the fingertip), or farther off (tap-grid's wrist).
pub fn take_other_ends(
    gates: &[Gate],
    blobs: &mut [Blob],
    (rays, hop_mm): (&PixelRays, f32),
    mut other_end: impl FnMut(&Blob) -> Option<OtherEnd>,
) {
    let off_mm =
        |g: &Gate, px: [f32; 2], z_mm: f32| g.distance_px(px) * rays.mm_per_px(z_mm.max(1.0));
    let n = blobs.len().min(MAX);
    // A blob whose region more than doubled since the track's last one, its fingertip beyond
    // the hop: the region took in something, and may have its fingertip at the wrong end.
    let grew_off = |g: &Gate, o: &Blob| {
        o.area_px as f32 > HOP_AREA_RATIO * g.last_area_px as f32
            && off_mm(g, o.tip_px, o.tip_mm[2]) > hop_mm
    };
    let in_gate = |g: &Gate, o: &Blob| {
        let near = g.admits(&candidate(o, |z| rays.mm_per_px(z))).is_some();
        g.confirmed && near && !grew_off(g, o)
    };
    // The confirmed tracks with no blob's fingertip in their gates (but for one that grew):
    // most frames none, and no other end is looked for.
    let mut lost = [false; MAX];
    for (l, g) in lost.iter_mut().zip(gates) {
        *l = g.confirmed && !(blobs[..n].iter()).any(|o| in_gate(g, o));
    }
    for i in 0..n {
        if !lost.contains(&true) {
            return;
        }
        let b = &blobs[i];
        if gates.iter().any(|g| in_gate(g, b)) {
            continue;
        }
        let Some(end) = other_end(b) else {
            continue;
        };
        let mm_per_px = rays.mm_per_px(end.mm[2]);
        let grown_there = end
            .seed_px
            .is_some_and(|s| (s[0] - end.px[0]).hypot(s[1] - end.px[1]) * mm_per_px <= hop_mm);
        let holds = |g: &Gate| {
            let still = g.is_still(mm_per_px);
            let took_in_arm = grew_off(g, b) && grown_there;
            (still || took_in_arm) && off_mm(g, end.px, end.mm[2]) <= hop_mm
        };
        if let Some(j) = (0..gates.len().min(MAX)).find(|&j| lost[j] && holds(&gates[j])) {
            lost[j] = false;
            let b = &mut blobs[i];
            (b.tip_px, b.tip_mm, b.tip_noise_mm) = (end.px, end.mm, end.noise_mm);
        }
    }
}

/// The candidates the association matches: each blob's fingertip and image scale.
pub fn candidates(
    blobs: &[Blob],
    mm_per_px: impl Fn(f32) -> f32,
    out: &mut [Candidate; MAX],
) -> usize {
    for (c, b) in out.iter_mut().zip(blobs) {
        *c = candidate(b, &mm_per_px);
    }
    blobs.len().min(MAX)
}

/// A blob's fingertip as the association gates it.
fn candidate(b: &Blob, mm_per_px: impl Fn(f32) -> f32) -> Candidate {
    Candidate {
        tip_px: b.tip_px,
        mm_per_px: mm_per_px(b.tip_mm[2].max(1.0)),
        z_mm: b.tip_mm[2],
        sd_mm: b.tip_noise_mm,
        weak: b.weak,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Blobs numbered 1, 2, 3 by the segmentation; 2 the far end of 1's limb.
    fn limb_and_a_hand() -> [Blob; 3] {
        let b = |hand, far_end_of| Blob {
            hand,
            far_end_of,
            ..Blob::default()
        };
        [b(1, None), b(2, Some(1)), b(3, None)]
    }

    fn taken(which: &[usize]) -> [bool; MAX] {
        let mut t = [false; MAX];
        which.iter().for_each(|&i| t[i] = true);
        t
    }

    #[test]
    fn a_new_track_starts_only_on_the_end_of_a_limb_found_first() {
        let blobs = limb_and_a_hand();
        assert_eq!(
            claimed(&blobs, &taken(&[]), &taken(&[]))[..3],
            [false, true, false]
        );
    }

    #[test]
    fn a_track_on_either_end_of_a_limb_claims_the_other() {
        let blobs = limb_and_a_hand();
        assert_eq!(
            claimed(&blobs, &taken(&[0]), &taken(&[]))[..3],
            [true, true, false]
        );
        assert_eq!(
            claimed(&blobs, &taken(&[1]), &taken(&[]))[..3],
            [true, true, false]
        );
    }

    #[test]
    fn a_weak_blob_starts_no_track() {
        let mut blobs = limb_and_a_hand();
        blobs[2].weak = true;
        assert_eq!(
            claimed(&blobs, &taken(&[0]), &taken(&[]))[..3],
            [true, true, true]
        );
    }

    /// A track whose fingertip was last measured on a region of `area_px` pixels at its
    /// centroid (offset 0), predicted at (114, 111) px.
    fn track_measured_on(area_px: u32) -> Track {
        let cfg = TrackerConfig::default();
        let mut tracks = Tracks::with_capacity(1);
        let screen = ScreenMap::new(&cfg.touch, [1.0, 1.0]);
        let b = Blob {
            area_px,
            ..Blob::default()
        };
        tracks.spawn(&cfg, &[b], &taken(&[]), &screen);
        let mut t = tracks.list[0];
        t.predicted = [114.0, 111.0];
        t
    }

    #[test]
    fn a_fingertip_is_held_as_a_hop_only_on_a_region_about_as_large_as_before() {
        // far-hover: a hand 2.2 m away (5.6 mm a pixel) measured as its fingertip alone,
        // then with its forearm: the fingertip stayed where it was, 21 px from the
        // prediction, and the centroid moved 17 px toward it with what the region took in.
        let blob = |area_px| Blob {
            area_px,
            tip_px: [133.0, 101.0],
            centroid_px: [119.0, 115.0],
            ..Blob::default()
        };
        let mm_per_px = 5.6;
        let grown = track_measured_on(132).pointer_measurement(30.0, &blob(427), mm_per_px);
        assert_eq!(
            grown,
            [133.0, 101.0],
            "a region 3.2 times as large: the fingertip"
        );
        let same = track_measured_on(400).pointer_measurement(30.0, &blob(427), mm_per_px);
        assert_eq!(same, [119.0, 115.0], "the same region: held as a hop");
    }

    /// elbow-in-front, noise seed 0, frame 23 (320×240, 44° across): the region grown from
    /// the elbow, 1210 mm away, took in the hand the track held at (141, 125) px; its
    /// fingertip was read at the elbow, 61 px (190 mm) below, its other end at the hand.
    fn elbow_read_as_the_fingertip() -> Blob {
        Blob {
            tip_px: [141.0, 186.0],
            tip_mm: [0.0, 0.0, 1210.0],
            tip_noise_mm: 9.0,
            ..Blob::default()
        }
    }

    /// A confirmed track's gate, last estimated at `px`, predicted at `to`.
    fn confirmed_gate(px: [f32; 2], to: [f32; 2]) -> Gate {
        let cfg = TrackerConfig::default();
        Gate::new(px, to, &cfg.association, 0.0, true)
    }

    /// Rays of a 320×240 image 44° across, as elbow-in-front's camera.
    fn zcam_rays() -> PixelRays {
        let mut rays = PixelRays::default();
        rays.prepare(&vts_camera::Intrinsics::from_hfov(320, 240, 44.0), 320, 240);
        rays
    }

    /// The blobs' fingertips after [`take_other_ends`] with the hand's other end at `end`,
    /// the regions grown from `seed_px`.
    fn turned_from(
        gate: Gate,
        mut blobs: Vec<Blob>,
        end: [f32; 2],
        seed_px: Option<[f32; 2]>,
    ) -> Vec<[f32; 2]> {
        let rays = zcam_rays();
        take_other_ends(&[gate], &mut blobs, (&rays, 30.0), |_| {
            Some(OtherEnd {
                px: end,
                mm: [0.0, 0.0, 1240.0],
                noise_mm: 12.0,
                seed_px,
            })
        });
        blobs.iter().map(|b| b.tip_px).collect()
    }

    /// [`turned_from`] with the regions grown from their fingertips' end.
    fn turned(gate: Gate, blobs: Vec<Blob>, end: [f32; 2]) -> Vec<[f32; 2]> {
        let seed = blobs.first().map(|b| b.tip_px);
        turned_from(gate, blobs, end, seed)
    }

    #[test]
    fn a_still_hand_lost_at_the_far_end_of_its_elbows_region_is_read_there() {
        let gate = confirmed_gate([141.0, 125.0], [141.0, 125.5]);
        let hand = [141.0, 126.0];
        let blobs = vec![elbow_read_as_the_fingertip()];
        assert_eq!(turned(gate, blobs.clone(), hand), vec![hand]);
        // Moving 15 px (46 mm) a frame, or the other end 20 px (61 mm) off: not the hand's.
        let moving = confirmed_gate([141.0, 125.0], [141.0, 140.0]);
        assert_eq!(turned(moving, blobs.clone(), hand), vec![[141.0, 186.0]]);
        assert_eq!(
            turned(gate, blobs.clone(), [141.0, 146.0]),
            vec![[141.0, 186.0]]
        );
        // A blob of its own where the track predicts its hand: that is the hand.
        let own = Blob {
            tip_px: [141.0, 125.2],
            tip_mm: [0.0, 0.0, 1240.0],
            ..Blob::default()
        };
        let both = vec![elbow_read_as_the_fingertip(), own];
        assert_eq!(
            turned(gate, both, hand),
            vec![[141.0, 186.0], [141.0, 125.2]]
        );
    }

    #[test]
    fn a_hand_whose_region_took_in_its_forearm_is_read_where_it_was_grown_from() {
        // Elbow-in-front, seed 0, frame 14: the hand coming to rest was measured on 336 px;
        // this frame's region, grown from the hand's nearest sample, took in the forearm
        // (1182 px) and its fingertip was read at the elbow, 60 px off, inside the gate.
        // The hand still moves 12 px (38 mm) a frame: not still by `hop_mm`.
        let mut gate = confirmed_gate([141.0, 114.0], [141.0, 126.0]);
        gate.last_area_px = 336;
        let elbow = Blob {
            area_px: 1182,
            ..elbow_read_as_the_fingertip()
        };
        let hand = [141.0, 127.0];
        let blobs = vec![elbow];
        assert_eq!(
            turned_from(gate, blobs.clone(), hand, Some(hand)),
            vec![hand]
        );
        // Grown from the elbow (far-hover's forearm, its top end the wrist), or about as
        // large as the track's last region: the fingertip stays.
        let at_elbow = Some(elbow.tip_px);
        assert_eq!(
            turned_from(gate, blobs.clone(), hand, at_elbow),
            vec![[141.0, 186.0]]
        );
        gate.last_area_px = 700;
        assert_eq!(
            turned_from(gate, blobs, hand, Some(hand)),
            vec![[141.0, 186.0]]
        );
    }

    #[test]
    fn a_blob_whose_fingertip_a_track_gates_is_not_turned_round() {
        let gate = confirmed_gate([141.0, 170.0], [141.0, 170.0]);
        let rays = zcam_rays();
        let mut blobs = [elbow_read_as_the_fingertip()];
        take_other_ends(&[gate], &mut blobs, (&rays, 30.0), |_| {
            panic!("the other end is looked for only when no track gates the fingertip")
        });
        assert_eq!(blobs[0].tip_px, [141.0, 186.0]);
    }

    #[test]
    fn a_far_end_whose_first_end_is_gone_is_a_hand_of_its_own() {
        let blobs = limb_and_a_hand();
        assert_eq!(
            claimed(&blobs[1..], &taken(&[]), &taken(&[]))[..2],
            [false, false]
        );
    }
}
