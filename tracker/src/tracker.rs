//! The whole pipeline: decode → key → median → segment → label → moments → associate →
//! filter → touch → events.
//!
//! [`Tracker::process`] takes one [`DepthFrame`] and returns the frame's [`Output`]. All
//! scratch lives in the tracker and is reused, so once the first frames have sized the
//! buffers, processing allocates nothing (a counting-allocator test holds it to that).

use serde::{Deserialize, Serialize};
use vts_camera::{DepthFrame, Intrinsics};

use crate::assoc::{self, MAX};
use crate::config::TrackerConfig;
use crate::depth::Decoder;
use crate::events::{Event, EventKind, Side};
use crate::filter::PointFilter;
use crate::geometry::PixelRays;
use crate::image::{DepthImage, Image};
use crate::keying::{Key, KeyStats};
use crate::label::Labeller;
use crate::median::Median;
use crate::moments::{measure, Blob};
use crate::reflectivity::Reflectivity;
use crate::segment::{DepthStep, SegmentMethod, SegmentStats, SurfaceBand, XDepth};
use crate::touch::{ScreenMap, TouchState, TouchTracker};
use crate::TrackerError;

/// A hand's measurement in this frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// Fingertip (the hand's point nearest the touch plane), pixels.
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
    /// The pointer back-projected at the last measured fingertip depth, camera frame, mm.
    pub filtered_mm: [f32; 3],
    /// Signed distance of the measured fingertip to the hover and the touch plane, mm
    /// (negative: through).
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

#[derive(Debug, Clone, Copy)]
struct Track {
    id: u32,
    side: Side,
    filter: PointFilter,
    touch: TouchTracker,
    missed: u32,
    /// Frames measured in a row while tentative; confirmed once it reaches
    /// `association.confirm_frames` (then reported, `entered` sent).
    seen: u32,
    confirmed: bool,
    predicted: [f32; 2],
    last_tip_mm: [f32; 3],
    last_plane: [f32; 2],
    last_screen: [f32; 2],
    /// This frame's measurement, an index into the blobs.
    matched: Option<usize>,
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
    tracks: Vec<Track>,
    next_id: u32,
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
            tracks: Vec::with_capacity(n),
            next_id: 1,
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
            let b = measure(
                i as u32 + 1,
                c,
                s.labeller.labels(),
                &s.filtered,
                &self.rays,
                &self.cfg.touch.touch,
                self.cfg.tip_band_mm,
            );
            if self.cfg.segmentation == SegmentMethod::SurfaceBand
                && !self.cfg.surface_band.could_be_a_hand(b.area_mm2)
            {
                continue;
            }
            s.blobs.push(b);
        }
        // Keep the largest `max_hands`, then order them left to right for stable output.
        s.blobs
            .sort_unstable_by(|a, b| b.area_px.cmp(&a.area_px).then(a.label.cmp(&b.label)));
        s.blobs.truncate(self.cfg.max_hands.min(MAX));
        Ok(&s.blobs)
    }

    /// Processes one frame.
    pub fn process(&mut self, frame: &DepthFrame) -> Result<&Output, TrackerError> {
        self.detect(frame)?;
        let t = frame.timestamp_s;
        let dt = match self.last_time {
            Some(prev) if t > prev => ((t - prev) as f32).min(0.5),
            _ => 1.0 / 30.0,
        };
        self.last_time = Some(t);
        let out = &mut self.output;
        out.frame = frame.sequence;
        out.time_s = t;
        out.body_mm = self.segment_stats.body_mm;
        out.hands.clear();
        out.events.clear();

        let blobs = &self.scratch.blobs;
        let mut cost = [[None; MAX]; MAX];
        for (ti, tr) in self.tracks.iter_mut().enumerate() {
            tr.predicted = tr.filter.predict(dt);
            for (mi, b) in blobs.iter().enumerate() {
                let gate_px =
                    self.cfg.association.gate_mm / self.rays.mm_per_px(b.tip_mm[2].max(1.0));
                let (dx, dy) = (b.tip_px[0] - tr.predicted[0], b.tip_px[1] - tr.predicted[1]);
                let d = (dx * dx + dy * dy).sqrt();
                if d <= gate_px {
                    cost[ti][mi] = Some(d);
                }
            }
        }
        let assignment = assoc::assign(&cost, self.tracks.len(), blobs.len());
        let mut taken = [false; MAX];
        let mut ev = |kind, hand: u32, side, px, plane_mm, screen| {
            out.events.push(Event {
                kind,
                frame: frame.sequence,
                time_s: t,
                hand,
                side,
                px,
                plane_mm,
                screen,
            })
        };
        for (ti, tr) in self.tracks.iter_mut().enumerate() {
            tr.matched = assignment[ti];
            match assignment[ti] {
                Some(mi) => {
                    taken[mi] = true;
                    tr.filter.update(Some(blobs[mi].tip_px));
                    tr.missed = 0;
                    tr.last_tip_mm = blobs[mi].tip_mm;
                }
                None => {
                    tr.filter.update(None);
                    tr.missed += 1;
                }
            }
        }
        // Drop tracks missed too long; a coasting track also gives way to a new hand when
        // every slot is taken (the hand it stood for is more likely that new one).
        let max_missed = self.cfg.association.max_missed;
        let fresh = (0..blobs.len()).filter(|&mi| !taken[mi]).count();
        let live = self
            .tracks
            .iter()
            .filter(|t| t.missed <= max_missed)
            .count();
        for _ in 0..(live + fresh).saturating_sub(self.cfg.max_hands) {
            let coasting = self
                .tracks
                .iter_mut()
                .filter(|t| t.missed > 0 && t.missed <= max_missed)
                .max_by_key(|t| t.missed);
            match coasting {
                Some(t) => t.missed = max_missed + 1,
                None => break,
            }
        }
        // A tentative track that misses a frame was a fragment: it goes without a word.
        self.tracks.retain(|tr| tr.confirmed || tr.missed == 0);
        for tr in self.tracks.iter_mut().filter(|tr| tr.missed > max_missed) {
            let px = tr.filter.position();
            if let Some(kind) = tr.touch.lost() {
                ev(kind, tr.id, tr.side, px, tr.last_plane, tr.last_screen);
            }
            ev(
                EventKind::Left,
                tr.id,
                tr.side,
                px,
                tr.last_plane,
                tr.last_screen,
            );
        }
        self.tracks.retain(|tr| tr.missed <= max_missed);
        // New tracks for measurements nobody took.
        for (mi, b) in blobs.iter().enumerate() {
            if taken[mi] || self.tracks.len() >= self.cfg.max_hands {
                continue;
            }
            // The user faces the camera: their left hand is on the image's right. A side
            // already taken by a live track goes to the other hand.
            let by_position = if b.tip_px[0] > self.scratch.key.mean_x {
                Side::Left
            } else {
                Side::Right
            };
            let side = if self.tracks.iter().any(|t| t.side == by_position) {
                match by_position {
                    Side::Left => Side::Right,
                    Side::Right => Side::Left,
                }
            } else {
                by_position
            };
            let id = self.next_id;
            self.next_id += 1;
            let (entered_plane, entered_screen) = self.screen.map(b.tip_mm);
            self.tracks.push(Track {
                id,
                side,
                filter: PointFilter::new(&self.cfg.filter, b.tip_px),
                touch: TouchTracker::default(),
                missed: 0,
                seen: 0,
                confirmed: false,
                predicted: b.tip_px,
                last_tip_mm: b.tip_mm,
                last_plane: entered_plane,
                last_screen: entered_screen,
                matched: Some(mi),
            });
        }
        let confirm = self.cfg.association.confirm_frames;
        for tr in self.tracks.iter_mut().filter(|tr| !tr.confirmed) {
            tr.seen += 1;
            if tr.seen >= confirm {
                tr.confirmed = true;
                let px = tr.filter.position();
                ev(
                    EventKind::Entered,
                    tr.id,
                    tr.side,
                    px,
                    tr.last_plane,
                    tr.last_screen,
                );
            }
        }
        self.tracks.sort_unstable_by_key(|tr| tr.id);
        for tr in self.tracks.iter_mut().filter(|tr| tr.confirmed) {
            let px = tr.filter.position();
            let pointer_mm = self.rays.point_at_mm(px[0], px[1], tr.last_tip_mm[2]);
            let (plane_mm, screen) = self.screen.map(pointer_mm);
            tr.last_plane = plane_mm;
            tr.last_screen = screen;
            let measured = tr.matched.map(|mi| Measured::from(&blobs[mi]));
            if let Some(m) = &measured {
                let step = tr.touch.step(&self.cfg.touch, t, m.tip_mm, px, pointer_mm);
                if let (Some(EventKind::TouchDown), Some((dpx, dmm))) =
                    (step.transition, step.down_at)
                {
                    let (p, s) = self.screen.map(dmm);
                    ev(EventKind::TouchDown, tr.id, tr.side, dpx, p, s);
                } else if let Some(EventKind::TouchUp) = step.transition {
                    ev(EventKind::TouchUp, tr.id, tr.side, px, plane_mm, screen);
                    if let Some((cpx, cmm)) = step.click {
                        let (p, s) = self.screen.map(cmm);
                        ev(EventKind::Click, tr.id, tr.side, cpx, p, s);
                    }
                } else if step.transition.is_none() {
                    match tr.touch.state() {
                        TouchState::Hover => {
                            ev(EventKind::HoverMove, tr.id, tr.side, px, plane_mm, screen)
                        }
                        TouchState::Touch => {
                            ev(EventKind::TouchMove, tr.id, tr.side, px, plane_mm, screen)
                        }
                        TouchState::Away => {}
                    }
                }
            }
            out.hands.push(HandOutput {
                id: tr.id,
                side: tr.side,
                state: tr.touch.state(),
                measured,
                missed: tr.missed,
                predicted_px: tr.predicted,
                filtered_px: px,
                filtered_mm: pointer_mm,
                plane_distance_mm: [
                    self.cfg.touch.hover.signed_distance(tr.last_tip_mm),
                    self.cfg.touch.touch.signed_distance(tr.last_tip_mm),
                ],
                plane_mm,
                screen,
            });
        }
        Ok(&self.output)
    }
}
