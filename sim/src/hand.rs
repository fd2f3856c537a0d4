//! Hand poses: finger flexion and spread, presets, and blending.
//!
//! Angles are radians. Flexion curls a finger toward the palm (positive), spread turns it
//! in the palm's plane away from the middle finger (positive toward the thumb side).
//! Fingers are indexed thumb, index, middle, ring, little; joints proximal to distal.

use serde::{Deserialize, Serialize};

/// Index of the index finger in [`HandPose::flex`].
pub const INDEX: usize = 1;

/// The named presets a script can ask for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HandShape {
    /// Fingers straight and apart.
    Open,
    /// Index finger out, the others curled, thumb over them.
    Point,
    /// All fingers curled.
    Fist,
}

/// Joint angles of one hand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandPose {
    /// Flexion per finger and joint (MCP, PIP, DIP; for the thumb CMC, MCP, IP), radians.
    pub flex: [[f32; 3]; 5],
    /// Spread per finger at its base joint, radians.
    pub spread: [f32; 5],
}

impl HandPose {
    /// The angles of a preset.
    pub fn from_shape(shape: HandShape) -> Self {
        match shape {
            HandShape::Open => Self {
                flex: [
                    [0.0, 0.1, 0.05],
                    [0.05, 0.05, 0.03],
                    [0.05, 0.05, 0.03],
                    [0.05, 0.05, 0.03],
                    [0.05, 0.05, 0.03],
                ],
                spread: [0.35, 0.14, 0.0, -0.12, -0.26],
            },
            HandShape::Point => Self {
                flex: [
                    [0.55, 0.5, 0.35],
                    [0.0, 0.05, 0.03],
                    [1.45, 1.6, 0.9],
                    [1.45, 1.6, 0.9],
                    [1.4, 1.55, 0.9],
                ],
                spread: [0.05, 0.0, 0.0, 0.0, 0.0],
            },
            HandShape::Fist => Self {
                flex: [
                    [0.6, 0.7, 0.5],
                    [1.45, 1.6, 1.0],
                    [1.5, 1.65, 1.0],
                    [1.5, 1.65, 1.0],
                    [1.45, 1.6, 1.0],
                ],
                spread: [0.05, 0.0, 0.0, 0.0, 0.0],
            },
        }
    }

    /// Linear blend: `self` at `t = 0`, `other` at `t = 1`.
    pub fn lerp(&self, other: &HandPose, t: f32) -> HandPose {
        let mut out = *self;
        for f in 0..5 {
            for j in 0..3 {
                out.flex[f][j] += (other.flex[f][j] - self.flex[f][j]) * t;
            }
            out.spread[f] += (other.spread[f] - self.spread[f]) * t;
        }
        out
    }
}
