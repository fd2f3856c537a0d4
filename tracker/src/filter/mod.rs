//! Filters of a hand's image position, one per track, chosen by [`FilterConfig`].
//!
//! Every filter runs the same cycle each frame: [`PointFilter::predict`] by the frame
//! interval (used by the association to match measurements), then
//! [`PointFilter::update`] with the frame's measurement, or `None` when the hand was not
//! seen. Positions are pixels, speeds pixels per second.

pub mod depth;
pub mod imm;
pub mod kalman;
pub mod one_euro;

use serde::{Deserialize, Serialize};

pub use depth::{DepthFilter, DepthFilterConfig};
pub use imm::{Imm, ImmConfig};
pub use kalman::{CvKalman, ProcessNoise};
pub use one_euro::{OneEuro, OneEuroConfig};

/// The paper's Kalman filter's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KalmanConfig {
    /// Process noise `Q`.
    pub process: ProcessNoise,
    /// Measurement variance `R` per axis, px².
    pub measurement_var: f32,
    /// Standard deviation of a new track's speed per axis, px/s (its initial velocity
    /// variance is the square): how fast a hand may already be moving when first seen.
    pub initial_speed_sd_px_s: f32,
}

impl Default for KalmanConfig {
    fn default() -> Self {
        Self {
            process: ProcessNoise::Diagonal {
                q_pos: 0.5,
                q_vel: 400.0,
            },
            measurement_var: 4.0,
            initial_speed_sd_px_s: 100.0,
        }
    }
}

/// Which filter a track uses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum FilterConfig {
    /// No filtering: the measurement itself.
    None,
    /// The paper's constant-velocity Kalman filter.
    Kalman(KalmanConfig),
    /// The One Euro filter.
    OneEuro(OneEuroConfig),
    /// The calm / agile IMM (the default).
    Imm(ImmConfig),
}

impl Default for FilterConfig {
    fn default() -> Self {
        FilterConfig::Imm(ImmConfig::default())
    }
}

/// One track's filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PointFilter {
    /// Pass-through: last measurement, speed from the last two.
    None {
        /// Position.
        x: [f32; 2],
        /// Speed.
        v: [f32; 2],
        /// Time since the last measurement, s.
        since: f32,
    },
    /// Kalman.
    Kalman(CvKalman),
    /// One Euro, with the time since its last measurement.
    OneEuro(OneEuro, f32),
    /// IMM.
    Imm(Imm),
}

impl PointFilter {
    /// A filter starting at measurement `z`.
    pub fn new(cfg: &FilterConfig, z: [f32; 2]) -> Self {
        match *cfg {
            FilterConfig::None => PointFilter::None {
                x: z,
                v: [0.0; 2],
                since: 0.0,
            },
            FilterConfig::Kalman(k) => PointFilter::Kalman(CvKalman::new(
                z,
                k.process,
                k.measurement_var,
                k.initial_speed_sd_px_s * k.initial_speed_sd_px_s,
            )),
            FilterConfig::OneEuro(c) => PointFilter::OneEuro(OneEuro::new(c, z), 0.0),
            FilterConfig::Imm(c) => PointFilter::Imm(Imm::new(c, z)),
        }
    }

    /// Advances by `dt` seconds and returns the predicted position.
    pub fn predict(&mut self, dt: f32) -> [f32; 2] {
        match self {
            PointFilter::None { x, v, since } => {
                *since += dt;
                [x[0] + v[0] * *since, x[1] + v[1] * *since]
            }
            PointFilter::Kalman(k) => {
                k.predict(dt);
                k.position()
            }
            PointFilter::OneEuro(f, since) => {
                *since += dt;
                let (x, v) = (f.position(), f.velocity());
                [x[0] + v[0] * *since, x[1] + v[1] * *since]
            }
            PointFilter::Imm(f) => {
                f.predict(dt);
                let s = f.state();
                [s[0], s[1]]
            }
        }
    }

    /// Takes the frame's measurement (`None`: not seen).
    pub fn update(&mut self, z: Option<[f32; 2]>) {
        let Some(z) = z else { return };
        match self {
            PointFilter::None { x, v, since } => {
                if *since > 0.0 {
                    *v = [(z[0] - x[0]) / *since, (z[1] - x[1]) / *since];
                }
                *x = z;
                *since = 0.0;
            }
            PointFilter::Kalman(k) => {
                k.update(z);
            }
            PointFilter::OneEuro(f, since) => {
                f.update(z, *since);
                *since = 0.0;
            }
            PointFilter::Imm(f) => f.update(z),
        }
    }

    /// The current estimate, pixels.
    pub fn position(&self) -> [f32; 2] {
        match self {
            PointFilter::None { x, .. } => *x,
            PointFilter::Kalman(k) => k.position(),
            PointFilter::OneEuro(f, _) => f.position(),
            PointFilter::Imm(f) => {
                let s = f.state();
                [s[0], s[1]]
            }
        }
    }
}
