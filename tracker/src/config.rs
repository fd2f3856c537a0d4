//! The tracker's settings: metric throughout (mm, mm², seconds), so one configuration serves
//! every sensor.
//!
//! Every table has defaults (`TrackerConfig::default()` is the recommended setting) and
//! rejects unknown keys, so a settings file may hold any subset of keys.
//! [`TrackerConfig::validate`] names the key of an impossible value and what it expects.

use serde::{Deserialize, Serialize};

use crate::filter::{DepthFilterConfig, FilterConfig, KalmanConfig, ProcessNoise};
use crate::keying::Roi;
use crate::median::MedianSize;
use crate::segment::{DepthStepConfig, SegmentMethod, SurfaceBandConfig, XDepthConfig};
use crate::touch::TouchConfig;
use crate::TrackerError;

/// How far behind the hover plane the key reaches by default, mm: the user's body, not the
/// room behind them.
pub const REACH_MM: f32 = 800.0;

/// Depth keying settings.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KeyConfig {
    /// Nearest kept depth, mm; `None`: everything nearer than the far limit.
    pub near_mm: Option<f32>,
    /// Farthest kept depth, mm; `None`: [`REACH_MM`] behind the hover plane (no limit for
    /// planes facing the camera).
    pub far_mm: Option<f32>,
    /// Region of interest in the image; `None`: the whole image.
    pub roi: Option<Roi>,
}

/// Association settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AssocConfig {
    /// Largest distance between a track's prediction and a measurement, mm (at the
    /// measurement's depth).
    pub gate_mm: f32,
    /// How fast a lost track's gate widens, mm/s: about a hand's peak speed in a quick
    /// reach (1–2 m/s), so the hand is found again wherever it can have moved.
    pub gate_growth_mm_per_s: f32,
    /// The gate of a confirmed track whose hand is still (its filter predicts it to move
    /// less than `tip_hop_mm` this frame), mm, as measured last frame (lost, it widens by
    /// `still_gate_growth_mm_per_s2`); at most `gate_mm`. A hand starting from rest moves
    /// little in its first frame (a tap reversing at 18 m/s² strays 10 mm from a steady
    /// prediction at 30 frames/s), so what lies farther
    /// than the fingertip reading can hop (onto the palm: a finger's length, 75–90 mm, and
    /// its noise) is not this hand: the other end of its limb (elbow-in-front: the elbow
    /// 150 mm below a resting hand took its track in one frame).
    pub still_gate_mm: f32,
    /// How fast a still hand's gate widens while its track is lost, mm/s²: from rest a
    /// hand can have got only `a·t²/2` away, so the still gate grows by that (30 m/s²,
    /// above the 18 m/s² at which a 100 mm tap three times a second reverses), never past
    /// the moving gate. Widened at a hand's speed instead, one lost frame let the elbow
    /// 152 mm below a resting hand take its track (elbow-in-front).
    pub still_gate_growth_mm_per_s2: f32,
    /// How many standard deviations of depth noise a measurement may lie beyond the depth
    /// a track's fingertip can have got to: along the line of sight the gate holds the
    /// same radius as across it ([`crate::assoc::DepthGate`]), widened by this many σ of
    /// the measurement's noise and of the track's depth (its filter's uncertainty and the
    /// fingertip depth's measured scatter). 3 σ passes all but 0.3 % of a hand's own
    /// readings. An elbow 250 mm behind a hand held beside the shoulder, 50 px below it in
    /// the image, is outside (beside-shoulder).
    pub depth_gate_sigmas: f32,
    /// Longest a confirmed track coasts on its prediction without a measurement, s; a hand
    /// seen again within it keeps its id (occlusion, a noisy frame, a fingertip dropping
    /// out). Then `left` is sent, and its id is never used again.
    pub coast_s: f32,
    /// Longest a confirmed track coasts while *hidden* by another hand, s: its last
    /// position or its prediction lies within `gate_mm` of the box of a hand measured this
    /// frame (hands crossing, one behind the other or merged with it into one region). The
    /// hand is there, out of sight behind its neighbour, rather than gone. Never less than
    /// `coast_s` (a smaller value coasts as long as `coast_s`).
    pub hidden_coast_s: f32,
    /// Frames in a row a new track must be measured in before it is reported and
    /// `entered` is sent (1: at once), when it stands clearly in front of the body: its
    /// nearest point at least `depth_step.close_gap_mm` nearer than the body's depth (the
    /// torso's own front stands out less). A track that misses a frame before that is
    /// dropped: a fragment seen for fewer frames never becomes a hand. Tracks already
    /// confirmed are not delayed, and a new hand's touch is placed from its first frame on.
    /// With no body depth (a surface band) this count holds for every track.
    pub confirm_frames: u32,
    /// The same for a new track at the body's depth (nearer than it by less than
    /// `depth_step.close_gap_mm`, or behind it), where a limb's elbow, forearm or leg
    /// passes a hand's tests for a moment as it moves: the default 3 (100 ms at 30 fps,
    /// the ~100 ms at which a user sees a delay, Card, Moran & Newell 1983) is the usual
    /// three-hit track initiation. Each of the library's four such phantoms lasted two
    /// frames; a real hand beside the body is reported one frame later than one in front of
    /// it. Never less than `confirm_frames` (a smaller value counts as `confirm_frames`).
    pub confirm_frames_at_body: u32,
    /// A fingertip measured more than this far from its track's prediction, mm, while the
    /// hand's centroid plus the fingertip's last offset from it lies less than half as far
    /// from it, has hopped for a frame: the fingertip finder landed on the palm or a
    /// knuckle (at 2.5 m the zcam's finger is 2–3 pixels wide, and the fingertip hops 5–12
    /// pixels to the palm on a few frames in a hundred). The pointer's filter is then given
    /// the centroid plus that offset, as the hand moved; the frame's own measurement is
    /// still reported. A second frame in a row that keeps the new offset is a real change
    /// (a finger curled, the hand turned) and is taken. A hand that moves keeps its offset
    /// and is never held, nor is one whose region more than doubled or halved since the
    /// offset was taken (its centroid moved with what it took in or lost). 0: off.
    pub tip_hop_mm: f32,
}

impl Default for AssocConfig {
    fn default() -> Self {
        Self {
            gate_mm: 150.0,
            gate_growth_mm_per_s: 2000.0,
            still_gate_mm: 120.0,
            still_gate_growth_mm_per_s2: 30_000.0,
            depth_gate_sigmas: 3.0,
            coast_s: 0.5,
            hidden_coast_s: 2.0,
            confirm_frames: 2,
            confirm_frames_at_body: 3,
            tip_hop_mm: 30.0,
        }
    }
}

/// Everything the tracker can be told.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackerConfig {
    /// Most hands tracked at once (1 to 8).
    pub max_hands: usize,
    /// Median filter window.
    pub median: MedianSize,
    /// Depth keying.
    pub key: KeyConfig,
    /// Segmentation method.
    pub segmentation: SegmentMethod,
    /// The x-depth method's settings.
    pub x_depth: XDepthConfig,
    /// The depth-step method's settings.
    pub depth_step: DepthStepConfig,
    /// The surface band's settings.
    pub surface_band: SurfaceBandConfig,
    /// Smallest component the labeller passes on, pixels.
    pub min_area_px: u32,
    /// The fingertip is the mean of the hand's pixels within this of its nearest point to
    /// the touch plane, mm.
    pub tip_band_mm: f32,
    /// Smallest apparent reflectance of a hand (amplitude × distance²), as a fraction of
    /// the frame's 90th percentile: a wrapped surface returns far less light than its
    /// reported depth implies ([`crate::reflectivity`]). 0 turns the test off; frames
    /// without amplitude skip it.
    pub min_reflectivity: f32,
    /// Association.
    pub association: AssocConfig,
    /// The position filter.
    pub filter: FilterConfig,
    /// The fingertip-depth filter the touch test reads.
    pub depth_filter: DepthFilterConfig,
    /// Touch planes and the touch screen.
    pub touch: TouchConfig,
}

impl Default for TrackerConfig {
    fn default() -> Self {
        Self {
            max_hands: 2,
            median: MedianSize::M3,
            key: KeyConfig::default(),
            segmentation: SegmentMethod::DepthStep,
            x_depth: XDepthConfig::default(),
            depth_step: DepthStepConfig::default(),
            surface_band: SurfaceBandConfig::default(),
            min_area_px: 20,
            tip_band_mm: 15.0,
            min_reflectivity: 0.1,
            association: AssocConfig::default(),
            filter: FilterConfig::default(),
            depth_filter: DepthFilterConfig::default(),
            touch: TouchConfig::default(),
        }
    }
}

/// The largest value any setting takes (mm, mm², px², px/s², Hz, s): beyond it squares and
/// covariances lose their precision in f32 and the filters return NaN.
pub const MAX_SETTING: f32 = 1e6;

/// The smallest positive value a setting takes: below it, divisions by it overflow.
pub const MIN_SETTING: f32 = 1e-3;

fn positive(key: &'static str, v: f32) -> Result<(), TrackerError> {
    if (MIN_SETTING..=MAX_SETTING).contains(&v) {
        Ok(())
    } else {
        Err(TrackerError::Config {
            key,
            value: v.to_string(),
            expected: "a positive number from 0.001 to 1e6",
        })
    }
}

fn fraction(key: &'static str, v: f32) -> Result<(), TrackerError> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(TrackerError::Config {
            key,
            value: v.to_string(),
            expected: "a fraction from 0 to 1",
        })
    }
}

/// A probability that must leave room for its alternative: more than 0 and under 1.
fn open_probability(key: &'static str, v: f32) -> Result<(), TrackerError> {
    if v > 0.0 && v < 1.0 {
        Ok(())
    } else {
        Err(TrackerError::Config {
            key,
            value: v.to_string(),
            expected: "more than 0 and under 1",
        })
    }
}

impl TrackerConfig {
    /// The paper's configuration (Ahn et al. 2009): x-depth segmentation and the
    /// constant-velocity Kalman filter, otherwise the defaults.
    pub fn paper() -> Self {
        Self {
            segmentation: SegmentMethod::XDepth,
            filter: FilterConfig::Kalman(KalmanConfig::default()),
            ..Self::default()
        }
    }

    /// The key's depth window, mm, with the defaults resolved: by default it reaches
    /// [`REACH_MM`] behind the hover plane, or, for planes facing the camera (a touch
    /// surface), as far as the sensor measures (the surface band limits each pixel).
    pub fn key_window_mm(&self) -> (f32, f32) {
        let hover = &self.touch.hover;
        let default_far = if hover.faces_camera() {
            32_767.0
        } else {
            hover.offset_mm + REACH_MM
        };
        let far = self.key.far_mm.unwrap_or(default_far);
        (self.key.near_mm.unwrap_or(1.0), far)
    }

    /// The planes face the same way, the hand meets the hover plane first, and planes
    /// facing the camera (a touch surface) use the surface band.
    fn validate_planes(&self) -> Result<(), TrackerError> {
        let t = &self.touch;
        let (axis_hover, axis_touch) = (t.hover.axis_mm(), t.touch.axis_mm());
        if t.hover.faces_camera() != t.touch.faces_camera() {
            return Err(TrackerError::Config {
                key: "touch.touch",
                value: format!(
                    "normal {:?} (hover plane: {:?})",
                    t.touch.normal, t.hover.normal
                ),
                expected: "both planes' normals facing the same way (both away from the camera, \
                     or both toward it)",
            });
        }
        // The touch plane lies beyond the hover plane, seen from the hand's side.
        if t.hover.signed_distance([0.0, 0.0, axis_touch]) >= 0.0 {
            return Err(TrackerError::Config {
                key: "touch.touch",
                value: format!(
                    "{axis_touch} mm along the optical axis (hover plane: {axis_hover} mm)"
                ),
                expected: if t.touch.faces_camera() {
                    "for planes facing the camera, a touch plane farther from the camera than \
                     the hover plane (the hand comes from the camera's side)"
                } else {
                    "a touch plane nearer the camera than the hover plane"
                },
            });
        }
        if t.touch.faces_camera() && self.segmentation != SegmentMethod::SurfaceBand {
            return Err(TrackerError::Config {
                key: "segmentation",
                value: format!("{:?} with planes facing the camera", self.segmentation),
                expected: "\"surface_band\": the other methods look for a hand nearer the camera \
                     than the body, but here the hand comes from the camera's side",
            });
        }
        let b = &self.surface_band;
        positive("surface_band.above_mm", b.above_mm)?;
        positive("surface_band.max_area_mm2", b.max_area_mm2)?;
        if !(0.0..=MAX_SETTING).contains(&b.below_mm) {
            return Err(TrackerError::Config {
                key: "surface_band.below_mm",
                value: b.below_mm.to_string(),
                expected: "0 to 1e6 mm",
            });
        }
        Ok(())
    }

    fn validate_depth_filter(&self) -> Result<(), TrackerError> {
        let d = &self.depth_filter;
        positive("depth_filter.accel_sigma_mm_s2", d.accel_sigma_mm_s2)?;
        positive("depth_filter.initial_noise_mm", d.initial_noise_mm)?;
        positive("depth_filter.min_noise_mm", d.min_noise_mm)?;
        positive(
            "depth_filter.initial_speed_sd_mm_s",
            d.initial_speed_sd_mm_s,
        )?;
        if !(0.0..=MAX_SETTING).contains(&d.outlier_gate_sd) {
            return Err(TrackerError::Config {
                key: "depth_filter.outlier_gate_sd",
                value: d.outlier_gate_sd.to_string(),
                expected: "0 (off) to 1e6 standard deviations",
            });
        }
        let max = crate::filter::depth::MAX_NOISE_WINDOW as u32;
        if !(3..=max).contains(&d.noise_window) {
            return Err(TrackerError::Config {
                key: "depth_filter.noise_window",
                value: d.noise_window.to_string(),
                expected: "3 to 32 frames",
            });
        }
        Ok(())
    }

    /// Checks every value; the error names the key.
    pub fn validate(&self) -> Result<(), TrackerError> {
        if !(1..=8).contains(&self.max_hands) {
            return Err(TrackerError::Config {
                key: "max_hands",
                value: self.max_hands.to_string(),
                expected: "1 to 8",
            });
        }
        // The planes first: the key's default far limit is derived from the hover plane.
        self.touch.hover.validate("touch.hover")?;
        self.touch.touch.validate("touch.touch")?;
        let (near, far) = self.key_window_mm();
        if !(near.is_finite() && far.is_finite() && near >= 0.0 && near < far && far <= 32_767.0) {
            return Err(TrackerError::Config {
                key: if self.key.far_mm.is_some() {
                    "key.far_mm"
                } else {
                    "key.near_mm"
                },
                value: format!("near {near} mm, far {far} mm"),
                expected: "0 <= near_mm < far_mm <= 32767",
            });
        }
        if let Some(r) = self.key.roi {
            if r.width == 0 || r.height == 0 {
                return Err(TrackerError::Config {
                    key: "key.roi",
                    value: format!("{}x{} at ({}, {})", r.width, r.height, r.x, r.y),
                    expected: "a region at least 1 pixel wide and high",
                });
            }
        }
        positive("x_depth.hand_margin_mm", self.x_depth.hand_margin_mm)?;
        let d = &self.depth_step;
        positive("depth_step.seed_margin_mm", d.seed_margin_mm)?;
        if !(0.0..=MAX_SETTING).contains(&d.seed_noise_sigmas) {
            return Err(TrackerError::Config {
                key: "depth_step.seed_noise_sigmas",
                value: d.seed_noise_sigmas.to_string(),
                expected: "0 (off) to 1e6 standard deviations",
            });
        }
        positive("depth_step.step_mm", d.step_mm)?;
        positive("depth_step.band_mm", d.band_mm)?;
        positive("depth_step.extent_mm", d.extent_mm)?;
        positive("depth_step.min_area_mm2", d.min_area_mm2)?;
        positive("depth_step.max_area_mm2", d.max_area_mm2)?;
        if d.max_area_mm2 <= d.min_area_mm2 {
            return Err(TrackerError::Config {
                key: "depth_step.max_area_mm2",
                value: d.max_area_mm2.to_string(),
                expected: "more than depth_step.min_area_mm2",
            });
        }
        // The close-to-body retry grows within [step_mm, band_mm / 2].
        if d.band_mm < 2.0 * d.step_mm {
            return Err(TrackerError::Config {
                key: "depth_step.band_mm",
                value: d.band_mm.to_string(),
                expected: "at least twice depth_step.step_mm",
            });
        }
        fraction("depth_step.max_cut", d.max_cut)?;
        fraction("depth_step.max_occluded", d.max_occluded)?;
        fraction("depth_step.max_edge", d.max_edge)?;
        fraction("depth_step.max_cut_close", d.max_cut_close)?;
        positive("depth_step.close_gap_mm", d.close_gap_mm)?;
        fraction("depth_step.max_invalid", d.max_invalid)?;
        positive("depth_step.max_thickness_mm", d.max_thickness_mm)?;
        if !(1..=64).contains(&d.edge_margin_px) {
            return Err(TrackerError::Config {
                key: "depth_step.edge_margin_px",
                value: d.edge_margin_px.to_string(),
                expected: "1 to 64 pixels",
            });
        }
        positive("tip_band_mm", self.tip_band_mm)?;
        fraction("min_reflectivity", self.min_reflectivity)?;
        positive("association.gate_mm", self.association.gate_mm)?;
        positive("association.still_gate_mm", self.association.still_gate_mm)?;
        let a = &self.association;
        if !(0.0..=MAX_SETTING).contains(&a.gate_growth_mm_per_s) {
            return Err(TrackerError::Config {
                key: "association.gate_growth_mm_per_s",
                value: a.gate_growth_mm_per_s.to_string(),
                expected: "0 to 1e6 mm/s",
            });
        }
        if !(0.0..=MAX_SETTING).contains(&a.still_gate_growth_mm_per_s2) {
            return Err(TrackerError::Config {
                key: "association.still_gate_growth_mm_per_s2",
                value: a.still_gate_growth_mm_per_s2.to_string(),
                expected: "0 to 1e6 mm/s²",
            });
        }
        if !(0.0..=100.0).contains(&a.depth_gate_sigmas) {
            return Err(TrackerError::Config {
                key: "association.depth_gate_sigmas",
                value: a.depth_gate_sigmas.to_string(),
                expected: "0 to 100 standard deviations",
            });
        }
        if !(0.0..=10.0).contains(&a.coast_s) {
            return Err(TrackerError::Config {
                key: "association.coast_s",
                value: a.coast_s.to_string(),
                expected: "0 to 10 s",
            });
        }
        if !(0.0..=10.0).contains(&a.hidden_coast_s) {
            return Err(TrackerError::Config {
                key: "association.hidden_coast_s",
                value: a.hidden_coast_s.to_string(),
                expected: "0 to 10 s",
            });
        }
        self.validate_depth_filter()?;
        if !(1..=30).contains(&self.association.confirm_frames) {
            return Err(TrackerError::Config {
                key: "association.confirm_frames",
                value: self.association.confirm_frames.to_string(),
                expected: "1 to 30 frames",
            });
        }
        let a = &self.association;
        if !(1..=30).contains(&a.confirm_frames_at_body) {
            return Err(TrackerError::Config {
                key: "association.confirm_frames_at_body",
                value: a.confirm_frames_at_body.to_string(),
                expected: "1 to 30 frames",
            });
        }
        if !(0.0..=1000.0).contains(&a.tip_hop_mm) {
            return Err(TrackerError::Config {
                key: "association.tip_hop_mm",
                value: a.tip_hop_mm.to_string(),
                expected: "0 (off) to 1000 mm",
            });
        }
        self.validate_planes()?;
        let t = &self.touch;
        if !(t.hysteresis_mm >= 0.0 && t.hysteresis_mm <= MAX_SETTING) {
            return Err(TrackerError::Config {
                key: "touch.hysteresis_mm",
                value: t.hysteresis_mm.to_string(),
                expected: "0 to 1e6",
            });
        }
        if !(t.decisive_sd >= 0.0 && t.decisive_sd <= 100.0) {
            return Err(TrackerError::Config {
                key: "touch.decisive_sd",
                value: t.decisive_sd.to_string(),
                expected: "0 to 100 standard deviations (0: always debounce)",
            });
        }
        if !(t.pre_push_mm >= 0.0 && t.pre_push_mm <= MAX_SETTING) {
            return Err(TrackerError::Config {
                key: "touch.pre_push_mm",
                value: t.pre_push_mm.to_string(),
                expected: "0 to 1e6",
            });
        }
        positive("touch.click_max_s", t.click_max_s)?;
        for (key, v) in [
            ("touch.screen.width_mm", t.screen.width_mm),
            ("touch.screen.height_mm", t.screen.height_mm),
        ] {
            if let Some(v) = v {
                positive(key, v)?;
            }
        }
        if !t.screen.centre_mm.iter().all(|c| c.abs() <= MAX_SETTING) {
            return Err(TrackerError::Config {
                key: "touch.screen.centre_mm",
                value: format!("{:?}", t.screen.centre_mm),
                expected: "two numbers within ±1e6 mm",
            });
        }
        match self.filter {
            FilterConfig::Kalman(k) => {
                positive("filter.measurement_var", k.measurement_var)?;
                positive("filter.initial_speed_sd_px_s", k.initial_speed_sd_px_s)?;
                match k.process {
                    ProcessNoise::Diagonal { q_pos, q_vel } => {
                        positive("filter.process.q_pos", q_pos)?;
                        positive("filter.process.q_vel", q_vel)?;
                    }
                    ProcessNoise::WhiteAcceleration { sigma } => {
                        positive("filter.process.sigma", sigma)?
                    }
                }
            }
            FilterConfig::OneEuro(o) => {
                positive("filter.min_cutoff_hz", o.min_cutoff_hz)?;
                positive("filter.d_cutoff_hz", o.d_cutoff_hz)?;
                if !(o.beta >= 0.0 && o.beta <= MAX_SETTING) {
                    return Err(TrackerError::Config {
                        key: "filter.beta",
                        value: o.beta.to_string(),
                        expected: "0 to 1e6",
                    });
                }
            }
            FilterConfig::Imm(i) => {
                positive("filter.initial_speed_sd_px_s", i.initial_speed_sd_px_s)?;
                open_probability("filter.initial_agile_prob", i.initial_agile_prob)?;
                if !(i.min_model_prob > 0.0 && i.min_model_prob < 0.5) {
                    return Err(TrackerError::Config {
                        key: "filter.min_model_prob",
                        value: i.min_model_prob.to_string(),
                        expected: "more than 0 and under 0.5",
                    });
                }
                positive("filter.calm_sigma", i.calm_sigma)?;
                positive("filter.agile_sigma", i.agile_sigma)?;
                positive("filter.measurement_var", i.measurement_var)?;
                open_probability("filter.scatter_calm_prob", i.scatter_calm_prob)?;
                positive("filter.scatter_still_px_s", i.scatter_still_px_s)?;
                positive("filter.scatter_clip_sd", i.scatter_clip_sd)?;
                if i.scatter_window_frames > 10_000 {
                    return Err(TrackerError::Config {
                        key: "filter.scatter_window_frames",
                        value: i.scatter_window_frames.to_string(),
                        expected: "0 (fixed variance) to 10000 frames",
                    });
                }
                if !(i.switch_prob > 0.0 && i.switch_prob < 0.5) {
                    return Err(TrackerError::Config {
                        key: "filter.switch_prob",
                        value: i.switch_prob.to_string(),
                        expected: "more than 0 and under 0.5",
                    });
                }
            }
            FilterConfig::None => {}
        }
        Ok(())
    }
}
