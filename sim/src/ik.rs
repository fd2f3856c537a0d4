//! Analytic two-bone inverse kinematics (shoulder–elbow–wrist).

use glam::Vec3;

/// The joint positions a two-bone reach found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoBone {
    /// The middle joint (elbow).
    pub elbow: Vec3,
    /// The end joint (wrist): the target when reached.
    pub wrist: Vec3,
    /// False when the target was farther than `a + b` or nearer than `|a − b|`.
    pub reached: bool,
}

/// Places a chain of bone lengths `a`, `b` from `root` toward `target`, the middle joint
/// bending toward `pole` (a direction). Out-of-reach targets are clamped along the line.
pub fn two_bone(root: Vec3, target: Vec3, a: f32, b: f32, pole: Vec3) -> TwoBone {
    let to = target - root;
    let dist = to.length();
    let u = to.normalize_or(Vec3::NEG_Y);
    let lo = (a - b).abs() + 1e-5;
    let hi = a + b - 1e-5;
    let reached = dist >= lo && dist <= hi;
    let d = dist.clamp(lo, hi);
    let cos_a = ((a * a + d * d - b * b) / (2.0 * a * d)).clamp(-1.0, 1.0);
    let sin_a = (1.0 - cos_a * cos_a).sqrt();
    let mut v = pole - u * pole.dot(u);
    if v.length_squared() < 1e-10 {
        v = u.any_orthonormal_vector();
    }
    let v = v.normalize();
    let elbow = root + a * (cos_a * u + sin_a * v);
    let wrist = root + d * u;
    TwoBone {
        elbow,
        wrist,
        reached,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn bones_keep_their_lengths_and_reach(tx in -0.6f32..0.6, ty in -0.6f32..0.6, tz in -0.6f32..0.6) {
            let root = Vec3::new(0.1, 0.2, 0.3);
            let target = root + Vec3::new(tx, ty, tz);
            let s = two_bone(root, target, 0.32, 0.26, Vec3::NEG_Y);
            prop_assert!(((s.elbow - root).length() - 0.32).abs() < 1e-4);
            prop_assert!(((s.wrist - s.elbow).length() - 0.26).abs() < 1e-4);
            let dist = (target - root).length();
            if dist > 0.061 && dist < 0.579 {
                prop_assert!(s.reached);
                prop_assert!((s.wrist - target).length() < 1e-4);
            }
        }
    }
}
