//! An interacting multiple model (IMM) filter of two constant-velocity models: *calm*
//! (small acceleration noise: still when the hand is still) and *agile* (large: quick on a
//! sudden move) — the answer to the paper's stated weakness.
//!
//! Each step (Blom & Bar-Shalom 1988):
//! 1. mixing: `c_j = Σ_i p_ij μ_i`, `μ_{i|j} = p_ij μ_i / c_j`, each model starts from
//!    `x0_j = Σ_i μ_{i|j} x_i`, `P0_j = Σ_i μ_{i|j} (P_i + (x_i − x0_j)(x_i − x0_j)ᵀ)`;
//! 2. each model predicts and updates (the Kalman equations of [`super::kalman`]);
//! 3. model probabilities `μ_j ∝ Λ_j c_j`, with `Λ_j` the Gaussian likelihood of model j's
//!    innovation (1 for a missed measurement);
//! 4. the output is the mixture `x = Σ_j μ_j x_j`.
//!
//! The measurement variance `R` is each track's own: it starts at `measurement_var` and,
//! while the calm model holds (`μ_calm ≥ scatter_calm_prob`, 0.9) and thinks the hand still
//! (under `scatter_still_px_s`, 15 px/s), follows the calm model's innovations,
//! `R ← R + (½|z − x⁻|² − P⁻_pos − R) / N` over `scatter_window_frames` N, each clipped at
//! `scatter_clip_sd` (3) σ, never below `measurement_var` (the
//! adaptive `R` of Mehra 1970 and Sage & Husa 1969, held to rest). A fingertip read off a
//! far, noisy hand scatters by pixels, mostly as hops to the palm's corner on a few frames
//! in a hundred, and one near the camera by a fraction of one: with one fixed `R` the far
//! hand's pointer followed its scatter (the Zcam at 2.2–2.6 m, 1.9 px of jitter while
//! still) or the near one lagged. Learned, `R` settles at 2–3 px² on far-dark-skin's hand at
//! 2.6 m and at 1.0–1.3 px² on the near scenarios, where the frame a hand starts to move,
//! still counted as scatter, raises it a little. A moving hand teaches it nothing: on a
//! curve the calm model trails the hand by more than the reading scatters.

use nalgebra::{Matrix4, Vector4};
use serde::{Deserialize, Serialize};

use super::kalman::{CvKalman, ProcessNoise};

/// IMM parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImmConfig {
    /// Calm model's acceleration noise, px/s².
    pub calm_sigma: f32,
    /// Agile model's acceleration noise, px/s².
    pub agile_sigma: f32,
    /// Least measurement variance, px²: the variance a track starts with, and the floor of
    /// the one it learns (`scatter_window_frames`).
    pub measurement_var: f32,
    /// Frames over which a track learns how much its own fingertip reading scatters while
    /// the hand is calm (an exponential average of the calm model's innovations, less the
    /// prediction's own variance); 0 keeps `measurement_var`. A fingertip read on a noisy
    /// far hand scatters by 2–3 pixels (the Zcam at 2.2–2.6 m: the reading hops to the
    /// palm's corner on a few frames in a hundred), one 1 m away by a fraction of a pixel.
    pub scatter_window_frames: u32,
    /// Least probability of the calm model for a frame's innovation to count as the
    /// reading's scatter.
    pub scatter_calm_prob: f32,
    /// Fastest the calm model may think the hand moves for a frame's innovation to count as
    /// the reading's scatter, px/s (15: half a pixel a frame at 30 Hz): a hand moving on a
    /// curve leaves the calm model behind by more than its reading scatters.
    pub scatter_still_px_s: f32,
    /// Largest innovation, in standard deviations of its covariance, that counts at its
    /// full size (a larger one counts as this large, so one outlier frame does not throw
    /// the learned variance).
    pub scatter_clip_sd: f32,
    /// Probability per frame of switching model.
    pub switch_prob: f32,
    /// Standard deviation of a new track's speed per axis, px/s.
    pub initial_speed_sd_px_s: f32,
    /// Probability that a new track's hand is moving fast (the agile model).
    pub initial_agile_prob: f32,
    /// Least probability either model keeps, so the filter can always switch back.
    pub min_model_prob: f32,
}

impl Default for ImmConfig {
    fn default() -> Self {
        Self {
            calm_sigma: 5.0,
            agile_sigma: 10_000.0,
            measurement_var: 1.0,
            scatter_window_frames: 30,
            scatter_calm_prob: 0.9,
            scatter_still_px_s: 15.0,
            scatter_clip_sd: 3.0,
            switch_prob: 0.02,
            initial_speed_sd_px_s: 100.0,
            initial_agile_prob: 0.1,
            min_model_prob: 1e-4,
        }
    }
}

/// The two-model IMM's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Imm {
    models: [CvKalman; 2],
    mu: [f32; 2],
    switch: f32,
    min_prob: f32,
    /// The configured (least) measurement variance, px².
    r_floor: f32,
    /// Weight of a frame in the learned variance (0: fixed).
    r_rate: f32,
    /// `scatter_calm_prob`: the least calm-model probability at which a frame's innovation
    /// counts.
    least_calm_prob: f32,
    /// `scatter_still_px_s`: the most speed, px/s, at which it counts.
    still_px_s: f32,
    /// `scatter_clip_sd`.
    clip_sd: f32,
}

fn likelihood(k: &CvKalman, z: [f32; 2]) -> f32 {
    // Before the update: the innovation and its covariance under the model's prediction.
    let s00 = k.p[(0, 0)] + k.r;
    let s11 = k.p[(1, 1)] + k.r;
    let s01 = k.p[(0, 1)];
    let det = s00 * s11 - s01 * s01;
    if det.is_nan() || det <= 0.0 {
        return 1e-30;
    }
    let (y0, y1) = (z[0] - k.x[0], z[1] - k.x[1]);
    let m = (s11 * y0 * y0 - 2.0 * s01 * y0 * y1 + s00 * y1 * y1) / det;
    ((-0.5 * m).exp() / (2.0 * std::f32::consts::PI * det.sqrt())).max(1e-30)
}

impl Imm {
    /// A filter at `z` at rest, calm with probability `1 − initial_agile_prob`.
    pub fn new(cfg: ImmConfig, z: [f32; 2]) -> Self {
        let r = cfg.measurement_var;
        let v0 = cfg.initial_speed_sd_px_s * cfg.initial_speed_sd_px_s;
        Self {
            models: [
                CvKalman::new(
                    z,
                    ProcessNoise::WhiteAcceleration {
                        sigma: cfg.calm_sigma,
                    },
                    r,
                    v0,
                ),
                CvKalman::new(
                    z,
                    ProcessNoise::WhiteAcceleration {
                        sigma: cfg.agile_sigma,
                    },
                    r,
                    v0,
                ),
            ],
            mu: [1.0 - cfg.initial_agile_prob, cfg.initial_agile_prob],
            switch: cfg.switch_prob,
            min_prob: cfg.min_model_prob,
            r_floor: r,
            r_rate: match cfg.scatter_window_frames {
                0 => 0.0,
                n => 1.0 / n as f32,
            },
            least_calm_prob: cfg.scatter_calm_prob,
            still_px_s: cfg.scatter_still_px_s,
            clip_sd: cfg.scatter_clip_sd,
        }
    }

    /// Mixing and prediction by `dt` seconds.
    pub fn predict(&mut self, dt: f32) {
        let p = [
            [1.0 - self.switch, self.switch],
            [self.switch, 1.0 - self.switch],
        ];
        let c = [
            p[0][0] * self.mu[0] + p[1][0] * self.mu[1],
            p[0][1] * self.mu[0] + p[1][1] * self.mu[1],
        ];
        let mut mixed = self.models;
        for j in 0..2 {
            let w = [p[0][j] * self.mu[0] / c[j], p[1][j] * self.mu[1] / c[j]];
            let x0: Vector4<f32> = self.models[0].x * w[0] + self.models[1].x * w[1];
            let mut p0 = Matrix4::zeros();
            for (i, m) in self.models.iter().enumerate() {
                let d = m.x - x0;
                p0 += (m.p + d * d.transpose()) * w[i];
            }
            mixed[j].x = x0;
            mixed[j].p = p0;
        }
        self.models = mixed;
        self.mu = c;
        for m in &mut self.models {
            m.predict(dt);
        }
    }

    /// Updates with measurement `z` (after [`Imm::predict`]).
    pub fn update(&mut self, z: [f32; 2]) {
        let l = [
            likelihood(&self.models[0], z),
            likelihood(&self.models[1], z),
        ];
        self.learn_scatter(z);
        for m in &mut self.models {
            m.update(z);
        }
        let a = [l[0] * self.mu[0], l[1] * self.mu[1]];
        let sum = a[0] + a[1];
        if sum > 0.0 && sum.is_finite() {
            self.mu = [a[0] / sum, a[1] / sum];
        }
        // Keep either model alive, so the filter can always switch back.
        self.mu = [self.mu[0].clamp(self.min_prob, 1.0 - self.min_prob), 0.0];
        self.mu[1] = 1.0 - self.mu[0];
    }

    /// Learns the measurement variance from the calm model's innovation `z − x⁻` while the
    /// hand is calm: its mean square per axis less the prediction's variance, clipped at
    /// `scatter_clip_sd`, averaged over `scatter_window_frames`, never below the floor.
    fn learn_scatter(&mut self, z: [f32; 2]) {
        let calm = &self.models[0];
        let speed = calm.x[2].hypot(calm.x[3]);
        if self.r_rate == 0.0 || self.mu[0] < self.least_calm_prob || speed > self.still_px_s {
            return;
        }
        let p = 0.5 * (calm.p[(0, 0)] + calm.p[(1, 1)]);
        let (y0, y1) = (z[0] - calm.x[0], z[1] - calm.x[1]);
        let clip = self.clip_sd * self.clip_sd * (p + calm.r);
        let e = (0.5 * (y0 * y0 + y1 * y1)).min(clip) - p;
        let r = (calm.r + self.r_rate * (e - calm.r)).max(self.r_floor);
        if r.is_finite() {
            for m in &mut self.models {
                m.r = r;
            }
        }
    }

    /// The learned measurement variance, px².
    pub fn measurement_var(&self) -> f32 {
        self.models[0].r
    }

    /// The combined state `(x, y, dx, dy)`.
    pub fn state(&self) -> Vector4<f32> {
        self.models[0].x * self.mu[0] + self.models[1].x * self.mu[1]
    }

    /// Probability that the agile model holds.
    pub fn agile_probability(&self) -> f32 {
        self.mu[1]
    }
}
