//! The fingertip's depth, filtered with the sensor's own noise: what the touch test reads.
//!
//! The image filters ([`super::PointFilter`]) smooth where the pointer is; the touch state
//! depends on the fingertip's depth, whose noise grows with distance (at 2.2 m a Zcam's
//! fingertip depth scattered by ±30 mm from frame to frame in `tall-user-far`). This filter is a
//! constant-velocity Kalman filter on the fingertip's z (mm, mm/s) with
//!
//! - measurement variance `R = σ̂²`, where `σ̂` is the fingertip depth's own noise, estimated
//!   from the measurements: for a smooth motion sampled at a steady rate the second
//!   difference `z_k − 2 z_{k−1} + z_{k−2}` is noise of variance `6 σ²` plus the
//!   acceleration's `a dt²` (a few mm for a push at 30 fps). Its median absolute value over
//!   the last `noise_window` frames, `σ̂ = 1.4826 · median|Δ²z| / √6`, follows the sensor's
//!   noise at the hand's distance and amplitude, on any camera, and ignores the few frames
//!   of a push. It never goes under `min_noise_mm`. Until the window is full it is at
//!   least the noise the sensor predicts for the fingertip's depth this frame (from the
//!   frame's amplitude, [`crate::noise`]; `initial_noise_mm` when the frame has none, and
//!   then only until 3 consecutive measurements exist): a median of a few second
//!   differences is often far below the noise (at 2.6 m it made the filter follow a 47 mm
//!   outlier into a false touch in `tall-user-far`), while the full window's estimate is
//!   0.9–1.3 times the sensor's figure in the median (tall-user-far, far-hover,
//!   far-user-raise, tap-grid).
//! - process noise of a white acceleration `accel_sigma_mm_s2` (the hand's acceleration
//!   along the optical axis).
//! - an outlier gate: a measurement more than `outlier_gate_sd` standard deviations of its
//!   innovation (`√(P₀₀ + R)`) from the prediction is held, not taken, for one frame. The
//!   fingertip finder sometimes lands on a knuckle or a flying pixel for a frame (in
//!   `wrap-cw20-sides` the tip jumped 55 mm back and 37 mm sideways for one frame in the
//!   middle of a touch, and the touch ended and began again: one tap, two clicks). A second
//!   consecutive outlier that agrees with the held one (within the same gate of it) is a
//!   real move: the filter restarts there, one frame late (while a measurement is held the
//!   prediction's variance grows, and the gate with it, so a hand that keeps moving is
//!   taken within a frame or two). A hand's own acceleration moves
//!   it a few mm a frame from the constant-velocity prediction (a 3-taps-a-second tap of
//!   ±50 mm: 10 mm), under the gate's 5 · 4.4 mm at the least (the process noise alone).
//!
//! Near the camera σ̂ is small and the filter follows the measurement within a frame; far
//! away it smooths more. The fingertip's 3D point is moved along its ray to the filtered z.

use serde::{Deserialize, Serialize};

/// Most frames the noise estimate looks back.
pub const MAX_NOISE_WINDOW: usize = 32;

/// Settings of the fingertip-depth filter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DepthFilterConfig {
    /// Filter the fingertip's depth (false: the touch test reads each frame's measurement).
    pub enabled: bool,
    /// The hand's acceleration along the optical axis, standard deviation, mm/s².
    pub accel_sigma_mm_s2: f32,
    /// Frames of second differences the noise estimate takes the median of (3 to 32).
    pub noise_window: u32,
    /// The fingertip depth's noise before it can be estimated when the frame has no
    /// amplitude to predict it from, mm.
    pub initial_noise_mm: f32,
    /// The smallest noise the estimate reports, mm (the depth's quantisation and the
    /// fingertip's own shape keep real measurements above it).
    pub min_noise_mm: f32,
    /// Standard deviation of a new track's depth speed, mm/s.
    pub initial_speed_sd_mm_s: f32,
    /// A measurement this many standard deviations of its innovation from the prediction
    /// is held for a frame as a suspected outlier (0: every measurement is taken).
    pub outlier_gate_sd: f32,
}

impl Default for DepthFilterConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            accel_sigma_mm_s2: 8000.0,
            noise_window: 15,
            initial_noise_mm: 3.0,
            min_noise_mm: 0.5,
            initial_speed_sd_mm_s: 300.0,
            outlier_gate_sd: 5.0,
        }
    }
}

/// One track's fingertip depth filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthFilter {
    cfg: DepthFilterConfig,
    /// Depth, mm, and its speed, mm/s.
    x: [f32; 2],
    /// Covariance of `x`.
    p: [[f32; 2]; 2],
    /// The last two measurements of an unbroken run (newest last).
    recent: [f32; 2],
    run: u32,
    /// Ring of |second differences|, mm.
    d2: [f32; MAX_NOISE_WINDOW],
    len: usize,
    head: usize,
    /// The last measurement, when the gate held it as a suspected outlier.
    held: Option<f32>,
    /// The sensor's predicted noise of the last measurement, mm (0: unknown).
    sensor_sd: f32,
}

impl DepthFilter {
    /// A filter at measured depth `z_mm`, at rest; `sensor_sd_mm` is the noise the sensor
    /// predicts for it (0: unknown).
    pub fn new(cfg: DepthFilterConfig, z_mm: f32, sensor_sd_mm: f32) -> Self {
        let sd = if sensor_sd_mm > 0.0 {
            sensor_sd_mm
        } else {
            cfg.initial_noise_mm
        };
        let r = sd * sd;
        let v = cfg.initial_speed_sd_mm_s * cfg.initial_speed_sd_mm_s;
        Self {
            cfg,
            x: [z_mm, 0.0],
            p: [[r, 0.0], [0.0, v]],
            recent: [0.0, z_mm],
            run: 1,
            d2: [0.0; MAX_NOISE_WINDOW],
            len: 0,
            head: 0,
            held: None,
            sensor_sd: sensor_sd_mm.max(0.0),
        }
    }

    /// Advances by `dt` seconds.
    pub fn predict(&mut self, dt: f32) {
        let [[p00, p01], [_, p11]] = self.p;
        let s2 = self.cfg.accel_sigma_mm_s2 * self.cfg.accel_sigma_mm_s2;
        let (q00, q01, q11) = (dt.powi(4) / 4.0 * s2, dt.powi(3) / 2.0 * s2, dt * dt * s2);
        self.x[0] += self.x[1] * dt;
        let n00 = p00 + 2.0 * dt * p01 + dt * dt * p11 + q00;
        let n01 = p01 + dt * p11 + q01;
        self.p = [[n00, n01], [n01, p11 + q11]];
    }

    /// Takes this frame's measured depth (`None`: not measured, the run of consecutive
    /// measurements breaks), unless the outlier gate holds it; `sensor_sd_mm` is the noise
    /// the sensor predicts for it (0: unknown).
    pub fn update(&mut self, z_mm: Option<f32>, sensor_sd_mm: f32) {
        let Some(z) = z_mm else {
            self.run = 0;
            self.held = None;
            return;
        };
        if sensor_sd_mm > 0.0 {
            self.sensor_sd = sensor_sd_mm;
        }
        let gate = self.gate_mm();
        if (z - self.x[0]).abs() > gate {
            match self.held.take() {
                Some(h) if (z - h).abs() <= gate => self.restart(z),
                _ => {
                    // Held: its second differences would be an outlier's, not the noise.
                    self.held = Some(z);
                    self.run = 0;
                }
            }
            return;
        }
        self.held = None;
        self.learn_noise(z);
        let sigma = self.noise_mm();
        let r = sigma * sigma;
        let [[p00, p01], [_, p11]] = self.p;
        let s = p00 + r;
        let (k0, k1) = (p00 / s, p01 / s);
        let y = z - self.x[0];
        self.x = [self.x[0] + k0 * y, self.x[1] + k1 * y];
        // Joseph-equivalent for a scalar measurement: P = (I − K H) P.
        self.p = [
            [(1.0 - k0) * p00, (1.0 - k0) * p01],
            [(1.0 - k0) * p01, p11 - k1 * p01],
        ];
    }

    /// How far from the prediction a measurement may lie before the gate holds it, mm
    /// (infinite when the gate is off).
    fn gate_mm(&self) -> f32 {
        if self.cfg.outlier_gate_sd <= 0.0 {
            return f32::INFINITY;
        }
        let sigma = self.noise_mm();
        self.cfg.outlier_gate_sd * (self.p[0][0].max(0.0) + sigma * sigma).sqrt()
    }

    /// Starts again at `z`, at rest with a new track's speed uncertainty; the noise
    /// estimate is kept (the sensor did not change).
    fn restart(&mut self, z: f32) {
        let r = self.noise_mm().powi(2);
        let v = self.cfg.initial_speed_sd_mm_s.powi(2);
        self.x = [z, 0.0];
        self.p = [[r, 0.0], [0.0, v]];
        self.recent = [0.0, z];
        self.run = 1;
    }

    fn learn_noise(&mut self, z: f32) {
        if self.run >= 2 {
            let d2 = (z - 2.0 * self.recent[1] + self.recent[0]).abs();
            self.d2[self.head] = d2;
            let window = (self.cfg.noise_window as usize).clamp(3, MAX_NOISE_WINDOW);
            self.head = (self.head + 1) % window;
            self.len = (self.len + 1).min(window);
        }
        self.recent = [self.recent[1], z];
        self.run = (self.run + 1).min(2);
    }

    /// The fingertip depth's estimated measurement noise, mm.
    pub fn noise_mm(&self) -> f32 {
        let known = self.sensor_sd > 0.0;
        let prior = if known {
            self.sensor_sd
        } else {
            self.cfg.initial_noise_mm
        };
        let window = (self.cfg.noise_window as usize).clamp(3, MAX_NOISE_WINDOW);
        let sigma = if self.len < 3 {
            prior
        } else {
            let mut v = self.d2;
            let v = &mut v[..self.len];
            let mid = self.len / 2;
            let (_, m, _) = v.select_nth_unstable_by(mid, f32::total_cmp);
            let measured = 1.4826 * *m / 6f32.sqrt();
            if known && self.len < window {
                measured.max(prior)
            } else {
                measured
            }
        };
        sigma.max(self.cfg.min_noise_mm)
    }

    /// Whether the last update held its measurement as a suspected outlier: the filtered
    /// depth is then the prediction alone, from a speed that the frame before may have
    /// corrupted (a fingertip 46 mm too near, just inside the gate, gave a 1 m user's filter
    /// a speed of −1 m/s; the true depth of the next frame was held, and the prediction
    /// crossed the touch plane). The touch test decides nothing on such a frame.
    pub fn holding(&self) -> bool {
        self.held.is_some()
    }

    /// The filtered depth, mm.
    pub fn depth_mm(&self) -> f32 {
        self.x[0]
    }

    /// The filtered depth's standard deviation, mm.
    pub fn sd_mm(&self) -> f32 {
        self.p[0][0].max(0.0).sqrt()
    }

    /// `tip_mm` (camera frame, mm) moved along its ray to the filtered depth.
    pub fn place(&self, tip_mm: [f32; 3]) -> [f32; 3] {
        if tip_mm[2] <= 0.0 {
            return tip_mm;
        }
        let k = self.x[0] / tip_mm[2];
        tip_mm.map(|c| c * k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Standard normal draws (xorshift64 and Box–Muller): the tracker has no RNG crate.
    fn normals(mut state: u64) -> impl FnMut() -> f32 {
        let mut uniform = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        move || {
            let (u, v) = (uniform(), uniform());
            ((-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()) as f32
        }
    }

    fn run(sigma: f32, frames: usize) -> (DepthFilter, f32, f32) {
        let mut normal = normals(0x9E37_79B9_7F4A_7C15);
        let mut f = DepthFilter::new(DepthFilterConfig::default(), 2500.0, 0.0);
        let (mut raw, mut filtered) = (0.0, 0.0);
        for _ in 0..frames {
            f.predict(1.0 / 30.0);
            let n = normal();
            let z = 2500.0 + sigma * n;
            f.update(Some(z), 0.0);
            raw += (z - 2500.0).powi(2);
            filtered += (f.depth_mm() - 2500.0).powi(2);
        }
        let n = frames as f32;
        (f, (raw / n).sqrt(), (filtered / n).sqrt())
    }

    /// Over `runs` new tracks at rest at 2.5 m under noise σ 20 mm, the mean of each
    /// track's largest filtered error in its first half second; the filter told the
    /// sensor's noise (`sensor_sd`, 0: not told).
    fn young_track_excursion(sensor_sd: f32, runs: u64) -> f32 {
        let mut total = 0.0;
        for r in 0..runs {
            let mut normal = normals(0x9E37_79B9_7F4A_7C15 ^ (r + 1).wrapping_mul(0x2545_F491));
            let mut f = DepthFilter::new(
                DepthFilterConfig::default(),
                2500.0 + 20.0 * normal(),
                sensor_sd,
            );
            let mut worst = 0.0f32;
            for _ in 0..15 {
                f.predict(1.0 / 30.0);
                f.update(Some(2500.0 + 20.0 * normal()), sensor_sd);
                worst = worst.max((f.depth_mm() - 2500.0).abs());
            }
            total += worst;
        }
        total / runs as f32
    }

    #[test]
    fn the_sensors_noise_keeps_a_young_track_from_following_its_first_noisy_frames() {
        // Until the noise window fills, a median of a few second differences is often far
        // under the noise, and the filter follows single frames (at 2.6 m, into a false
        // touch). Told the sensor's figure, it does not.
        let blind = young_track_excursion(0.0, 200);
        let told = young_track_excursion(20.0, 200);
        // Measured: 27.7 mm told, 48.4 mm blind.
        assert!(
            told < 0.7 * blind,
            "largest error {told} mm told, {blind} mm blind"
        );
    }

    #[test]
    fn the_noise_estimate_follows_the_measurements_and_the_filter_reduces_it() {
        for sigma in [2.0f32, 8.0, 20.0] {
            let (f, raw, filtered) = run(sigma, 600);
            let est = f.noise_mm();
            assert!(
                (est - sigma).abs() < 0.35 * sigma,
                "σ {sigma}: estimated {est}"
            );
            // Where the noise is small against a frame's acceleration (σ_a dt² = 8.9 mm) the
            // filter follows the measurement; where it is large it smooths.
            let most = if sigma >= 20.0 { 0.8 } else { 1.0 };
            assert!(filtered < most * raw, "σ {sigma}: {filtered} vs raw {raw}");
        }
    }

    #[test]
    fn a_push_is_followed_within_a_frame_when_the_noise_is_small() {
        // 0.3 m/s toward the camera from 1 m, noise-free: the filter's lag stays under a
        // frame's travel (10 mm) once the push is under way.
        let cfg = DepthFilterConfig {
            min_noise_mm: 1.0,
            ..DepthFilterConfig::default()
        };
        let mut f = DepthFilter::new(cfg, 1000.0, 0.0);
        for i in 0..30 {
            f.predict(1.0 / 30.0);
            let z = if i < 10 {
                1000.0
            } else {
                1000.0 - 10.0 * (i - 9) as f32
            };
            f.update(Some(z), 0.0);
            if i > 14 {
                assert!(
                    (f.depth_mm() - z).abs() < 10.0,
                    "frame {i}: {} vs {z}",
                    f.depth_mm()
                );
            }
        }
    }

    /// Holds at 1 m with 2 mm of noise for `frames`, then feeds `z`; returns the filter.
    fn settled(cfg: DepthFilterConfig, frames: usize) -> DepthFilter {
        let mut normal = normals(0x2545_F491_4F6C_DD1D);
        let mut f = DepthFilter::new(cfg, 1000.0, 0.0);
        for _ in 0..frames {
            f.predict(1.0 / 30.0);
            f.update(Some(1000.0 + 2.0 * normal()), 0.0);
        }
        f
    }

    #[test]
    fn a_single_frame_outlier_is_held_and_a_sustained_jump_is_taken_a_frame_later() {
        let cfg = DepthFilterConfig::default();
        // One frame 55 mm behind (the fingertip finder on a knuckle), then back.
        let mut f = settled(cfg, 40);
        f.predict(1.0 / 30.0);
        f.update(Some(1055.0), 0.0);
        assert!((f.depth_mm() - 1000.0).abs() < 5.0, "{}", f.depth_mm());
        assert!(
            f.holding(),
            "the outlier is held: the touch test decides nothing"
        );
        f.predict(1.0 / 30.0);
        f.update(Some(1000.0), 0.0);
        assert!((f.depth_mm() - 1000.0).abs() < 5.0, "{}", f.depth_mm());
        assert!(!f.holding());
        // The hand really moved 60 mm and stays there: held one frame, then taken.
        let mut f = settled(cfg, 40);
        f.predict(1.0 / 30.0);
        f.update(Some(940.0), 0.0);
        assert!(f.depth_mm() > 990.0, "{}", f.depth_mm());
        f.predict(1.0 / 30.0);
        f.update(Some(941.0), 0.0);
        assert!((f.depth_mm() - 941.0).abs() < 3.0, "{}", f.depth_mm());
    }

    #[test]
    fn with_the_gate_off_every_measurement_is_taken() {
        let cfg = DepthFilterConfig {
            outlier_gate_sd: 0.0,
            ..DepthFilterConfig::default()
        };
        let mut f = settled(cfg, 40);
        f.predict(1.0 / 30.0);
        f.update(Some(1055.0), 0.0);
        assert!(f.depth_mm() > 1020.0, "{}", f.depth_mm());
    }
}
