//! What a person wears: shirt, sleeves, trousers and hair, each with its reflectance at the
//! sensor's wavelength (about 850 nm).
//!
//! The defaults are the bodies of before this table existed: a shirt and trousers of
//! [`Material::Cloth`], bare arms, no hair. Real people are darker and more varied in the
//! near infrared than in the visible: black cotton reflects about 0.05–0.1 at 850 nm, most
//! dyed fabrics 0.3–0.7, dark hair 0.05–0.15 (the values in the sensor's presets and these
//! defaults are typical, assumed, not measured here). A dark shirt or dark hair returns too
//! little light at a distance and drops out, as the real frames show.

use glam::{Affine3A, Vec3};
use serde::{Deserialize, Serialize};

use crate::mesh::Mesh;
use crate::objects::Material;
use crate::SimError;

/// How far the sleeves reach.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sleeves {
    /// Bare arms.
    #[default]
    None,
    /// The upper arm covered, the forearm bare.
    Short,
    /// The whole arm covered to the wrist.
    Long,
}

/// A person's clothes and hair (`[people.clothing]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Clothing {
    /// Reflectance of the shirt (torso, and the sleeves), 0–1.
    pub shirt_albedo: f32,
    /// How far the sleeves reach.
    pub sleeves: Sleeves,
    /// Reflectance of the trousers (pelvis, legs and feet), 0–1.
    pub trousers_albedo: f32,
    /// Reflectance of the hair, 0–1; none when absent (a bald head, or the bodies of
    /// before).
    pub hair_albedo: Option<f32>,
}

impl Default for Clothing {
    fn default() -> Self {
        Self {
            shirt_albedo: Material::Cloth.albedo(),
            sleeves: Sleeves::None,
            trousers_albedo: Material::Cloth.albedo(),
            hair_albedo: None,
        }
    }
}

/// The name of the hair's segment (on the head's joint).
pub const HAIR_SEGMENT: &str = "hair";

impl Clothing {
    /// Checks every reflectance is within 0–1.
    pub fn validate(&self) -> Result<(), SimError> {
        let albedos = [
            ("shirt_albedo", Some(self.shirt_albedo)),
            ("trousers_albedo", Some(self.trousers_albedo)),
            ("hair_albedo", self.hair_albedo),
        ];
        for (key, value) in albedos {
            if let Some(a) = value {
                if !(0.0..=1.0).contains(&a) {
                    return Err(SimError::invalid(
                        format!("people.clothing.{key}"),
                        a,
                        "a reflectance from 0 to 1",
                    ));
                }
            }
        }
        Ok(())
    }

    /// The material and reflectance of the body segment named `segment` (the names of
    /// [`crate::body::BodyModel`]: `"torso"`, `"r_forearm"`, `"l_finger1_2"` …) for a
    /// person of skin reflectance `skin`.
    pub fn dress(&self, segment: &str, skin: f32) -> (Material, f32) {
        let shirt = (Material::Cloth, self.shirt_albedo);
        let part = segment.split_once('_').map_or(segment, |(_, rest)| rest);
        match part {
            _ if segment == HAIR_SEGMENT => (
                Material::Hair,
                self.hair_albedo.unwrap_or(Material::Hair.albedo()),
            ),
            "torso" => shirt,
            "upper_arm" if self.sleeves != Sleeves::None => shirt,
            "forearm" if self.sleeves == Sleeves::Long => shirt,
            "upper_arm" | "forearm" | "palm" | "head" | "neck" => (Material::Skin, skin),
            _ if part.starts_with("finger") => (Material::Skin, skin),
            _ => (Material::Cloth, self.trousers_albedo),
        }
    }
}

/// Hair as a shell over the top and the back of a head: the head's own shape (a mesh in the
/// head joint's frame, the face toward +z) grown by `thickness_m`, without the face and
/// the sides below the temples. Open, so only its outside is ever seen.
pub fn hair_shell(head: &Mesh, thickness_m: f32) -> Mesh {
    let Some((lo, hi)) = head.bounds() else {
        return Mesh::default();
    };
    let centre = (lo + hi) / 2.0;
    let half = (hi - lo) / 2.0;
    let grow = Vec3::ONE + Vec3::splat(thickness_m) / half.max(Vec3::splat(1e-3));
    let grown = head.transformed(
        Affine3A::from_translation(centre)
            * Affine3A::from_scale(grow)
            * Affine3A::from_translation(-centre),
    );
    // Covered: above the temples (the upper third), or behind the ears (the back half).
    let covered = |p: Vec3| {
        let q = (p - centre) / half;
        q.y > 0.35 || q.z < -0.1
    };
    let mut out = Mesh {
        positions: grown.positions.clone(),
        triangles: Vec::new(),
    };
    out.triangles = grown
        .triangles
        .iter()
        .copied()
        .filter(|t| t.iter().all(|&i| covered(grown.positions[i as usize])))
        .collect();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_dress_a_person_as_before() {
        let c = Clothing::default();
        let cloth = (Material::Cloth, Material::Cloth.albedo());
        for (name, want) in [
            ("torso", cloth),
            ("pelvis", cloth),
            ("l_thigh", cloth),
            ("r_foot", cloth),
            ("r_upper_arm", (Material::Skin, 0.5)),
            ("l_forearm", (Material::Skin, 0.5)),
            ("head", (Material::Skin, 0.5)),
            ("neck", (Material::Skin, 0.5)),
            ("r_palm", (Material::Skin, 0.5)),
            ("l_finger1_2", (Material::Skin, 0.5)),
        ] {
            assert_eq!(c.dress(name, 0.5), want, "{name}");
        }
    }

    #[test]
    fn sleeves_cover_what_they_say_and_hair_is_its_own() {
        let c = Clothing {
            shirt_albedo: 0.08,
            sleeves: Sleeves::Short,
            trousers_albedo: 0.2,
            hair_albedo: Some(0.1),
        };
        assert_eq!(c.dress("r_upper_arm", 0.5), (Material::Cloth, 0.08));
        assert_eq!(c.dress("r_forearm", 0.5), (Material::Skin, 0.5));
        assert_eq!(c.dress("l_shank", 0.5), (Material::Cloth, 0.2));
        assert_eq!(c.dress(HAIR_SEGMENT, 0.5), (Material::Hair, 0.1));
        let long = Clothing {
            sleeves: Sleeves::Long,
            ..c
        };
        assert_eq!(long.dress("l_forearm", 0.5), (Material::Cloth, 0.08));
        assert_eq!(long.dress("l_palm", 0.5), (Material::Skin, 0.5));
    }

    #[test]
    fn a_bad_reflectance_names_its_key() {
        let c = Clothing {
            hair_albedo: Some(1.5),
            ..Clothing::default()
        };
        let e = c.validate().expect_err("out of range").to_string();
        assert!(
            e.contains("people.clothing.hair_albedo") && e.contains("1.5"),
            "{e}"
        );
    }

    #[test]
    fn hair_covers_the_top_and_back_of_the_head_but_not_the_face() {
        let head = Mesh::superellipsoid(Vec3::new(0.08, 0.11, 0.1), 0.9, 0.9, 40, 24);
        let hair = hair_shell(&head, 0.01);
        assert!(hair.triangle_count() > head.triangle_count() / 3);
        let centres: Vec<Vec3> = (0..hair.triangle_count())
            .map(|i| hair.triangle(i).iter().sum::<Vec3>() / 3.0)
            .collect();
        // Nothing on the face (front, below the temples); something on the crown and back.
        assert!(!centres.iter().any(|c| c.z > 0.05 && c.y < 0.03));
        assert!(centres.iter().any(|c| c.y > 0.11));
        assert!(centres.iter().any(|c| c.z < -0.1));
    }
}
