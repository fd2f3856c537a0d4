//! What each object in the scene is: its ground-truth label and its material.

use serde::{Deserialize, Serialize};

/// Per-pixel ground-truth class. The numeric value is what the label PNGs store.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u8)]
pub enum Label {
    /// Nothing hit, or the room (walls, floor, desk, clutter).
    Background = 0,
    /// Any person's body; also the hands of people other than the first (the user).
    Body = 1,
    /// The user's own left hand (palm and fingers).
    LeftHand = 2,
    /// The user's own right hand.
    RightHand = 3,
    /// A moving prop (a thrown ball, say).
    Prop = 4,
}

/// Surface material; the sensor physics reads its albedo at the sensor's wavelength.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Material {
    /// Skin.
    Skin,
    /// Clothing.
    Cloth,
    /// Painted wall.
    Wall,
    /// Floor.
    Floor,
    /// Wooden furniture.
    Wood,
    /// Plastic or cardboard objects.
    Plastic,
    /// Hair (dark by default).
    Hair,
}

impl Material {
    /// Diffuse reflectance in the near infrared (about 850 nm), 0–1. Typical values, assumed:
    /// skin 0.55 (light skin reflects 0.5–0.65 at 850 nm), white paint 0.8, dark hair 0.1.
    pub fn albedo(self) -> f32 {
        match self {
            Material::Skin => 0.55,
            Material::Cloth => 0.45,
            Material::Wall => 0.8,
            Material::Floor => 0.3,
            Material::Wood => 0.4,
            Material::Plastic => 0.6,
            Material::Hair => 0.1,
        }
    }
}

/// One object of the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectInfo {
    /// Name (`"user/r_finger1_2"`, `"back_wall"`).
    pub name: String,
    /// Ground-truth class.
    pub label: Label,
    /// Surface material.
    pub material: Material,
    /// Diffuse reflectance at the sensor's wavelength, 0–1 (the material's, unless the
    /// scenario overrides it).
    pub albedo: f32,
    /// The person (their index in the scenario) and the part of them this is; `None` for
    /// the room and props.
    pub person: Option<(usize, crate::body::Part)>,
}
