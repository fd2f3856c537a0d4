//! Depth-step segmentation: hands are compact regions grown from the nearest points.
//!
//! 1. The body's depth is the lower median of the keyed samples (one pixel in 16).
//! 2. Seeds are samples at least `seed_margin_mm` nearer than the body, and at least
//!    `seed_noise_sigmas` σ of their own depth noise ([`crate::noise`]), taken nearest first.
//!    A dark head at 2.6 m scatters by ±100 mm: its nearest sample stands out of the body
//!    by its noise alone, and its region (bounded by the empty room and by dropout) looked
//!    like a hand.
//! 3. From a seed a region grows 4-connected while the depth changes by at most `step_mm`
//!    between neighbours, stays within `band_mm` behind the seed, and within `extent_mm`
//!    of it across the image plane (in 3D, mm).
//! 4. The region's border is classified edge by edge: a step down to the background or to
//!    nothing is *clean*; a step toward something nearer is *occluded*; a neighbour within
//!    the step but beyond the band or the extent is *cut*; a neighbour outside the image is
//!    *edge* (so is one within `edge_margin_px` of it, where the median leaves no depth,
//!    and one the camera measured nothing at that begins a straight run of such pixels
//!    reaching the edge within `FADE_MM`: the dark periphery of a time-of-flight image).
//!    A hand is a region bounded mostly by clean edges: it is kept when its area is
//!    a hand's, less than `max_cut` of its border is cut, less than `max_occluded` is
//!    occluded, less than `max_edge` lies on the image's edge, it touches
//!    no region kept before (at any depth step: that would be the hand's own arm; the
//!    region is then recorded as that arm, so what touches it is passed over too), and its
//!    seed is not at the image's edge. A region that touches a kept one at least 100 mm
//!    (`DISTAL_MM`) from its seed, and goes on (cut edges and contacts) only on one side
//!    of it, is a second hand lying against the first one's forearm (crossing arms): its
//!    contacts count as cut, and it is judged as any other. A region rejected at the
//!    image's edge has its whole surface within the band passed over by these seeds (its
//!    other seeds would grow more of the same); an extremity on it is still tried (a face
//!    cut by the image's top is one surface with a hand held out sideways). A region too
//!    large or too cut is tried once more from the same seed with a band reaching 70 % of
//!    the way to the body, at most the full band (a hand held close to the body shows a
//!    shallower step), when the seed is at least `close_gap_mm` in front of the body
//!    (nearer, it is the torso's own front).
//!
//! A region behind a kept hand by more than half a band and within an arm's length of it
//! is that hand's forearm or elbow when the forearm's surface joins the two
//! ([`super::arm`], which also crosses a short patch the camera measured nothing at:
//! saturated fingers part a hand from its own wrist), and is not a hand. Among the nearest
//! seeds nothing else passes over a region for being behind a kept hand: a second hand
//! held 0.3 m behind the first and beside its forearm in the image is a hand
//! (interact-kinect).
//!
//! A region that meets a kept hand without a step on most of the contact
//! (`MIN_CONTINUOUS_CONTACT`), its seed at least `LIMB_END_MM` from the contact and
//! everything it goes on into on one side, is the far end of that hand's own limb, parted
//! from it only by the extent: a hand and its own elbow, both standing out toward the
//! camera (a forearm raised with the hand close in front of the shoulder bends the elbow
//! forward). Judged as any other region and, when it is one, kept as a hand marked as the
//! first one's far end ([`DepthStep::far_end_of`]); the tracker lets one track hold one of
//! the two ([`crate::tracks`]). Otherwise it is that hand's arm.
//!
//! A region that touches a kept hand can also be a second hand at that hand's depth whose
//! rest the kept region took in (two hands side by side with no step between them): its
//! seed is no more than half a band behind the kept hand's, a hand's length (`DISTAL_MM`)
//! from it and nearer than the kept pixels it touches, its region has at least
//! `MIN_FINGERTIP_PX` pixels but less than a hand's area, and it goes on only on one side.
//! The kept hand's pixels are then parted between the two fingertips ([`super::split`]),
//! and both are hands when both parts have a hand's area (two-hands-crossing).
//!
//! A region of fewer than `MIN_FINGERTIP_PX` pixels does not spend one of the frame's
//! attempts: it is a flying pixel or a speck of noise beside a hand, and a frame can hold
//! dozens (an attempt per speck left the second hand unfound).
//!
//! Every region is also held to `max_thickness_mm` (its largest inscribed disc), and an
//! edge onto nothing from a sample within a step of the key's far limit is *cut*, not
//! clean. When the nearest seeds leave hands to find, seeds at the geodesic extremities of
//! depth-continuous surfaces ([`super::extremity`]) are grown the same way and held to
//! more: no edge on the image's border, at most `max_invalid` of the border on samples
//! the camera measured nothing at unless a wrist's breadth of it is cut by the band or
//! the extent (the hand goes on into the forearm), no larger than an open hand, not more than
//! half a chest depth behind the body, and not within a forearm behind a kept hand. One
//! joined to a kept hand by the forearm's surface ([`super::arm`]) is that hand's arm when
//! behind it, and otherwise the other end of its limb ([`DepthStep::arm_of`]): a hand
//! waving beside the head with its elbow held out finds both ends at extremities
//! (elbow-out). An extremity nearer the body's middle along the surface than a hand on its
//! own ([`super::extremity::MIN_REACH_MM`]) that is no such end is kept as a weak hand
//! ([`DepthStep::weak`]): a hand only where a track expects it.
//!
//! A region smaller than a hand but otherwise one, of at least `MIN_FINGERTIP_PX` pixels,
//! is remembered as a fragment: a later region that meets it across a step toward the
//! camera takes it in and grows on from it. That is a fingertip pointing at the camera,
//! parted from its hand by the finger's steep side; the fingertip is then read on it. A
//! smaller one, of at least `MIN_FAR_FINGERTIP_PX` pixels and `MIN_FINGERTIP_MM2`, is taken
//! in the same way when it stands no more than a finger's length (`FINGER_MM`) nearer than
//! the region's own nearest point: a far hand's fingertip, 2–3 pixels broad, parted from the
//! palm by the mixed pixels at the finger's root.
//!
//! Seeds of either kind must pass the frame's amplitude test ([`crate::reflectivity`]):
//! a seed on a wrapped surface would spend an attempt.
//!
//! Regions kept are written into the mask as 1, 2, … in the order found.

use serde::{Deserialize, Serialize};

use super::{lower_median_in, SegmentStats};
use crate::geometry::{distance2, PixelRays};
use crate::image::{neighbours4, DepthImage, Image};
use crate::keying::KeyStats;
use crate::noise::SeedNoise;
use crate::reflectivity::Light;
use crate::TrackerError;

/// Forearm and hand, elbow to fingertip, mm: forearm 27 cm and hand 21 cm (ANSUR II 2012,
/// 95th percentiles of men).
const ARM_MM: f32 = 480.0;

/// Least length of the border of a hand found at an extremity, bordered by pixels the
/// camera measured nothing at, that the band or the extent cut (its wrist), mm: a hand at
/// the end of a limb goes on into the forearm; a fragment of a surface broken up by dropout,
/// or a piece of the body that ends all round, does not. Half the breadth of a small wrist
/// (5th percentile of women, 5 cm: ANSUR II 2012), so a forearm half hidden still counts.
/// On the real SR305 frames a chin parted from the neck by dropout (`30.png`) has 0 mm
/// and a shoulder beside the hand held in front of it (`110.png`) 6 mm; the hands the
/// library finds at extremities have 44 mm or more (1st percentile 53, median 80), the real
/// ADI hand 201 mm. (A fraction of the border, as this was, also rejects an open hand at a
/// range-gated camera's dark corner: its spread fingers make the border long.)
const MIN_WRIST_MM: f32 = 25.0;

/// Largest area of a hand found at an extremity, mm²: the palm with the fingers is about
/// 0.8 % of the body's surface (Rossiter et al. 1996, "How big is a hand?", Burns 22),
/// 184 cm² for a body of 2.3 m² (95th percentile of men), and the region grown from the
/// fingertips may take in the wrist up to the extent (a wrist 7 cm broad, 3 cm of it). An
/// elbow or a shoulder with its limb is larger (230–280 cm² in the simulated library; the
/// real ADI hand with its wrist and flying pixels is 186 cm²).
const EXTREMITY_MAX_AREA_MM2: f32 = 21_000.0;

/// Farthest a hand found at an extremity may be behind the body's depth, mm: a hand held
/// out sideways is in the shoulders' plane, at most half a chest depth behind the front of
/// the torso (chest depth is under 30 cm even for large men, ANSUR II 2012). Farther is an
/// elbow or an arm hanging behind the body, not a hand reaching toward the planes.
const EXTREMITY_MAX_BEHIND_MM: f32 = 150.0;

/// Least distance from a region's seed to where it meets a hand kept before for the region
/// to be a hand of its own (with `MIN_ONE_SIDED`), mm: its fingers and half its palm lie
/// between (a middle finger is 8 cm long and a palm 11 cm, ANSUR II 2012 medians), where a
/// kept hand's own arm meets it at the seed (the seed is the arm's point nearest the
/// camera, just past the hand).
const DISTAL_MM: f32 = 100.0;

/// Least resultant length, relative to their summed lengths, of the vectors from a region's
/// seed to where its surface goes on (cut edges and contacts) for the seed to be a distal
/// end: a hand goes on into its wrist only (near 1), a piece of a limb on both sides of
/// its seed (near 0).
const MIN_ONE_SIDED: f32 = 0.5;

/// Least fraction of a region's contacts with a kept hand that lie within the step for the
/// region to be that hand's own limb going on (see [`DepthStep::far_end_of`]). The far end
/// of the limb a kept hand's extent cut off meets it on the limb's surface: on the
/// far-hover user's raised forearm, 0.77–1 of the contact edges at the zcam's noise
/// (2.2 m). A second hand lying against the forearm lies on it or under it: 0.07–0.68 in
/// the crossing-hands scenarios.
const MIN_CONTINUOUS_CONTACT: f32 = 0.75;

/// Least distance from a region's seed to where it meets a kept hand, going on from it
/// without a step, for the region to be the far end of that hand's limb, mm. Where a kept
/// hand's own forearm goes on beyond its extent, it recedes from the hand: its nearest point,
/// the region's seed, lies at the contact (0–23 mm on far-hover's raised forearm at 2.2 m,
/// noise moving it). A region whose nearest point stands farther off comes back toward the
/// camera: the limb's other end (51–91 mm there, the elbow behind a hand or the hand
/// behind its elbow).
const LIMB_END_MM: f32 = 40.0;

/// Fewest pixels of a fragment nearer than a hand and beside it that is taken in as the
/// hand's fingertip, more than half a 5×5 window. A fingertip pointing at the camera, parted
/// from its hand by the finger's steep side, covers 25–40 pixels at 1 m (fast-taps); what
/// depth noise leaves beside a hand at 2 m and beyond is 1–11 pixels (far-user-raise), and
/// taken in it would read the fingertip 50–90 mm too near (a smaller fragment is taken in
/// only within `FINGER_MM` of the hand: `MIN_FAR_FINGERTIP_PX`).
const MIN_FINGERTIP_PX: usize = 13;

/// Fewest pixels of a smaller fragment that is taken in as a hand's fingertip when it stands
/// no more than `FINGER_MM` nearer than the hand's own nearest point and covers
/// `MIN_FINGERTIP_MM2`: more than half a 3×3 window, the smallest patch the default 3×3
/// median passes whole. At 2.2–2.6 m a finger
/// is 2–3 pixels broad (the zcam: 5.6 mm a pixel at 2.2 m), and the mixed pixels at its
/// root part its last 5–10 pixels from the palm (far-hover, tall-user-far); left out, the
/// fingertip is read on the palm's far corner, 50–90 mm off. Taken in, on the three far
/// scenarios' 9 runs (far-hover, far-user-raise, tall-user-far), 58 frames' fingertips
/// moved: 51 nearer the truth, 7 farther (specks of noise); the median error of those
/// frames 50 → 20 mm. 4 pixels gave far-user-raise a false touch; 8 found less.
const MIN_FAR_FINGERTIP_PX: usize = 5;

/// Least area of a smaller fragment (`MIN_FAR_FINGERTIP_PX`) taken in as a fingertip, mm²:
/// half a fingertip seen end on (16–20 mm across, about 250 mm²), as the median leaves it.
/// With the zcam at 320×240 that is 16 pixels at 1 m, more than `MIN_FINGERTIP_PX`: the
/// smaller fragments taken in lie 1.8 m away or farther, where 5 pixels cover 100 mm².
/// Nearer, a few pixels standing out of a hand are a speck of noise, not a fingertip.
const MIN_FINGERTIP_MM2: f32 = 100.0;

/// How much nearer than the hand's own nearest point (the seed of the region taking it in)
/// a smaller fragment (`MIN_FAR_FINGERTIP_PX`) may stand to be its fingertip, mm: a finger's
/// length, 8 cm for the median middle finger (ANSUR II 2012) and 10 cm for long hands.
const FINGER_MM: f32 = 100.0;

/// Most smaller fragments remembered a frame (`MIN_FAR_FINGERTIP_PX`): they spend no
/// attempt, so a noisy frame may hold many; a warm tracker never allocates for them.
const MAX_SMALL_FRAGMENTS: usize = 32;

/// Most surfaces passed over for the image's edge remembered a frame, so a warm tracker
/// never allocates for them; an extremity on a surface passed over beyond these is not
/// tried, as one on a region grown is not.
const MAX_PASSED_OVER: usize = 32;

/// How far short of the image's edge a surface may end, with nothing measured between, and
/// still be cut by it, mm on the image plane: half a small wrist's breadth, as
/// [`MIN_WRIST_MM`]. A time-of-flight camera's emitter and lens leave its periphery the
/// darkest part of the image (cos^n of the angle off the axis), so a surface running out
/// of the view drops out a few pixels before the edge: on elbow-out, a forearm held out
/// toward the left edge at 1.3 m ends 2–5 px (10–25 mm) short of it on a Zcam, a round
/// end that passed for a hand's.
const FADE_MM: f32 = 25.0;

/// Whether the pixel `q` with nothing measured, beside `p` of a region, begins a straight
/// run of pixels with nothing measured that reaches the image's edge (within `margin` of
/// the border) in at most `fade_px` pixels, going on from `p` through `q`.
fn fades_into_edge(
    raw: &[u16],
    (w, h): (usize, usize),
    (qx, qy): (usize, usize),
    (px, py): (usize, usize),
    margin: usize,
    fade_px: usize,
) -> bool {
    let inside = |v: isize, n: usize| v >= margin as isize && v + (margin as isize) < n as isize;
    let (dx, dy) = (qx as isize - px as isize, qy as isize - py as isize);
    let (mut x, mut y) = (qx as isize, qy as isize);
    for _ in 0..=fade_px {
        if !inside(x, w) || !inside(y, h) {
            return true;
        }
        if raw[y as usize * w + x as usize] != 0 {
            return false;
        }
        x += dx;
        y += dy;
    }
    false
}

/// Adds `d` (image plane, mm) to `onward[..2]` and its length to `onward[2]`. The length is
/// `max + 0.4·min` of the components, within 8 % of the Euclidean: a region's border can
/// hold thousands of cut edges, and a square root and a division each would cost a third
/// of the growth.
fn add_onward(onward: &mut [f32; 3], d: [f32; 2]) {
    let (a, b) = (d[0].abs(), d[1].abs());
    onward[0] += d[0];
    onward[1] += d[1];
    onward[2] += a.max(b) + 0.4 * a.min(b);
}

/// Adds the point `p` to the sums `at[..3]` and counts it in `at[3]`.
fn add_point(at: &mut [f32; 4], p: [f32; 3]) {
    (0..3).for_each(|a| at[a] += p[a]);
    at[3] += 1.0;
}

/// Whether a point `p` is more than half a band behind the kept hand's seed `k` and within
/// an arm's length of it: where that hand's elbow can be.
fn behind_within_arm(p: [f32; 3], k: [f32; 3], band_mm: f32) -> bool {
    p[2] - k[2] > 0.5 * band_mm && distance2(p, k) < ARM_MM * ARM_MM
}

/// Nearest seeds tried a frame when looking for `max_hands` hands.
fn attempts_for(max_hands: usize) -> usize {
    4 * max_hands + 4
}

/// Settings of the depth-step segmentation (all lengths mm, areas mm²).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DepthStepConfig {
    /// How much nearer than the body a seed must be.
    pub seed_margin_mm: f32,
    /// How many σ of its own depth noise a seed must also stand in front of the body,
    /// σ being the raw depth's scatter at the seed's amplitude in this frame
    /// ([`crate::noise`]); 0 turns the test off, as does a frame without amplitude. The
    /// nearest sample of a large noisy surface is its noise's extreme: on a dark head
    /// 2.6 m away the 3×3 median's nearest sample stands 80–140 mm in front of the body
    /// (far-dark-skin); at 2.0 σ one still passed on one seed of three, at 2.2 none did.
    /// A hand's own dim fingertip can be passed over too; the region then grows from the
    /// hand's next nearest sample.
    pub seed_noise_sigmas: f32,
    /// Largest depth change between neighbouring samples of one region.
    pub step_mm: f32,
    /// Depth a region may reach behind its seed.
    pub band_mm: f32,
    /// Distance from the seed a region may reach across the image plane.
    pub extent_mm: f32,
    /// Smallest area of a hand.
    pub min_area_mm2: f32,
    /// Largest area of a hand.
    pub max_area_mm2: f32,
    /// Largest fraction of the border cut by the band, the extent or the image border.
    pub max_cut: f32,
    /// Largest cut fraction when retrying close to the body.
    pub max_cut_close: f32,
    /// Least depth a seed must stand in front of the body to be retried close to it. The
    /// front of the torso itself stands out of the body's median depth: the chest and the
    /// belly by 56–77 mm on a simulated user at 2.4 m (chest and waist depths of 25–30 cm,
    /// ANSUR II 2012, against the legs and arms further back), so a nearer seed with no
    /// step around it is the torso, not a hand held against it.
    pub close_gap_mm: f32,
    /// Largest fraction of the border that steps toward something nearer.
    pub max_occluded: f32,
    /// Largest fraction of the border on the image's edge (more is an arm entering the
    /// view, or a hand half out of it).
    pub max_edge: f32,
    /// Seeds this close to the image border (pixels) are not hands, and a region reaching
    /// this close has reached the edge (at least 1; the default 2 covers the 5×5 median's
    /// border).
    pub edge_margin_px: u32,
    /// Largest thickness of a hand: the diameter of the largest disc inside the region,
    /// mm. A palm is at most 9.8 cm
    /// broad (hand breadth, ANSUR II 2012, 95th percentile of men), 11.5 cm with the
    /// thumb; a head at least 13.9 cm (head breadth, 5th percentile of women), a desk or a
    /// wall far more.
    pub max_thickness_mm: f32,
    /// Largest fraction of the border of a hand found at an extremity that borders pixels
    /// the camera measured nothing at (its silhouette then comes from dropout, not from
    /// the hand: a fragment of a dark or grazing surface). Hands nearer than the body are
    /// not held to it: a short-range camera measures nothing behind them.
    pub max_invalid: f32,
    /// Also seed at the extremities of depth-continuous surfaces (a hand held out
    /// sideways at the body's depth; see [`super::extremity`]).
    pub extremities: bool,
}

impl Default for DepthStepConfig {
    fn default() -> Self {
        Self {
            seed_margin_mm: 40.0,
            seed_noise_sigmas: 2.2,
            step_mm: 40.0,
            band_mm: 130.0,
            extent_mm: 180.0,
            min_area_mm2: 2000.0,
            max_area_mm2: 40_000.0,
            max_cut: 0.5,
            max_cut_close: 0.9,
            close_gap_mm: 100.0,
            max_occluded: 0.25,
            max_edge: 0.05,
            edge_margin_px: 2,
            max_thickness_mm: 125.0,
            max_invalid: 0.3,
            extremities: true,
        }
    }
}

/// Scratch of the depth-step segmentation.
#[derive(Debug, Clone, Default)]
pub struct DepthStep {
    sample: Vec<u16>,
    hist: Vec<u32>,
    /// Seed pixels in raster order, then (`by_depth`) nearest first.
    seeds: Vec<u32>,
    by_depth: Vec<u32>,
    /// Stamp per pixel: which region attempt visited it.
    stamp: Vec<u32>,
    next_stamp: u32,
    region: Vec<u32>,
    /// Stamps of the regions kept this frame and of the arms that touch them, in order.
    kept: Vec<u32>,
    /// Stamps of this frame's regions smaller than a hand ([`Verdict::Small`]).
    fragments: Vec<u32>,
    /// Stamps of the surfaces passed over this frame for reaching the image's edge
    /// ([`DepthStep::visit_surface`]): no depth-step seed is taken there, but an extremity
    /// may still be (a hand on the same surface as a head cut by the image's top).
    passed_over: Vec<u32>,
    /// Stamps and seed depths (mm) of this frame's smaller fragments, of
    /// `MIN_FAR_FINGERTIP_PX` pixels up to `MIN_FINGERTIP_PX`.
    small_fragments: Vec<(u32, u16)>,
    /// The kept regions' seeds (their nearest points), camera frame, mm.
    kept_seeds: Vec<[f32; 3]>,
    /// The kept regions' wrists (see [`DepthStep::wrist`]).
    kept_wrists: Vec<Option<[f32; 3]>>,
    /// The wrist of the region grown last.
    grown_wrist: Option<[f32; 3]>,
    /// The kept hands' stamps and seed pixels, in the order kept (mask value − 1).
    kept_hands: Vec<(u32, u32)>,
    /// Per kept hand (mask value − 1), the mask value of the hand kept before whose limb it
    /// goes on from (see [`DepthStep::far_end_of`]).
    kept_far_end_of: Vec<Option<u8>>,
    /// Per kept hand, the mask value of the hand kept before that its region is joined to
    /// by a forearm's surface (see `is_kept_arm`), if any.
    kept_arm_of: Vec<Option<u8>>,
    /// Per kept hand, whether it is one only where a track expects it (see
    /// [`DepthStep::weak`]).
    kept_weak: Vec<bool>,
    /// Whether the region grown last is kept as a weak hand ([`DepthStep::weak`]).
    grown_weak: bool,
    /// Whether the region grown last, distal to a kept hand, goes on into it without a step
    /// on most of the contact (that hand's own surface, cut off by its extent).
    grown_continues: bool,
    /// Whether the region grown last is judged as a hand only as the far end of a kept
    /// hand's limb (nearer its contact than `DISTAL_MM`): if it is not one, it is that
    /// hand's arm.
    grown_limb_end: bool,
    /// The mask value of the kept hand the region grown last is joined to by a forearm's
    /// surface without being behind it (see `is_kept_arm`), if it is.
    grown_arm_of: Option<u8>,
    /// The region grown last: the stamp of the first kept region it touched, and the
    /// smallest depth of the kept pixels it touched, mm.
    grown_contact: Option<(u32, u16)>,
    /// Whether all the region grown last goes on into lies on one side of its seed, and
    /// its area, mm².
    grown_one_sided: bool,
    grown_area_mm2: f32,
    /// Chamfer distances over the bounding box of the region being measured.
    runs: Vec<u16>,
    /// The key's far limit this frame, mm.
    key_far_mm: f32,
    extremities: super::extremity::Extremities,
    arm: super::arm::ArmWalk,
    parting: super::split::Parting,
}

/// What a grown region is, which decides the retry and what its surface becomes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Verdict {
    Hand,
    TooBigOrCut,
    /// Reaches the image's edge (more than `max_edge` of the border), or seeded there.
    AtEdge,
    /// Touches a hand kept before: its arm (or the body behind it).
    Joins,
    /// Smaller than a hand, and otherwise one: a fingertip that a steep step parts from its
    /// hand (a finger pointing at the camera), to be taken in by the hand grown next to it.
    Small,
    No,
}

impl DepthStep {
    fn fresh_stamp(&mut self) -> u32 {
        if self.next_stamp == u32::MAX {
            self.stamp.fill(0);
            self.kept.clear();
            self.fragments.clear();
            self.passed_over.clear();
            self.small_fragments.clear();
            self.next_stamp = 0;
        }
        self.next_stamp += 1;
        self.next_stamp
    }

    /// Segments `depth` (keyed, filtered) into `mask`, finding at most `max_hands` hands;
    /// `raw` is the depth before keying (0 where the camera measured nothing), `light` the
    /// reflectivity test seeds must pass (`None`: off).
    #[allow(clippy::too_many_arguments)]
    pub fn segment(
        &mut self,
        cfg: &DepthStepConfig,
        depth: &DepthImage,
        raw: &DepthImage,
        light: Option<Light<'_>>,
        noise: Option<SeedNoise<'_>>,
        key: &KeyStats,
        rays: &PixelRays,
        max_hands: usize,
        mask: &mut Image<u8>,
    ) -> Result<SegmentStats, TrackerError> {
        depth.check_same_size(mask, "depth-step segmentation")?;
        depth.check_same_size(raw, "depth-step segmentation (raw depth)")?;
        let (w, h) = (depth.width(), depth.height());
        mask.fill(0);
        if self.stamp.len() != w * h {
            self.stamp.clear();
            self.stamp.resize(w * h, 0);
            self.next_stamp = 0;
        }
        self.kept.clear();
        self.kept_seeds.clear();
        self.kept_wrists.clear();
        self.kept_hands.clear();
        self.kept_far_end_of.clear();
        self.kept_arm_of.clear();
        self.kept_weak.clear();
        self.fragments.clear();
        self.passed_over.clear();
        self.small_fragments.clear();
        self.small_fragments.reserve(MAX_SMALL_FRAGMENTS);
        // Worst cases, once: a warm tracker never allocates here.
        // As many weak hands again as hands (see `extremity_hands`).
        let kept_most = 2 * max_hands;
        self.kept.reserve(attempts_for(max_hands) + kept_most);
        self.fragments.reserve(attempts_for(max_hands) + max_hands);
        self.passed_over.reserve(MAX_PASSED_OVER);
        self.kept_seeds.reserve(kept_most);
        self.kept_wrists.reserve(kept_most);
        self.kept_hands.reserve(kept_most);
        self.kept_far_end_of.reserve(kept_most);
        self.kept_arm_of.reserve(kept_most);
        self.kept_weak.reserve(kept_most);
        self.region.clear();
        self.region.reserve(w * h);
        self.seeds.clear();
        self.seeds.reserve(w * h);
        self.by_depth.reserve(w * h);
        super::seed_order::reserve(&mut self.hist);
        if cfg.extremities {
            self.extremities.prepare(w, h);
        }
        self.arm.prepare(w * h);
        self.parting.prepare(w * h);
        self.key_far_mm = key.far_mm as f32;
        let frame_first_stamp = self.next_stamp + 1;

        self.sample.clear();
        for (y, span) in key.spans.iter().enumerate().step_by(4) {
            if let Some((a, b)) = *span {
                let row = depth.row(y);
                self.sample.extend(
                    row[a as usize..=b as usize]
                        .iter()
                        .step_by(4)
                        .copied()
                        .filter(|&z| z != 0),
                );
            }
        }
        let (lo, hi) = (
            self.sample.iter().copied().min().unwrap_or(1),
            self.sample.iter().copied().max().unwrap_or(0),
        );
        let Some(body) = lower_median_in(&self.sample, lo, hi, &mut self.hist) else {
            return Ok(SegmentStats::default());
        };
        // Seeds: 1 <= z <= limit, i.e. z − 1 < limit in wrapping arithmetic (0 wraps high).
        let limit = (body as f32 - cfg.seed_margin_mm).max(0.0) as u16;
        self.seeds.clear();
        for (y, span) in key.spans.iter().enumerate() {
            let Some((a, b)) = *span else { continue };
            let row = &depth.row(y)[a as usize..=b as usize];
            for (ci, chunk) in row.chunks(16).enumerate() {
                // Most chunks hold no seed: test the whole chunk at once (vectorised) first.
                if !chunk
                    .iter()
                    .fold(false, |any, &z| any | (z.wrapping_sub(1) < limit))
                {
                    continue;
                }
                let x0 = a as usize + ci * 16;
                for (i, &z) in chunk.iter().enumerate() {
                    if z.wrapping_sub(1) < limit {
                        self.seeds.push((y * w + x0 + i) as u32);
                    }
                }
            }
        }

        super::seed_order::nearest_first(
            &self.seeds,
            depth.data(),
            &mut self.hist,
            &mut self.by_depth,
        );
        let attempts = attempts_for(max_hands);
        let mut found = 0u32;
        let mut next = 0;
        let mut spent = 0;
        while spent < attempts {
            if found as usize >= max_hands {
                break;
            }
            // The nearest seed no region of this frame has visited and that passes the
            // amplitude test (visits only accumulate within a frame, so the cursor never
            // goes back; the test is made only for seeds the cursor reaches).
            while self.by_depth.get(next).is_some_and(|&s| {
                self.stamp[s as usize] >= frame_first_stamp
                    || light.is_some_and(|l| !l.lit(s as usize % w, s as usize / w))
            }) {
                next += 1;
            }
            let Some(&seed) = self.by_depth.get(next) else {
                break;
            };
            let seed_z = depth.data()[seed as usize];
            let gap = body as f32 - seed_z as f32;
            if noise.is_some_and(|n| gap < n.least_gap_mm(seed as usize)) {
                // Within its own noise of the body: no hand starts here.
                next += 1;
                continue;
            }
            let sp = rays.point_mm(seed as usize % w, seed as usize / w, seed_z as f32);
            let mut verdict =
                self.grow(cfg, depth, raw, rays, seed, cfg.band_mm, cfg.max_cut, false);
            if verdict == Verdict::TooBigOrCut && gap >= cfg.close_gap_mm {
                // Close to the body: keep to the part well in front of it, and expect the
                // band to cut much of the border (the hand goes on behind it).
                let band = (0.7 * gap).min(cfg.band_mm).max(cfg.step_mm);
                verdict = self.grow(cfg, depth, raw, rays, seed, band, cfg.max_cut_close, false);
            }
            if verdict == Verdict::Hand && self.is_kept_arm(cfg, depth, rays, sp) {
                verdict = Verdict::No;
            }
            if verdict != Verdict::Hand && self.grown_limb_end {
                verdict = Verdict::Joins;
            }
            if verdict == Verdict::Hand || self.region.len() >= MIN_FINGERTIP_PX {
                spent += 1;
            }
            if verdict == Verdict::Hand {
                found += 1;
                self.keep(sp, found, mask);
            } else if verdict == Verdict::Joins {
                if self.parts_a_touching_hand(cfg, depth, rays, (seed, sp), found + 1, mask) {
                    found += 1;
                } else {
                    // A kept hand's arm: what touches it is that hand's too.
                    self.kept.push(self.next_stamp);
                }
            } else if verdict == Verdict::Small && self.region.len() >= MIN_FINGERTIP_PX {
                self.fragments.push(self.next_stamp);
            } else if verdict == Verdict::Small
                && self.region.len() >= MIN_FAR_FINGERTIP_PX
                && self.grown_area_mm2 >= MIN_FINGERTIP_MM2
                && self.small_fragments.len() < MAX_SMALL_FRAGMENTS
            {
                self.small_fragments.push((self.next_stamp, seed_z));
            } else if verdict == Verdict::AtEdge {
                // The rest of this surface within the band is cut by the image's edge too:
                // its seeds would grow more of the same (a desk's front edge along the image
                // bottom would spend every attempt).
                self.visit_surface(depth, seed, seed_z as f32 + cfg.band_mm, cfg.step_mm);
            }
        }
        if cfg.extremities && (found as usize) < max_hands {
            found = self.extremity_hands(
                cfg,
                (depth, raw, light),
                body,
                rays,
                max_hands,
                found,
                frame_first_stamp,
                mask,
            );
        }
        Ok(SegmentStats {
            body_mm: Some(body),
            found,
        })
    }

    /// Hands at the extremities of depth-continuous surfaces, after the `found` ones.
    #[allow(clippy::too_many_arguments)]
    fn extremity_hands(
        &mut self,
        cfg: &DepthStepConfig,
        (depth, raw, light): (&DepthImage, &DepthImage, Option<Light<'_>>),
        body_mm: u16,
        rays: &PixelRays,
        max_hands: usize,
        mut found: u32,
        frame_first_stamp: u32,
        mask: &mut Image<u8>,
    ) -> u32 {
        let w = depth.width();
        let m = (cfg.edge_margin_px as usize).max(1);
        self.extremities
            .find(depth, rays, cfg.step_mm, m, cfg.max_area_mm2);
        // Weak hands (see `DepthStep::weak`) do not count toward `max_hands`; at most as
        // many again are kept.
        let mut weak = 0;
        for i in 0..self.extremities.seeds.len() {
            if found as usize - weak >= max_hands || weak >= max_hands {
                break;
            }
            let seed = self.extremities.seeds[i];
            let stamp = self.stamp[seed as usize];
            if stamp >= frame_first_stamp && !self.passed_over.contains(&stamp) {
                continue; // tried already, from a nearer seed
            }
            if light.is_some_and(|l| !l.lit(seed as usize % w, seed as usize / w)) {
                continue; // a wrapped surface
            }
            let z = depth.data()[seed as usize] as f32;
            if z > body_mm as f32 + EXTREMITY_MAX_BEHIND_MM {
                continue; // an elbow or an arm behind the body
            }
            let sp = rays.point_mm(seed as usize % w, seed as usize / w, z);
            // Within a forearm and a hand of a kept hand: its own fingers, or (behind it) its
            // elbow, which ends the body's surface when the forearm points at the camera.
            let own_arm = self.kept_seeds.iter().any(|k| {
                distance2(sp, *k) < cfg.extent_mm * cfg.extent_mm
                    || behind_within_arm(sp, *k, cfg.band_mm)
            });
            if own_arm {
                continue;
            }
            let v = self.grow(cfg, depth, raw, rays, seed, cfg.band_mm, cfg.max_cut, true);
            // Joined to a kept hand by the forearm: that hand's arm when behind it, else the
            // other end of its limb (`arm_of`). What reaches less far than a hand on its own
            // and is no such end is a weak hand.
            if v == Verdict::Hand && !self.is_kept_arm(cfg, depth, rays, sp) {
                let reaches = self.extremities.reach_mm[i] >= super::extremity::MIN_REACH_MM;
                self.grown_weak = !reaches && self.grown_arm_of.is_none();
                weak += self.grown_weak as usize;
                found += 1;
                self.keep(sp, found, mask);
            }
        }
        found
    }

    /// Marks visited the depth-continuous surface around `seed` nearer than `far_mm`
    /// (neighbours within `step_mm`), so that none of its samples seeds another attempt.
    fn visit_surface(&mut self, depth: &DepthImage, seed: u32, far_mm: f32, step_mm: f32) {
        let stamp = self.fresh_stamp();
        if self.passed_over.len() < MAX_PASSED_OVER {
            self.passed_over.push(stamp);
        }
        let (w, h) = (depth.width(), depth.height());
        let d = depth.data();
        self.region.clear();
        self.region.push(seed);
        self.stamp[seed as usize] = stamp;
        let mut head = 0;
        while head < self.region.len() {
            let p = self.region[head] as usize;
            head += 1;
            let zp = d[p] as f32;
            for (inside, q) in neighbours4(p, w, h) {
                if !inside || self.stamp[q] == stamp || self.kept.contains(&self.stamp[q]) {
                    continue;
                }
                let zq = d[q] as f32;
                if d[q] == 0 || zq > far_mm || (zq - zp).abs() > step_mm {
                    continue;
                }
                self.stamp[q] = stamp;
                self.region.push(q as u32);
            }
        }
    }

    /// Whether the region just grown, seeded at `seed_mm`, is the arm of a hand kept
    /// before: behind it by more than half a band, within an arm's length of it and joined
    /// to it by the forearm's surface ([`super::arm`]). A region so joined that is not
    /// behind it is the other end of that hand's limb, both ends standing out toward the
    /// camera (an elbow bent forward below a hand held close in front of the chest, the
    /// wrist between them parted off by the band): it is recorded as joined to it
    /// ([`DepthStep::arm_of`]), and is judged as any other region.
    fn is_kept_arm(
        &mut self,
        cfg: &DepthStepConfig,
        depth: &DepthImage,
        rays: &PixelRays,
        seed_mm: [f32; 3],
    ) -> bool {
        if self.kept.is_empty() {
            return false;
        }
        let behind_near = self
            .kept_seeds
            .iter()
            .any(|k| behind_within_arm(seed_mm, *k, cfg.band_mm));
        let reached = self.arm.reaches(
            depth,
            rays,
            &self.region,
            &self.stamp,
            &self.kept,
            cfg.step_mm,
            ARM_MM,
        );
        if behind_near {
            return reached.is_some();
        }
        self.grown_arm_of = reached
            .and_then(|st| self.kept_hands.iter().position(|h| h.0 == st))
            .map(|j| j as u8 + 1);
        false
    }

    /// Whether the region just grown, seeded at `seed` (pixel, camera-frame mm), which
    /// touches a kept hand, is a second hand that meets it at its depth
    /// ([`super::split`]): then the kept hand's pixels are parted between the two
    /// fingertips and the second is kept as hand number `n`.
    fn parts_a_touching_hand(
        &mut self,
        cfg: &DepthStepConfig,
        depth: &DepthImage,
        rays: &PixelRays,
        (seed, seed_mm): (u32, [f32; 3]),
        n: u32,
        mask: &mut Image<u8>,
    ) -> bool {
        let Some((stamp, nearest_touched)) = self.grown_contact else {
            return false;
        };
        let Some(j) = self.kept_hands.iter().position(|h| h.0 == stamp) else {
            return false;
        };
        let first = j as u8 + 1;
        let seed_z = depth.data()[seed as usize];
        let within =
            |p: Option<[f32; 3]>| p.is_some_and(|p| distance2(p, seed_mm) < DISTAL_MM * DISTAL_MM);
        // A second hand at the first's depth: its fingertip no more than half a band
        // behind the first's (what lies farther back is taken for the first's arm, see
        // `is_kept_arm`) and nearer than what it touches (a piece of the first's forearm
        // recedes from the hand, so it is farther), a hand's length from the first's
        // fingertip, a fingertip's pixels at least, with less than a hand's area left to
        // it (the kept region took the rest) and everything it goes on into on one side.
        let first_z = self.kept_seeds[j][2];
        if seed_z >= nearest_touched
            || seed_mm[2] - first_z > 0.5 * cfg.band_mm
            || within(Some(self.kept_seeds[j]))
            || self.region.len() < MIN_FINGERTIP_PX
            || self.grown_area_mm2 >= cfg.min_area_mm2
            || !self.grown_one_sided
            || mask.data()[self.kept_hands[j].1 as usize] != first
        {
            return false;
        }
        let mm_per_px = rays.mm_per_px(1.0);
        let parts = self.parting.part(
            mask,
            depth,
            (first, self.kept_hands[j].1),
            (n as u8, seed),
            &self.region,
            mm_per_px * mm_per_px,
        );
        if parts.first_mm2 < cfg.min_area_mm2 || parts.second_mm2 < cfg.min_area_mm2 {
            self.parting.undo(mask, first, n as u8, &self.region);
            return false;
        }
        self.kept.push(self.next_stamp);
        self.kept_seeds.push(seed_mm);
        // The first hand's cuts took in the second's: neither wrist is known.
        self.kept_wrists[j] = None;
        self.kept_wrists.push(None);
        self.kept_hands.push((self.next_stamp, seed));
        self.kept_far_end_of.push(None);
        self.kept_arm_of.push(None);
        self.kept_weak.push(false);
        true
    }

    /// Where hand number `n` (its mask value) of the last frame goes on into its forearm:
    /// the mean of the samples beyond its border that the band or the extent cut off (and
    /// of its contacts with a kept hand's arm, for a hand lying against one), camera frame,
    /// mm. `None` when nothing was cut, or the cuts lie all round it rather than on one
    /// side (no one direction is the wrist's).
    pub fn wrist(&self, n: u8) -> Option<[f32; 3]> {
        self.kept_wrists
            .get((n as usize).checked_sub(1)?)
            .copied()
            .flatten()
    }

    /// The pixel hand number `n` (its mask value) of the last frame was grown from: its
    /// nearest sample, or the extremity it was seeded at.
    pub fn seed(&self, n: u8) -> Option<u32> {
        self.kept_hands
            .get((n as usize).checked_sub(1)?)
            .map(|h| h.1)
    }

    /// The mask value of the hand kept before that hand number `n` of the last frame is
    /// joined to by a forearm's surface within an arm's length, not being behind it: the
    /// other end of that hand's limb, or the hand at the other end of it (a hand held close
    /// in front of the chest with its elbow bent forward below it, the wrist between them
    /// parted off by the band). Which of the two is the hand, the track that holds one says
    /// ([`crate::tracks::claimed`]).
    pub fn arm_of(&self, n: u8) -> Option<u8> {
        self.kept_arm_of
            .get((n as usize).checked_sub(1)?)
            .copied()
            .flatten()
    }

    /// The mask value of the hand kept before whose limb hand number `n` of the last frame
    /// is the far end of, if it is one: it met that hand at least `LIMB_END_MM` from its
    /// own seed and went on into it without a step on at least `MIN_CONTINUOUS_CONTACT` of
    /// the contact. That is one limb whose two ends both stand out toward the camera, parted
    /// only by the first one's extent: a hand and its own elbow (a forearm raised with the
    /// hand held close in front of the shoulder, the elbow bent forward). A second hand
    /// lying against a forearm meets it mostly across a step. Which end is the hand the
    /// depth of one frame cannot say (the nearer one changes with noise); the tracker's
    /// tracks can ([`crate::tracks`]).
    pub fn far_end_of(&self, n: u8) -> Option<u8> {
        self.kept_far_end_of
            .get((n as usize).checked_sub(1)?)
            .copied()
            .flatten()
    }

    /// Whether hand number `n` (its mask value) of the last frame is a hand only where a
    /// track expects it: found at an extremity that reaches less far along the surface than
    /// a hand on its own ([`super::extremity::MIN_REACH_MM`]) and not joined to a hand kept
    /// before. A hand whose surface touches the body's elsewhere (waving beside the head)
    /// looks so, and so does an elbow held out below a hand that was not found. It starts no
    /// track, and only a confirmed track that predicts it within its gate as measured last
    /// frame takes it ([`crate::tracks::claimed`], [`crate::assoc::Gate::admits`]).
    pub fn weak(&self, n: u8) -> bool {
        self.kept_weak
            .get((n as usize).wrapping_sub(1))
            .copied()
            .unwrap_or(false)
    }

    /// Records the region just grown as hand number `n`, seeded at `seed_mm`.
    fn keep(&mut self, seed_mm: [f32; 3], n: u32, mask: &mut Image<u8>) {
        self.kept.push(self.next_stamp);
        self.kept_seeds.push(seed_mm);
        self.kept_wrists.push(self.grown_wrist);
        self.kept_hands.push((self.next_stamp, self.region[0]));
        let touched = self.grown_contact.map(|c| c.0);
        let first = self.kept_hands.iter().position(|h| Some(h.0) == touched);
        self.kept_far_end_of
            .push(first.filter(|_| self.grown_continues).map(|j| j as u8 + 1));
        self.kept_arm_of.push(self.grown_arm_of);
        self.kept_weak.push(self.grown_weak);
        self.grown_weak = false;
        let data = mask.data_mut();
        for &p in &self.region {
            data[p as usize] = n as u8;
        }
    }

    /// Whether the region just grown has pixels enough to hold a disc `max_thickness_mm`
    /// across at depth `far_mm` or nearer (its farthest). A disc of radius r pixels holds at
    /// most π r² of them, and the 3-4 chamfer distance is at most 5.5 % over the Euclidean;
    /// below that count the thickness need not be measured.
    fn could_be_thick(&self, cfg: &DepthStepConfig, rays: &PixelRays, far_mm: f32) -> bool {
        let r_px = (self.region.len() as f32 / std::f32::consts::PI).sqrt();
        let diameter_px = 2.0 * (1.055 * r_px + 1.0) - 1.0;
        diameter_px * rays.mm_per_px(far_mm) > cfg.max_thickness_mm
    }

    /// The region's thickness (see [`DepthStepConfig::max_thickness_mm`]), mm: the
    /// diameter of the largest disc inside it, from a 3-4 chamfer distance transform
    /// (within 8 % of Euclidean; Borgefors 1986) over its bounding box.
    fn thickness_mm(&mut self, depth: &DepthImage, rays: &PixelRays) -> f32 {
        let w = depth.width();
        let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
        for &p in &self.region {
            let (x, y) = (p as usize % w, p as usize / w);
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
        }
        if x0 > x1 {
            return 0.0;
        }
        // One pixel of padding all round: outside the region, distance 0.
        let (bw, bh) = (x1 - x0 + 3, y1 - y0 + 3);
        self.runs.clear();
        // The largest box there can be, once: a warm tracker never allocates here.
        self.runs.reserve((w + 2) * (depth.height() + 2));
        self.runs.resize(bw * bh, 0);
        for &p in &self.region {
            let (x, y) = (p as usize % w, p as usize / w);
            self.runs[(y - y0 + 1) * bw + x - x0 + 1] = u16::MAX;
        }
        let d = &mut self.runs;
        for y in 1..bh - 1 {
            for x in 1..bw - 1 {
                let i = y * bw + x;
                if d[i] != 0 {
                    let m = (d[i - 1].saturating_add(3))
                        .min(d[i - bw].saturating_add(3))
                        .min(d[i - bw - 1].saturating_add(4))
                        .min(d[i - bw + 1].saturating_add(4));
                    d[i] = d[i].min(m);
                }
            }
        }
        let (mut best, mut at) = (0u16, 0usize);
        for y in (1..bh - 1).rev() {
            for x in (1..bw - 1).rev() {
                let i = y * bw + x;
                if d[i] != 0 {
                    let m = (d[i + 1].saturating_add(3))
                        .min(d[i + bw].saturating_add(3))
                        .min(d[i + bw + 1].saturating_add(4))
                        .min(d[i + bw - 1].saturating_add(4));
                    d[i] = d[i].min(m);
                    if d[i] > best {
                        (best, at) = (d[i], (y - 1 + y0) * w + x - 1 + x0);
                    }
                }
            }
        }
        // `best / 3` pixels to the nearest pixel outside: a disc of 2·r − 1 pixels across.
        let diameter_px = (2.0 * best as f32 / 3.0 - 1.0).max(1.0);
        diameter_px * rays.mm_per_px(depth.data()[at] as f32)
    }

    /// Grows one region from `seed` with a fresh stamp; the region's pixels are left in
    /// `self.region`.
    #[allow(clippy::too_many_arguments)]
    fn grow(
        &mut self,
        cfg: &DepthStepConfig,
        depth: &DepthImage,
        raw: &DepthImage,
        rays: &PixelRays,
        seed: u32,
        band_mm: f32,
        max_cut: f32,
        extremity: bool,
    ) -> Verdict {
        // A hand found at an extremity (not nearer than the body) has weaker evidence: its
        // silhouette must come from the hand, not from dropout or the image's edge.
        let (max_invalid, max_edge, max_area) = if extremity {
            (
                cfg.max_invalid,
                0.0,
                cfg.max_area_mm2.min(EXTREMITY_MAX_AREA_MM2),
            )
        } else {
            (1.0, cfg.max_edge, cfg.max_area_mm2)
        };
        let stamp = self.fresh_stamp();
        let rd = raw.data();
        let mut invalid = 0u32;
        let (w, h) = (depth.width(), depth.height());
        let d = depth.data();
        let seed_z = d[seed as usize];
        let (sx, sy) = (seed as usize % w, seed as usize / w);
        // The extent test uses the pinhole without distortion: a bound, not a measurement,
        // and no table look-up per pixel (the table misses the cache at 640×480).
        let (ifx, ify, cx, cy) = rays.intrinsics().map_or((1.0, 1.0, 0.0, 0.0), |k| {
            (1.0 / k.fx, 1.0 / k.fy, k.cx, k.cy)
        });
        let pinhole =
            |x: usize, y: usize, z: f32| [(x as f32 - cx) * ifx * z, (y as f32 - cy) * ify * z];
        let sp = pinhole(sx, sy, seed_z as f32);
        let far = seed_z as f32 + band_mm;
        let extent2 = cfg.extent_mm * cfg.extent_mm;
        let step = cfg.step_mm;
        let (mut clean, mut cut, mut occluded, mut edge) = (0u32, 0u32, 0u32, 0u32);
        // Where the surface goes on (cut, or into a kept hand's region): how far the
        // nearest contact with a kept hand is, and the directions from the seed to both.
        let mut contact = 0u32;
        let mut continuous = 0u32;
        let mut contact_min2 = f32::MAX;
        let mut onward = [0.0f32; 3];
        // Sums of the 3D points (and their count) where the surface goes on: cut off, and
        // in contact with a kept hand.
        let (mut cut_at, mut contact_at) = ([0.0f32; 4], [0.0f32; 4]);
        self.grown_wrist = None;
        self.grown_contact = None;
        self.grown_one_sided = false;
        self.grown_continues = false;
        self.grown_limb_end = false;
        self.grown_arm_of = None;
        let mut area = 0.0f32;
        let mm_per_px = rays.mm_per_px(1.0);
        let mm_per_px2 = mm_per_px * mm_per_px;
        self.region.clear();
        self.region.push(seed);
        self.stamp[seed as usize] = stamp;
        let m = (cfg.edge_margin_px as usize).max(1);
        // Pixels of nothing measured between a region's pixel and the image's edge that
        // still count as the edge, at the seed's depth (a region spans little depth).
        let fade_px = (FADE_MM / rays.mm_per_px(seed_z as f32)).ceil() as usize;
        let mut head = 0;
        while head < self.region.len() {
            let p = self.region[head] as usize;
            head += 1;
            let zp = d[p] as f32;
            area += zp * zp * mm_per_px2;
            // One division a pixel: its neighbours' coordinates follow from its own.
            let y = p / w;
            let x = p - y * w;
            let neighbours = [
                (x > 0, p.wrapping_sub(1), x.wrapping_sub(1), y),
                (x + 1 < w, p + 1, x + 1, y),
                (y > 0, p.wrapping_sub(w), x, y.wrapping_sub(1)),
                (y + 1 < h, p + w, x, y + 1),
            ];
            for (inside, q, qx, qy) in neighbours {
                if !inside {
                    edge += 1;
                    continue;
                }
                let sq = self.stamp[q];
                if sq == stamp {
                    continue;
                }
                // The outermost rows and columns hold no filtered depth (the median's
                // border): reaching them is reaching the edge.
                if qx < m || qy < m || qx + m >= w || qy + m >= h {
                    edge += 1;
                    continue;
                }
                // Touching a hand kept before, at any depth step: this is its arm or the
                // body behind it.
                if self.kept.contains(&sq) {
                    contact += 1;
                    continuous += ((d[q] as f32 - zp).abs() <= step) as u32;
                    let first = self.grown_contact.map_or(sq, |c| c.0);
                    let nearest = self.grown_contact.map_or(d[q], |c| c.1.min(d[q]));
                    self.grown_contact = Some((first, nearest));
                    let c = pinhole(x, y, zp);
                    let r2 = (c[0] - sp[0]).powi(2)
                        + (c[1] - sp[1]).powi(2)
                        + (zp - seed_z as f32).powi(2);
                    contact_min2 = contact_min2.min(r2);
                    add_onward(&mut onward, [c[0] - sp[0], c[1] - sp[1]]);
                    add_point(&mut contact_at, rays.point_mm(x, y, zp));
                    continue;
                }
                let zq = d[q] as f32;
                // Nothing beside a sample within a step of the key's far limit: the
                // surface may go on beyond the key, so the key cut it there.
                if d[q] == 0 && zp + step >= self.key_far_mm {
                    cut += 1;
                    continue;
                }
                if rd[q] == 0 && fades_into_edge(rd, (w, h), (qx, qy), (x, y), m, fade_px) {
                    edge += 1;
                    continue;
                }
                if d[q] == 0 || zq > zp + step {
                    clean += 1;
                    invalid += (rd[q] == 0) as u32;
                    continue;
                }
                if zq < zp - step {
                    // A fragment nearer than this region and beside it is its fingertip,
                    // parted by the finger's steep side: taken in (and grown on from).
                    // A smaller one only within a finger's length of this region's nearest
                    // point: a speck of noise farther in front is not the hand's.
                    let fingertip = self.fragments.contains(&sq)
                        || self
                            .small_fragments
                            .iter()
                            .any(|&(f, z)| f == sq && z as f32 >= seed_z as f32 - FINGER_MM);
                    if !fingertip {
                        occluded += 1;
                        continue;
                    }
                } else {
                    let qp = pinhole(qx, qy, zq);
                    let (dx, dy) = (qp[0] - sp[0], qp[1] - sp[1]);
                    if zq > far || dx * dx + dy * dy > extent2 {
                        cut += 1;
                        add_onward(&mut onward, [dx, dy]);
                        add_point(&mut cut_at, rays.point_mm(qx, qy, zq));
                        continue;
                    }
                }
                self.stamp[q] = stamp;
                self.region.push(q as u32);
            }
            if area > cfg.max_area_mm2 * 1.5 {
                return Verdict::TooBigOrCut;
            }
        }
        // A region that meets a kept hand's far from its own seed, with everything it goes
        // on into on one side, is a second hand (its distal end is its own) that touches
        // the first one's arm: the contact is where its surface goes on, a cut.
        let one_sided = onward[2] > 0.0
            && (onward[0] * onward[0] + onward[1] * onward[1]).sqrt() >= MIN_ONE_SIDED * onward[2];
        let joins = contact > 0;
        let continues = continuous as f32 >= MIN_CONTINUOUS_CONTACT * contact as f32;
        let reach2 = if continues { LIMB_END_MM } else { DISTAL_MM }.powi(2);
        let distal = joins && contact_min2 >= reach2 && one_sided;
        if distal {
            self.grown_continues = continues;
            self.grown_limb_end = contact_min2 < DISTAL_MM * DISTAL_MM;
            cut += contact;
            (0..4).for_each(|a| cut_at[a] += contact_at[a]);
        }
        if one_sided && cut_at[3] > 0.0 {
            self.grown_wrist = Some([0, 1, 2].map(|a| cut_at[a] / cut_at[3]));
        }
        let border = (clean + cut + occluded + edge).max(1) as f32;
        (self.grown_one_sided, self.grown_area_mm2) = (one_sided, area);
        let at_edge = sx < m || sy < m || sx + m >= w || sy + m >= h;
        if area > max_area || cut as f32 > max_cut * border {
            return Verdict::TooBigOrCut;
        }
        if at_edge || edge as f32 > max_edge * border {
            return Verdict::AtEdge;
        }
        if joins && !distal {
            return Verdict::Joins;
        }
        if area < cfg.min_area_mm2 {
            return Verdict::Small;
        }
        // The wrist's length: cut edges, a pixel each at the seed's depth.
        let wrist_mm = cut as f32 * mm_per_px * seed_z as f32;
        if occluded as f32 > cfg.max_occluded * border
            || invalid as f32 > max_invalid * border && wrist_mm < MIN_WRIST_MM
            || self.could_be_thick(cfg, rays, far)
                && self.thickness_mm(depth, rays) > cfg.max_thickness_mm
        {
            return Verdict::No;
        }
        Verdict::Hand
    }
}
