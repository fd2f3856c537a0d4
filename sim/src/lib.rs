//! # vts-sim: the virtual time-of-flight camera
//!
//! Builds a scene (a [`room`], [people](actor) made of rigid mesh segments under a
//! [`skeleton`] with [two-bone IK](ik), [`props`] simulated with rapier3d),
//! animates it from [motion scripts](script), casts one ray per sensor sample with obvhs
//! ([raycast]), turns the hits into samples with a [sensor model](sensor) and reports each
//! [`vts_camera::DepthFrame`] with its [ground truth](truth).
//!
//! The world frame is the camera frame (x right, y down, z forward, metres; the floor is
//! the plane y = camera height). The simulator knows nothing of the tracker.
#![deny(missing_docs)]

pub mod actor;
pub mod body;
pub mod clothing;
pub mod furniture;
pub mod hand;
pub mod ik;
pub mod mesh;
pub mod objects;
pub mod pose;
pub mod props;
pub mod raycast;
pub mod room;
pub mod scene;
pub mod script;
pub mod sensor;
pub mod simulator;
pub mod skeleton;
pub mod truth;

pub use body::{BodyParams, Effector, Side};
pub use objects::{Label, Material};
pub use scene::{Scene, SceneSpec};
pub use simulator::{SimConfig, SimSource, Simulator};
pub use truth::{HandTruth, TouchPlane, Truth, CLEARANCE_MAX_M};

/// What can go wrong building or running a simulation.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A parameter is out of range.
    #[error("{key} = {value}; expected {expected}")]
    Invalid {
        /// The parameter, as the scenario file names it, dotted below its table
        /// (`room.desk.distance_m`, `people.skin_albedo`, `duration_s`).
        key: String,
        /// The value given.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// Buffers that do not fit each other (a caller's bug, not a user's input).
    #[error("{0}")]
    Mismatch(String),
    /// The camera contract rejected something (a profile, a frame).
    #[error(transparent)]
    Camera(#[from] vts_camera::CameraError),
}

impl SimError {
    /// A parameter `key` whose value `value` is not what was `expected`.
    pub fn invalid(
        key: impl Into<String>,
        value: impl std::fmt::Display,
        expected: impl Into<String>,
    ) -> Self {
        Self::Invalid {
            key: key.into(),
            value: value.to_string(),
            expected: expected.into(),
        }
    }

    /// The key an invalid parameter has in its table (the last part of the dotted key).
    pub fn leaf_key(&self) -> Option<&str> {
        match self {
            Self::Invalid { key, .. } => key.rsplit('.').next(),
            _ => None,
        }
    }
}
