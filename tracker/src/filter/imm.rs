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
    /// Measurement variance, px².
    pub measurement_var: f32,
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

    /// The combined state `(x, y, dx, dy)`.
    pub fn state(&self) -> Vector4<f32> {
        self.models[0].x * self.mu[0] + self.models[1].x * self.mu[1]
    }

    /// Probability that the agile model holds.
    pub fn agile_probability(&self) -> f32 {
        self.mu[1]
    }
}
