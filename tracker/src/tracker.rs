//! The whole pipeline: decode → key → median → segment → label → moments → associate →
//! filter → touch → events.
//!
//! [`Tracker::process`] takes one [`DepthFrame`] and returns the frame's [`Output`]. All
//! scratch lives in the tracker and is reused, so once the first frames have sized the
//! buffers, processing allocates nothing (a counting-allocator test holds it to that).

use serde::{Deserialize, Serialize};
use vts_camera::{DepthFrame, Intrinsics};

use crate::assoc::{self, Candidate, Gate, MAX};
use crate::config::TrackerConfig;
use crate::depth::Decoder;
use crate::events::{Event, EventKind, EventSink, Side};
use crate::geometry::PixelRays;
use crate::image::{DepthImage, Image};
use crate::keying::{Key, KeyStats};
use crate::label::Labeller;
use crate::median::Median;
use crate::moments::{measure, other_end, Blob, TipCriterion};
use crate::noise::DepthNoise;
use crate::raw_tip::{self, RawImages};
use crate::reflectivity::Reflectivity;
use crate::screen::ScreenMap;
use crate::segment::{DepthStep, SegmentMethod, SegmentStats, SurfaceBand, XDepth};
use crate::touch::{TouchState, TouchStep};
use crate::tracks::{self, candidates, Track, Tracks};
use crate::TrackerError;

/// A hand's measurement in this frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// Fingertip (the hand's distal end, see [`crate::moments`]), pixels.
    pub tip_px: [f32; 2],
    /// Fingertip, camera frame, mm.
    pub tip_mm: [f32; 3],
    /// Centroid, pixels.
    pub centroid_px: [f32; 2],
    /// Centroid at the hand's mean depth, camera frame, mm.
    pub centroid_mm: [f32; 3],
    /// Pixels.
    pub area_px: u32,
    /// Surface area, mm².
    pub area_mm2: f32,
    /// Major-axis angle from the image's +x toward +y, radians.
    pub orientation_rad: f32,
}

impl From<&Blob> for Measured {
    fn from(b: &Blob) -> Self {
        Self {
            tip_px: b.tip_px,
            tip_mm: b.tip_mm,
            centroid_px: b.centroid_px,
            centroid_mm: b.centroid_mm,
            area_px: b.area_px,
            area_mm2: b.area_mm2,
            orientation_rad: b.orientation_rad,
        }
    }
}

/// One tracked hand in one frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HandOutput {
    /// Stable id (from 1).
    pub id: u32,
    /// The user's left or right hand.
    pub side: Side,
    /// Hover / touch state.
    pub state: TouchState,
    /// This frame's measurement; `None` while the track coasts.
    pub measured: Option<Measured>,
    /// Frames since the last measurement (0: measured now).
    pub missed: u32,
    /// The filter's prediction for this frame before its measurement, pixels.
    pub predicted_px: [f32; 2],
    /// The filtered fingertip (the pointer), pixels.
    pub filtered_px: [f32; 2],
    /// The pointer back-projected at the fingertip's filtered depth, camera frame, mm.
    pub filtered_mm: [f32; 3],
    /// Signed distance of the fingertip (at its filtered depth) to the hover and the touch
    /// plane, mm (negative: through): what the touch state reads.
    pub plane_distance_mm: [f32; 2],
    /// The pointer on the touch plane, mm from the screen centre (user's right, down).
    pub plane_mm: [f32; 2],
    /// The pointer in normalised screen coordinates.
    pub screen: [f32; 2],
}

/// What the tracker reports for one frame.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Output {
    /// The frame's sequence number.
    pub frame: u64,
    /// The frame's time, s.
    pub time_s: f64,
    /// The body's depth as the segmentation saw it, mm.
    pub body_mm: Option<u16>,
    /// Tracked hands, by id.
    pub hands: Vec<HandOutput>,
    /// This frame's events, in order.
    pub events: Vec<Event>,
}

/// Every stage's scratch, kept between frames.
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    /// Decoded depth, z mm, before keying (0: the camera measured nothing).
    pub decoded: DepthImage,
    /// Keyed depth, z mm (0: nothing, or outside the key).
    pub keyed: DepthImage,
    /// Median-filtered depth.
    pub filtered: DepthImage,
    /// Key spans and totals.
    pub key: KeyStats,
    /// Hand mask.
    pub mask: Image<u8>,
    /// The x-depth segmenter's scratch.
    pub x_depth: XDepth,
    /// The depth-step segmenter's scratch.
    pub depth_step: DepthStep,
    /// Surface band scratch.
    pub surface_band: SurfaceBand,
    /// The labeller's scratch.
    pub labeller: Labeller,
    decoder: Decoder,
    median: Median,
    reflectivity: Reflectivity,
    noise: DepthNoise,
    blobs: Vec<Blob>,
}

/// The spatial-touch tracker.
#[derive(Debug, Clone)]
pub struct Tracker {
    cfg: TrackerConfig,
    width: u32,
    height: u32,
    rays: PixelRays,
    key: Key,
    screen: ScreenMap,
    tracks: Tracks,
    last_time: Option<f64>,
    scratch: Scratch,
    output: Output,
    segment_stats: SegmentStats,
}

impl Tracker {
    /// A tracker for `width × height` frames through `intrinsics`.
    pub fn new(
        cfg: TrackerConfig,
        intrinsics: Intrinsics,
        width: u32,
        height: u32,
    ) -> Result<Self, TrackerError> {
        cfg.validate()?;
        if width == 0 || height == 0 {
            return Err(TrackerError::Config {
                key: "frame size",
                value: format!("{width}x{height}"),
                expected: "both dimensions > 0",
            });
        }
        if let Some(r) = cfg.key.roi {
            if r.x.saturating_add(r.width) > width || r.y.saturating_add(r.height) > height {
                return Err(TrackerError::Config {
                    key: "key.roi",
                    value: format!("{}x{} at ({}, {})", r.width, r.height, r.x, r.y),
                    expected: "a region inside the frame",
                });
            }
        }
        let mut rays = PixelRays::default();
        rays.prepare(&intrinsics, width as usize, height as usize);
        let (near, far) = cfg.key_window_mm();
        let key = Key {
            near_mm: near as u16,
            far_mm: far.min(32_767.0) as u16,
            roi: cfg.key.roi,
        };
        let screen = ScreenMap::new(
            &cfg.touch,
            [width as f32 / intrinsics.fx, height as f32 / intrinsics.fy],
        );
        let n = cfg.max_hands;
        Ok(Self {
            cfg,
            width,
            height,
            rays,
            key,
            screen,
            tracks: Tracks::with_capacity(n),
            last_time: None,
            scratch: Scratch::default(),
            output: Output {
                hands: Vec::with_capacity(n),
                events: Vec::with_capacity(8 * n),
                ..Output::default()
            },
            segment_stats: SegmentStats::default(),
        })
    }

    /// The settings.
    pub fn config(&self) -> &TrackerConfig {
        &self.cfg
    }

    /// The stages' images of the last frame (for overlays and debugging).
    pub fn scratch(&self) -> &Scratch {
        &self.scratch
    }

    /// What the segmentation found in the last frame.
    pub fn segment_stats(&self) -> SegmentStats {
        self.segment_stats
    }

    /// The screen mapping in use.
    pub fn screen(&self) -> &ScreenMap {
        &self.screen
    }

    /// Forgets every track (a new stream).
    pub fn reset(&mut self) {
        self.tracks.clear();
        self.last_time = None;
    }

    /// Runs the image stages (decode to label) on `frame`, leaving the hand candidates in
    /// the scratch; [`Tracker::process`] calls it, benchmarks call it alone.
    pub fn detect(&mut self, frame: &DepthFrame) -> Result<&[Blob], TrackerError> {
        if frame.width() != self.width || frame.height() != self.height {
            return Err(TrackerError::FrameSize {
                sequence: frame.sequence,
                found_w: frame.width(),
                found_h: frame.height(),
                expected_w: self.width,
                expected_h: self.height,
            });
        }
        let s = &mut self.scratch;
        let (w, h) = (self.width as usize, self.height as usize);
        s.filtered.resize(w, h);
        s.mask.resize(w, h);
        s.keyed.resize(w, h);
        s.decoder.decode(frame, &self.rays, &mut s.decoded);
        let amplitude = frame.amplitude();
        s.reflectivity
            .prepare(self.cfg.min_reflectivity, &s.decoded, amplitude, &self.rays);
        s.noise.prepare(&s.decoded, amplitude);
        self.key.apply(&s.decoded, &mut s.keyed, &mut s.key)?;
        s.reflectivity
            .remove_unlit(&mut s.keyed, &s.key.spans, amplitude, &self.rays);
        s.median
            .apply(&s.keyed, &s.key, self.cfg.median, &mut s.filtered)?;
        self.segment_stats = match self.cfg.segmentation {
            SegmentMethod::XDepth => {
                s.x_depth
                    .segment(&self.cfg.x_depth, &s.filtered, &s.key, &mut s.mask)?
            }
            SegmentMethod::DepthStep => s.depth_step.segment(
                &self.cfg.depth_step,
                &s.filtered,
                &s.decoded,
                s.reflectivity.light(&s.decoded, amplitude, &self.rays),
                s.noise
                    .seeds(amplitude, self.cfg.depth_step.seed_noise_sigmas),
                &s.key,
                &self.rays,
                self.cfg.max_hands,
                &mut s.mask,
            )?,
            SegmentMethod::SurfaceBand => s.surface_band.segment(
                &self.cfg.surface_band,
                &self.cfg.touch.touch,
                &s.filtered,
                &s.key,
                &self.rays,
                &mut s.mask,
            )?,
        };
        s.labeller.label(&s.mask);
        let comps = s.labeller.components();
        s.blobs.clear();
        for (i, c) in comps.iter().enumerate() {
            if c.area < self.cfg.min_area_px
                || !s.reflectivity.passes(
                    i as u32 + 1,
                    c,
                    s.labeller.labels(),
                    &s.decoded,
                    amplitude,
                    &self.rays,
                )
            {
                continue;
            }
            // The fingertip is the hand's distal end where the segmentation knows its wrist.
            let tip = match self.cfg.segmentation {
                SegmentMethod::DepthStep => s.depth_step.wrist(c.value),
                _ => None,
            }
            .map_or(TipCriterion::NearestPlane, TipCriterion::FarthestFrom);
            let mut b = measure(
                i as u32 + 1,
                c,
                s.labeller.labels(),
                &s.filtered,
                &self.rays,
                &self.cfg.touch.touch,
                tip,
                self.cfg.tip_band_mm,
            );
            if self.cfg.segmentation == SegmentMethod::SurfaceBand
                && !self.cfg.surface_band.could_be_a_hand(b.area_mm2)
            {
                continue;
            }
            if self.cfg.segmentation == SegmentMethod::DepthStep {
                b.far_end_of = s.depth_step.far_end_of(c.value);
                b.arm_of = s.depth_step.arm_of(c.value);
                b.weak = s.depth_step.weak(c.value);
            }
            // Where the median erased the fingertip, it is read again on the raw depth.
            let raw = RawImages {
                labels: (s.labeller.labels(), i as u32 + 1),
                raw: &s.decoded,
                rays: &self.rays,
                touch: &self.cfg.touch.touch,
            };
            let sigma = s.noise.sigma_at(amplitude, w, b.tip_px);
            let (across, step) = (
                2 * self.cfg.median.radius() + 1,
                self.cfg.depth_step.step_mm,
            );
            raw_tip::refine(&mut b, tip, &raw, across, (sigma, step));
            b.tip_noise_mm =
                self.cfg.median.noise_factor() * s.noise.sigma_at(amplitude, w, b.tip_px);
            s.blobs.push(b);
        }
        // Keep the largest `max_hands`, weak ones last, then order them left to right for
        // stable output.
        s.blobs.sort_unstable_by(|a, b| {
            (a.weak.cmp(&b.weak))
                .then(b.area_px.cmp(&a.area_px))
                .then(a.label.cmp(&b.label))
        });
        s.blobs.truncate(self.cfg.max_hands.min(MAX));
        Ok(&s.blobs)
    }

    /// Reads a blob's fingertip at its region's other end where a still confirmed track
    /// lost its hand there ([`tracks::take_other_ends`]).
    fn read_lost_hands_at_other_ends(&mut self, frame: &DepthFrame, gates: &[Gate]) {
        let s = &mut self.scratch;
        let (rays, width) = (&self.rays, self.width as usize);
        let noise_factor = self.cfg.median.noise_factor();
        let (touch, band) = (&self.cfg.touch.touch, self.cfg.tip_band_mm);
        let components = s.labeller.components();
        let hop = (rays, self.cfg.association.tip_hop_mm);
        let segmentation = self.cfg.segmentation;
        tracks::take_other_ends(gates, &mut s.blobs, hop, |b| {
            let c = components.get((b.label as usize).checked_sub(1)?)?;
            let images = (s.labeller.labels(), &s.filtered);
            let (px, mm) = other_end(b, c, images, rays, touch, band)?;
            let noise = noise_factor * s.noise.sigma_at(frame.amplitude(), width, px);
            let seed = match segmentation {
                SegmentMethod::DepthStep => s.depth_step.seed(b.hand),
                _ => None,
            };
            let seed_px = seed.map(|p| [(p as usize % width) as f32, (p as usize / width) as f32]);
            Some(tracks::OtherEnd {
                px,
                mm,
                noise_mm: noise,
                seed_px,
            })
        });
    }

    /// Processes one frame: [`Tracker::detect`], then the track stages of
    /// [`crate::tracks`] (predict, associate, update, retire, spawn, confirm), then each
    /// confirmed hand's pointer, touch state and events.
    pub fn process(&mut self, frame: &DepthFrame) -> Result<&Output, TrackerError> {
        self.detect(frame)?;
        let t = frame.timestamp_s;
        let dt = match self.last_time {
            Some(prev) if t > prev => ((t - prev) as f32).min(0.5),
            _ => 1.0 / 30.0,
        };
        self.last_time = Some(t);
        let mut gates = [Gate::new([0.0; 2], [0.0; 2], &self.cfg.association, 0.0, false); MAX];
        let n_tracks = self.tracks.predict(&self.cfg, dt, &mut gates);
        self.read_lost_hands_at_other_ends(frame, &gates[..n_tracks]);
        let out = &mut self.output;
        out.frame = frame.sequence;
        out.time_s = t;
        out.body_mm = self.segment_stats.body_mm;
        out.hands.clear();
        out.events.clear();
        let mut sink = EventSink {
            events: &mut out.events,
            frame: frame.sequence,
            time_s: t,
        };
        let mut cands = [Candidate {
            tip_px: [0.0; 2],
            mm_per_px: 1.0,
            z_mm: 0.0,
            sd_mm: 0.0,
            weak: false,
        }; MAX];
        let rays = &self.rays;
        let blobs = &self.scratch.blobs;
        let n_cands = candidates(blobs, |z| rays.mm_per_px(z), &mut cands);
        let mut assignment = assoc::associate(&gates[..n_tracks], &cands[..n_cands]);
        self.tracks.one_per_limb(&mut assignment, blobs);
        let taken = self
            .tracks
            .update(&self.cfg, &assignment, (blobs, &cands[..n_cands]), dt);
        self.tracks
            .mark_hidden(&self.cfg, blobs, &cands[..n_cands], &taken);
        let claimed = tracks::claimed(blobs, &taken, &self.tracks.held());
        let fresh = (0..blobs.len()).filter(|&mi| !claimed[mi]).count();
        let image = [self.width as f32, self.height as f32];
        self.tracks.retire(&self.cfg, image, fresh, &mut sink);
        self.tracks.spawn(&self.cfg, blobs, &claimed, &self.screen);
        let body = (self.scratch.key.mean_x, self.segment_stats.body_mm);
        self.tracks.confirm(&self.cfg, body, blobs, &mut sink);
        for tr in self.tracks.iter_mut() {
            if tr.confirmed {
                let hand = hand_step(&self.cfg, &self.rays, &self.screen, tr, blobs, &mut sink);
                out.hands.push(hand);
            } else if tr.matched.is_some() {
                let (tip_mm, _, px, pointer_mm) = pointer(&self.cfg, &self.rays, tr);
                tr.touch.observe(&self.cfg.touch, tip_mm, px, pointer_mm);
            }
        }
        Ok(&self.output)
    }
}

/// A track's fingertip at its filtered depth (what the planes read) with that depth's
/// standard deviation (mm; infinite: unfiltered), and its pointer in pixels and at that
/// depth (camera frame, mm).
fn pointer(
    cfg: &TrackerConfig,
    rays: &PixelRays,
    tr: &Track,
) -> ([f32; 3], f32, [f32; 2], [f32; 3]) {
    let px = tr.filter.position();
    let (tip_mm, sd_mm) = if cfg.depth_filter.enabled {
        (tr.depth.place(tr.last_tip_mm), tr.depth.sd_mm())
    } else {
        (tr.last_tip_mm, f32::INFINITY)
    };
    (tip_mm, sd_mm, px, rays.point_at_mm(px[0], px[1], tip_mm[2]))
}

/// One confirmed hand's pointer, touch step and events for this frame.
fn hand_step(
    cfg: &TrackerConfig,
    rays: &PixelRays,
    screen: &ScreenMap,
    tr: &mut Track,
    blobs: &[Blob],
    sink: &mut EventSink,
) -> HandOutput {
    let (tip_mm, sd_mm, px, pointer_mm) = pointer(cfg, rays, tr);
    tr.last_mapped = screen.map(pointer_mm);
    let measured = tr.matched.map(|mi| Measured::from(&blobs[mi]));
    if measured.is_some() {
        let t = sink.time_s;
        // A frame whose depth the filter held as an outlier is no evidence of a crossing.
        let step = if tr.depth.holding() {
            TouchStep::Move(tr.touch.state())
        } else {
            tr.touch
                .step(&cfg.touch, t, (tip_mm, sd_mm), px, pointer_mm)
        };
        match step {
            TouchStep::Down { px, mm } => {
                sink.push(EventKind::TouchDown, tr.who(), px, screen.map(mm));
            }
            TouchStep::Up { click } => {
                tr.emit(sink, EventKind::TouchUp);
                if let Some((px, mm)) = click {
                    sink.push(EventKind::Click, tr.who(), px, screen.map(mm));
                }
            }
            TouchStep::Move(TouchState::Hover) => tr.emit(sink, EventKind::HoverMove),
            TouchStep::Move(TouchState::Touch) => tr.emit(sink, EventKind::TouchMove),
            TouchStep::Move(TouchState::Away) => {}
        }
    }
    let (plane_mm, screen_pos) = tr.last_mapped;
    HandOutput {
        id: tr.id,
        side: tr.side,
        state: tr.touch.state(),
        measured,
        missed: tr.missed,
        predicted_px: tr.predicted,
        filtered_px: px,
        filtered_mm: pointer_mm,
        plane_distance_mm: [
            cfg.touch.hover.signed_distance(tip_mm),
            cfg.touch.touch.signed_distance(tip_mm),
        ],
        plane_mm,
        screen: screen_pos,
    }
}
