//! The paper's constant-velocity Kalman filter, with matrices sized in the types.
//!
//! State `x = (x, y, dx, dy)ᵀ` (pixels, pixels per second), measurement `z = (x, y)ᵀ`:
//!
//! ```text
//! x_k = F x_{k−1} + w,   F = [1 0 dt 0; 0 1 0 dt; 0 0 1 0; 0 0 0 1],  w ~ N(0, Q)   (1)
//! z_k = H x_k + v,       H = [1 0 0 0; 0 1 0 0],                       v ~ N(0, R)   (2)
//! x⁻ = F x,  P⁻ = F P Fᵀ + Q                                          (predict, 3)
//! K = P⁻ Hᵀ (H P⁻ Hᵀ + R)⁻¹,  x = x⁻ + K (z − H x⁻)                   (update, 4)
//! P = (I − K H) P⁻ (I − K H)ᵀ + K R Kᵀ                                 (Joseph form, 8)
//! ```
//!
//! The Joseph form equals the paper's `P = (I − K H) P⁻` in exact arithmetic and keeps `P`
//! symmetric positive definite in floating point. A missed measurement (`None`) skips the
//! update: the state coasts on its velocity.

use nalgebra::{Matrix2, Matrix2x4, Matrix4, Matrix4x2, Vector2, Vector4};
use serde::{Deserialize, Serialize};

/// How the process noise `Q` is formed for a step of `dt` seconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ProcessNoise {
    /// The paper's form: a fixed diagonal `Q = diag(q_pos, q_pos, q_vel, q_vel)` per step
    /// (px², (px/s)²).
    Diagonal {
        /// Position variance added per step, px².
        q_pos: f32,
        /// Velocity variance added per step, (px/s)².
        q_vel: f32,
    },
    /// Piecewise-constant white acceleration of standard deviation `sigma` (px/s²):
    /// `Q = G Gᵀ σ²` with `G = (dt²/2, dt²/2, dt, dt)` per axis.
    WhiteAcceleration {
        /// Acceleration standard deviation, px/s².
        sigma: f32,
    },
}

impl ProcessNoise {
    /// `Q` for a step of `dt` seconds.
    pub fn q(&self, dt: f32) -> Matrix4<f32> {
        match *self {
            ProcessNoise::Diagonal { q_pos, q_vel } => {
                Matrix4::from_diagonal(&Vector4::new(q_pos, q_pos, q_vel, q_vel))
            }
            ProcessNoise::WhiteAcceleration { sigma } => {
                let s2 = sigma * sigma;
                let (a, b, c) = (dt.powi(4) / 4.0 * s2, dt.powi(3) / 2.0 * s2, dt * dt * s2);
                let mut q = Matrix4::zeros();
                for i in 0..2 {
                    q[(i, i)] = a;
                    q[(i, i + 2)] = b;
                    q[(i + 2, i)] = b;
                    q[(i + 2, i + 2)] = c;
                }
                q
            }
        }
    }
}

/// The transition matrix `F` for `dt` seconds.
pub fn transition(dt: f32) -> Matrix4<f32> {
    let mut f = Matrix4::identity();
    f[(0, 2)] = dt;
    f[(1, 3)] = dt;
    f
}

/// The measurement matrix `H`.
pub fn observation() -> Matrix2x4<f32> {
    Matrix2x4::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0)
}

/// A constant-velocity Kalman filter on image positions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CvKalman {
    /// State `(x, y, dx, dy)`.
    pub x: Vector4<f32>,
    /// State covariance.
    pub p: Matrix4<f32>,
    /// Process noise.
    pub noise: ProcessNoise,
    /// Measurement variance per axis, px².
    pub r: f32,
}

/// What an update saw: the innovation and its covariance (for the IMM's likelihoods).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Innovation {
    /// `z − H x⁻`.
    pub y: Vector2<f32>,
    /// `H P⁻ Hᵀ + R`.
    pub s: Matrix2<f32>,
}

impl CvKalman {
    /// A filter at `z` at rest, with position variance `r` and velocity variance `v0`.
    pub fn new(z: [f32; 2], noise: ProcessNoise, r: f32, v0: f32) -> Self {
        Self {
            x: Vector4::new(z[0], z[1], 0.0, 0.0),
            p: Matrix4::from_diagonal(&Vector4::new(r, r, v0, v0)),
            noise,
            r,
        }
    }

    /// Equation (3): advances by `dt` seconds.
    pub fn predict(&mut self, dt: f32) {
        let f = transition(dt);
        self.x = f * self.x;
        self.p = f * self.p * f.transpose() + self.noise.q(dt);
    }

    /// Equations (4) and (8) with measurement `z`; returns the innovation, or `None` when the
    /// innovation covariance is singular (the state is then left as predicted).
    pub fn update(&mut self, z: [f32; 2]) -> Option<Innovation> {
        let h = observation();
        let r = Matrix2::from_diagonal(&Vector2::new(self.r, self.r));
        let s = h * self.p * h.transpose() + r;
        let s_inv = s.try_inverse()?;
        let k: Matrix4x2<f32> = self.p * h.transpose() * s_inv;
        let y = Vector2::new(z[0], z[1]) - h * self.x;
        self.x += k * y;
        let i_kh = Matrix4::identity() - k * h;
        self.p = i_kh * self.p * i_kh.transpose() + k * r * k.transpose();
        Some(Innovation { y, s })
    }

    /// The position estimate, pixels.
    pub fn position(&self) -> [f32; 2] {
        [self.x[0], self.x[1]]
    }
}
