//! Association: which measured hand continues which track.
//!
//! Each track's filter predicts where its fingertip will be. A measurement may continue a
//! track when it lies within the track's gate around that prediction: `gate_mm` at the
//! measurement's depth, widened by `gate_growth_mm_per_s` for every second the track has
//! gone without a measurement, so a hand lost for a while is found again where it can have
//! got to since ([`Gate`]); `still_gate_mm` while a confirmed track's hand is still,
//! widened by `still_gate_growth_mm_per_s2` as far as a hand from rest can have got. The
//! gate holds along the line of sight as across it, beyond the depth noise
//! (`depth_gate_sigmas`, [`DepthGate`]); a weak measurement (a hand only where a track
//! expects it) only within a confirmed track's gate as measured last frame.
//! Measurements go first to confirmed tracks, then to tentative ones ([`associate`]): a
//! fragment that appeared while a hand was hidden never takes the hand's measurement from
//! its own track. Within each stage the exhaustive least-cost assignment (at most 8 × 8, so
//! exhaustive is cheap) first matches as many pairs as possible and then minimises the sum
//! of image distances, so two hands that cross keep their ids: each is matched to its own
//! prediction, not to the nearest last position.
/// Most tracks and measurements handled at once.
pub const MAX: usize = 8;

/// The best assignment: `assign[t] = Some(m)` matches track `t` with measurement `m`.
/// `cost[t][m]` is `None` outside the gate.
pub fn assign(
    cost: &[[Option<f32>; MAX]; MAX],
    tracks: usize,
    measurements: usize,
) -> [Option<usize>; MAX] {
    let mut best = ([None; MAX], 0usize, f32::INFINITY);
    let mut cur = [None; MAX];
    let mut used = [false; MAX];
    search(
        cost,
        tracks.min(MAX),
        measurements.min(MAX),
        0,
        &mut cur,
        &mut used,
        0,
        0.0,
        &mut best,
    );
    best.0
}

/// One track's gate this frame: a capsule of `radius_mm` around the path from where the
/// track was last estimated to where its filter predicts it now. A hand that stopped while
/// hidden is found where it was, one that went on where it went; and a filter that took a
/// noisy jump for a velocity does not lose the hand that stayed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gate {
    /// The track's estimate at its last measurement, pixels.
    pub last_px: [f32; 2],
    /// The predicted fingertip, pixels.
    pub predicted_px: [f32; 2],
    /// The gate's radius, mm at the measurement's depth.
    pub radius_mm: f32,
    /// Its radius while the track's hand is still ([`Gate::radius_at`]), mm: `still_gate_mm`
    /// and, while the track is lost, as far again as a hand from rest can have got.
    pub still_radius_mm: f32,
    /// The path below which the hand is still, mm (`tip_hop_mm`).
    pub still_path_mm: f32,
    /// Confirmed tracks are matched before tentative ones.
    pub confirmed: bool,
    /// The area of the region the track's fingertip was last read on, pixels (0: none).
    pub last_area_px: u32,
    /// Where along the line of sight the track's fingertip can be ([`DepthGate`]); `None`:
    /// anywhere (the image-plane gate alone).
    pub depth: Option<DepthGate>,
    /// The gate's radius moving and still as measured last frame, not widened for the time
    /// lost (`gate_mm`, `still_gate_mm`), mm: what admits a weak candidate.
    pub unwidened_mm: [f32; 2],
}

/// The depth part of a track's gate: the fingertip's depth goes from `last_mm` (the last
/// measurement) to `predicted_mm` (its depth filter's prediction), within `sd_mm` of
/// either (the filter's uncertainty and the fingertip depth's measured scatter). How far a
/// measurement's depth lies from that span, less `sigmas` of its own noise and of `sd_mm`,
/// and how far it lies from the gate's path across the image are one distance in 3D, held
/// to the gate's radius: a hand moves as far along the line of sight as across it. The
/// elbow of a hand held beside the shoulder lies 183 mm from a track lost for a frame in the
/// image, inside its widened gate (217 mm), and 255 mm behind it (beside-shoulder).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthGate {
    /// The fingertip's last measured depth, mm.
    pub last_mm: f32,
    /// Its predicted depth, mm.
    pub predicted_mm: f32,
    /// One standard deviation of the track's depth, mm: its filter's uncertainty (which
    /// grows while the track is lost) and the fingertip depth's measured scatter.
    pub sd_mm: f32,
    /// The scatter alone, mm: the gate as measured last frame, for a weak candidate.
    pub scatter_mm: f32,
    /// How many standard deviations of noise a measurement's depth is allowed.
    pub sigmas: f32,
}

impl DepthGate {
    /// How far `z_mm`, with noise `sd_mm`, lies beyond the noise allowed from the span
    /// the fingertip's depth can be in, mm (0 within it); `unwidened`: with the track's
    /// depth noise as measured, not grown while lost.
    pub fn excess_mm(&self, z_mm: f32, sd_mm: f32, unwidened: bool) -> f32 {
        let (lo, hi) = (
            self.last_mm.min(self.predicted_mm),
            self.last_mm.max(self.predicted_mm),
        );
        let off = (lo - z_mm).max(z_mm - hi).max(0.0);
        let track_sd = if unwidened {
            self.scatter_mm
        } else {
            self.sd_mm
        };
        let noise = self.sigmas * track_sd.hypot(sd_mm.max(0.0));
        (off - noise).max(0.0)
    }
}

impl Gate {
    /// The gate of a track last estimated at `last_px`, predicted at `predicted_px`, lost
    /// for `lost_s` seconds (0: measured last frame).
    pub fn new(
        last_px: [f32; 2],
        predicted_px: [f32; 2],
        cfg: &crate::config::AssocConfig,
        lost_s: f32,
        confirmed: bool,
    ) -> Self {
        let radius_mm = cfg.gate_mm + cfg.gate_growth_mm_per_s * lost_s;
        let unwidened_mm = [cfg.gate_mm, cfg.still_gate_mm.min(cfg.gate_mm)];
        // A tentative track has no velocity yet. A lost still hand started from rest.
        let from_rest_mm = 0.5 * cfg.still_gate_growth_mm_per_s2 * lost_s * lost_s;
        let still_radius_mm = if confirmed {
            radius_mm.min(cfg.still_gate_mm + from_rest_mm)
        } else {
            radius_mm
        };
        Self {
            last_px,
            predicted_px,
            radius_mm,
            still_radius_mm,
            still_path_mm: cfg.tip_hop_mm,
            confirmed,
            last_area_px: 0,
            depth: None,
            unwidened_mm,
        }
    }

    /// Whether candidate `c` lies within the gate (across the image and, with a
    /// [`DepthGate`], along the line of sight; a weak one only in a confirmed track's gate,
    /// as measured last frame); its cost, the image distance to the gate's path in pixels,
    /// when it does.
    pub fn admits(&self, c: &Candidate) -> Option<f32> {
        if c.weak && !self.confirmed {
            return None;
        }
        let d = self.distance_px(c.tip_px);
        let radius = match (c.weak, self.is_still(c.mm_per_px)) {
            (false, _) => self.radius_at(c.mm_per_px),
            (true, still) => self.unwidened_mm[still as usize],
        };
        let along = self
            .depth
            .map_or(0.0, |g| g.excess_mm(c.z_mm, c.sd_mm, c.weak));
        ((d * c.mm_per_px).hypot(along) <= radius).then_some(d)
    }

    /// Length of the gate's path, from the last estimate to the prediction, pixels: how far
    /// the track's filter expects its hand to have moved.
    pub fn path_px(&self) -> f32 {
        let (a, b) = (self.last_px, self.predicted_px);
        ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
    }

    /// Whether the track's hand is still, for a measurement where the image scale is
    /// `mm_per_px`: its filter predicts it to move less than `still_path_mm` this frame.
    pub fn is_still(&self, mm_per_px: f32) -> bool {
        self.path_px() * mm_per_px < self.still_path_mm
    }

    /// The gate's radius for a measurement where the image scale is `mm_per_px`, mm:
    /// `still_radius_mm` while the hand is still ([`Gate::is_still`]).
    pub fn radius_at(&self, mm_per_px: f32) -> f32 {
        if self.is_still(mm_per_px) {
            self.still_radius_mm
        } else {
            self.radius_mm
        }
    }

    /// Distance from `p` to the gate's path, pixels.
    pub fn distance_px(&self, p: [f32; 2]) -> f32 {
        let (a, b) = (self.last_px, self.predicted_px);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len2 = dx * dx + dy * dy;
        let s = if len2 > 0.0 {
            (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (qx, qy) = (a[0] + s * dx, a[1] + s * dy);
        ((p[0] - qx).powi(2) + (p[1] - qy).powi(2)).sqrt()
    }
}

/// A measured fingertip: pixels, and mm per pixel at its depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Fingertip, pixels.
    pub tip_px: [f32; 2],
    /// The image scale at the fingertip's depth, mm per pixel.
    pub mm_per_px: f32,
    /// The fingertip's depth, mm.
    pub z_mm: f32,
    /// The fingertip depth's noise, one standard deviation, mm.
    pub sd_mm: f32,
    /// A hand only where a confirmed track expects it ([`crate::moments::Blob::weak`]):
    /// only a confirmed track's gate as measured last frame admits it, not widened for
    /// the time lost.
    pub weak: bool,
}

/// Matches candidates to gated tracks: confirmed tracks first, then tentative ones with
/// what is left. `result[t] = Some(m)`: track `t` continues with candidate `m`.
pub fn associate(gates: &[Gate], candidates: &[Candidate]) -> [Option<usize>; MAX] {
    let (nt, nm) = (gates.len().min(MAX), candidates.len().min(MAX));
    let mut result = [None; MAX];
    let mut taken = [false; MAX];
    for confirmed in [true, false] {
        let mut cost = [[None; MAX]; MAX];
        for (ti, g) in gates[..nt].iter().enumerate() {
            if g.confirmed != confirmed {
                continue;
            }
            for (mi, c) in candidates[..nm].iter().enumerate() {
                if taken[mi] {
                    continue;
                }
                cost[ti][mi] = g.admits(c);
            }
        }
        let stage = assign(&cost, nt, nm);
        for (ti, m) in stage[..nt].iter().enumerate() {
            if let Some(mi) = *m {
                result[ti] = Some(mi);
                taken[mi] = true;
            }
        }
    }
    result
}

#[allow(clippy::too_many_arguments)]
fn search(
    cost: &[[Option<f32>; MAX]; MAX],
    tracks: usize,
    measurements: usize,
    t: usize,
    cur: &mut [Option<usize>; MAX],
    used: &mut [bool; MAX],
    matched: usize,
    sum: f32,
    best: &mut ([Option<usize>; MAX], usize, f32),
) {
    if t == tracks {
        if matched > best.1 || (matched == best.1 && sum < best.2) {
            *best = (*cur, matched, sum);
        }
        return;
    }
    // Leave track t unmatched.
    cur[t] = None;
    search(
        cost,
        tracks,
        measurements,
        t + 1,
        cur,
        used,
        matched,
        sum,
        best,
    );
    for m in 0..measurements {
        if used[m] {
            continue;
        }
        if let Some(c) = cost[t][m] {
            used[m] = true;
            cur[t] = Some(m);
            search(
                cost,
                tracks,
                measurements,
                t + 1,
                cur,
                used,
                matched + 1,
                sum + c,
                best,
            );
            used[m] = false;
            cur[t] = None;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn assignment_prefers_more_matches_then_lower_cost() {
        let mut cost = [[None; MAX]; MAX];
        // Track 0 is near both; track 1 only near measurement 0.
        cost[0][0] = Some(1.0);
        cost[0][1] = Some(2.0);
        cost[1][0] = Some(5.0);
        let a = assign(&cost, 2, 2);
        assert_eq!(a[0], Some(1));
        assert_eq!(a[1], Some(0));
        let mut cost = [[None; MAX]; MAX];
        cost[0][0] = Some(3.0);
        cost[0][1] = Some(1.0);
        cost[1][0] = Some(1.0);
        cost[1][1] = Some(3.0);
        let a = assign(&cost, 2, 2);
        assert_eq!((a[0], a[1]), (Some(1), Some(0)));
        assert_eq!(assign(&[[None; MAX]; MAX], 3, 3)[..3], [None, None, None]);
    }

    #[test]
    fn a_confirmed_track_takes_its_hand_before_a_fragment_and_a_lost_track_widens_its_gate() {
        let cfg = crate::config::AssocConfig::default();
        let at = |x: f32| Candidate {
            tip_px: [x, 0.0],
            mm_per_px: 1.0,
            z_mm: 1000.0,
            sd_mm: 0.0,
            weak: false,
        };
        // The tentative track sits right on the measurement, the confirmed one 100 mm off:
        // the confirmed track still gets it.
        let still = |x: f32, lost_s: f32, confirmed: bool| {
            Gate::new([x, 0.0], [x, 0.0], &cfg, lost_s, confirmed)
        };
        let gates = [still(0.0, 0.0, false), still(100.0, 0.0, true)];
        let a = associate(&gates, &[at(0.0)]);
        assert_eq!((a[0], a[1]), (None, Some(0)));
        // 300 mm from the prediction: outside a fresh gate, inside one lost for 0.2 s.
        assert_eq!(associate(&[still(0.0, 0.0, true)], &[at(300.0)])[0], None);
        let lost = still(0.0, 0.2, true);
        assert!(lost.radius_mm >= 300.0, "{lost:?}");
        assert_eq!(associate(&[lost], &[at(300.0)])[0], Some(0));
        // A prediction that ran off 500 mm still finds the hand where it was last.
        let ran_off = Gate::new([0.0, 0.0], [500.0, 0.0], &cfg, 0.0, true);
        assert_eq!(ran_off.distance_px([0.0, 0.0]), 0.0);
        assert_eq!(ran_off.distance_px([250.0, 30.0]), 30.0);
        assert_eq!(ran_off.distance_px([540.0, 30.0]), 50.0);
    }

    #[test]
    fn a_still_hand_s_gate_is_narrower_than_a_moving_one_s() {
        // Elbow-in-front: the hand at rest, its elbow's end 150 mm below, 1 mm a pixel.
        let cfg = crate::config::AssocConfig::default();
        let elbow = [Candidate {
            tip_px: [0.0, 150.0],
            mm_per_px: 1.0,
            z_mm: 1000.0,
            sd_mm: 0.0,
            weak: false,
        }];
        let gate = |to: f32, lost_s: f32, confirmed: bool| {
            Gate::new([0.0, 0.0], [0.0, to], &cfg, lost_s, confirmed)
        };
        assert!(cfg.still_gate_mm < 150.0 && 150.0 <= cfg.gate_mm);
        assert_eq!(associate(&[gate(0.0, 0.0, true)], &elbow)[0], None);
        // Still by less than `tip_hop_mm`: the still gate; the palm's hop stays inside.
        assert_eq!(associate(&[gate(20.0, 0.0, true)], &elbow)[0], None);
        let palm = [Candidate {
            tip_px: [0.0, 100.0],
            ..elbow[0]
        }];
        assert_eq!(associate(&[gate(0.0, 0.0, true)], &palm)[0], Some(0));
        // Moving, or tentative (no velocity yet): the whole gate.
        assert_eq!(associate(&[gate(40.0, 0.0, true)], &elbow)[0], Some(0));
        assert_eq!(associate(&[gate(0.0, 0.0, false)], &elbow)[0], Some(0));
        // Lost, the still gate widens as far as a hand from rest can have got, a·t²/2:
        // 17 mm in a frame (the elbow stays out), 150 mm in three; never past the moving
        // gate, which widens at a hand's speed.
        let frame_s = 1.0 / 30.0;
        assert_eq!(associate(&[gate(0.0, frame_s, true)], &elbow)[0], None);
        assert_eq!(
            associate(&[gate(0.0, 3.0 * frame_s, true)], &elbow)[0],
            Some(0)
        );
        let long = gate(0.0, 0.5, true);
        let a = cfg.still_gate_growth_mm_per_s2;
        assert_eq!(long.radius_mm, cfg.gate_mm + cfg.gate_growth_mm_per_s * 0.5);
        assert!(cfg.still_gate_mm + 0.5 * a * 0.25 > long.radius_mm);
        assert_eq!(long.still_radius_mm, long.radius_mm);
    }

    #[test]
    fn the_gate_holds_along_the_line_of_sight_and_a_weak_candidate_only_unwidened() {
        // Beside-shoulder: a hand at 1.3 m lost for a frame, its elbow 183 mm off in the
        // image and 255 mm behind it; 1 mm a pixel.
        let cfg = crate::config::AssocConfig::default();
        let frame_s = 1.0 / 30.0;
        let mut g = Gate::new([0.0, 0.0], [0.0, 40.0], &cfg, frame_s, true);
        g.depth = Some(DepthGate {
            last_mm: 1290.0,
            predicted_mm: 1291.0,
            sd_mm: 31.7,
            scatter_mm: 20.0,
            sigmas: cfg.depth_gate_sigmas,
        });
        let at = |y: f32, z_mm: f32| Candidate {
            tip_px: [0.0, y],
            mm_per_px: 1.0,
            z_mm,
            sd_mm: 9.6,
            weak: false,
        };
        assert!(g.radius_mm > 183.0, "{g:?}");
        assert_eq!(g.admits(&at(223.0, 1546.0)), None, "the elbow");
        assert_eq!(g.admits(&at(223.0, 1300.0)), Some(183.0), "the hand");
        // Depth noise within 3 σ of the track's and the measurement's is no distance.
        let depth = g.depth.expect("depth gate");
        let sigma = 31.7f32.hypot(9.6);
        assert_eq!(depth.excess_mm(1290.0 - 2.9 * sigma, 9.6, false), 0.0);
        assert!(depth.excess_mm(1291.0 + 4.0 * sigma, 9.6, false) > 0.0);
        // Without a depth gate only the image counts.
        let flat = Gate { depth: None, ..g };
        assert!(flat.admits(&at(223.0, 1546.0)).is_some());
        // A weak candidate: only a confirmed track's gate as measured last frame.
        let weak = |y: f32| Candidate {
            weak: true,
            ..at(y, 1300.0)
        };
        assert!(cfg.gate_mm < 183.0);
        assert_eq!(g.admits(&weak(223.0)), None);
        assert!(g.admits(&weak(40.0 + cfg.gate_mm - 1.0)).is_some());
        let tentative = Gate {
            confirmed: false,
            ..g
        };
        assert_eq!(tentative.admits(&weak(40.0)), None);
        assert!(tentative.admits(&at(40.0, 1300.0)).is_some());
    }
}
