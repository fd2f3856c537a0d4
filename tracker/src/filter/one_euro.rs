//! The One Euro filter (Casiez, Roussel & Vogel, CHI 2012), per image axis.
//!
//! A low-pass filter whose cut-off rises with speed: `f_c = min_cutoff + beta·|ẋ|`, with the
//! speed itself low-passed at `d_cutoff`; smoothing factor `α = 1 / (1 + 1/(2π f_c dt))`.
//! Still hands are smoothed hard, fast ones follow with little lag.

use serde::{Deserialize, Serialize};

/// One Euro parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OneEuroConfig {
    /// Cut-off at rest, Hz.
    pub min_cutoff_hz: f32,
    /// Cut-off increase per unit speed, Hz per (px/s).
    pub beta: f32,
    /// Cut-off of the speed estimate, Hz.
    pub d_cutoff_hz: f32,
}

impl Default for OneEuroConfig {
    fn default() -> Self {
        Self {
            min_cutoff_hz: 1.5,
            beta: 0.01,
            d_cutoff_hz: 1.0,
        }
    }
}

fn alpha(cutoff_hz: f32, dt: f32) -> f32 {
    let tau = 1.0 / (2.0 * std::f32::consts::PI * cutoff_hz);
    1.0 / (1.0 + tau / dt)
}

/// The filter's state for two axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OneEuro {
    cfg: OneEuroConfig,
    x: [f32; 2],
    dx: [f32; 2],
}

impl OneEuro {
    /// A filter starting at `z`.
    pub fn new(cfg: OneEuroConfig, z: [f32; 2]) -> Self {
        Self {
            cfg,
            x: z,
            dx: [0.0; 2],
        }
    }

    /// Filters measurement `z` taken `dt` seconds after the last one.
    pub fn update(&mut self, z: [f32; 2], dt: f32) {
        let dt = dt.max(1e-4);
        for a in 0..2 {
            let raw_dx = (z[a] - self.x[a]) / dt;
            let ad = alpha(self.cfg.d_cutoff_hz, dt);
            self.dx[a] += ad * (raw_dx - self.dx[a]);
            let cutoff = self.cfg.min_cutoff_hz + self.cfg.beta * self.dx[a].abs();
            let ax = alpha(cutoff, dt);
            self.x[a] += ax * (z[a] - self.x[a]);
        }
    }

    /// The filtered position, pixels.
    pub fn position(&self) -> [f32; 2] {
        self.x
    }

    /// The filtered speed, pixels per second.
    pub fn velocity(&self) -> [f32; 2] {
        self.dx
    }
}
