//! A joint hierarchy and forward kinematics.
//!
//! Each joint sits at `offset` in its parent's frame, turned by a fixed `rest` rotation and
//! then by the pose's local rotation: `world[j] = world[parent] · T(offset) · R(rest) · R(local[j])`.
//! Joints are stored parents-first, so one pass in index order computes every world frame.

use glam::{Affine3A, Quat, Vec3};

/// One joint of a [`Skeleton`].
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Human-readable name (`"l_elbow"`).
    pub name: String,
    /// Parent joint index (always smaller than this joint's), or `None` for the root.
    pub parent: Option<usize>,
    /// Position in the parent's frame, metres.
    pub offset: Vec3,
    /// Fixed rotation applied before the pose's rotation.
    pub rest: Quat,
}

/// A tree of joints, parents before children.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Skeleton {
    /// The joints.
    pub joints: Vec<Joint>,
}

impl Skeleton {
    /// Adds a joint and returns its index.
    pub fn add(&mut self, name: &str, parent: Option<usize>, offset: Vec3, rest: Quat) -> usize {
        debug_assert!(parent.is_none_or(|p| p < self.joints.len()));
        self.joints.push(Joint {
            name: name.to_string(),
            parent,
            offset,
            rest,
        });
        self.joints.len() - 1
    }

    /// Number of joints.
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// True when there is no joint.
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// Forward kinematics: world frames of all joints for the local rotations `local`, the
    /// root placed at `root`. `local` and `world` must both have one entry per joint.
    pub fn forward(&self, root: Affine3A, local: &[Quat], world: &mut [Affine3A]) {
        debug_assert_eq!(local.len(), self.joints.len());
        debug_assert_eq!(world.len(), self.joints.len());
        for (j, joint) in self.joints.iter().enumerate() {
            let parent = joint.parent.map_or(root, |p| world[p]);
            world[j] =
                parent * Affine3A::from_rotation_translation(joint.rest * local[j], joint.offset);
        }
    }

    /// The world rotation a joint would have with local rotation `local`, given its parent's
    /// world rotation: the inverse of what [`Skeleton::local_for_world`] computes.
    pub fn world_rotation(&self, j: usize, parent_world: Quat, local: Quat) -> Quat {
        parent_world * self.joints[j].rest * local
    }

    /// The local rotation that gives joint `j` the world rotation `world`, given its
    /// parent's world rotation (used by inverse kinematics).
    pub fn local_for_world(&self, j: usize, parent_world: Quat, world: Quat) -> Quat {
        (parent_world * self.joints[j].rest).inverse() * world
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forward_kinematics_chains_offsets_and_rotations() {
        let mut s = Skeleton::default();
        let a = s.add("a", None, Vec3::ZERO, Quat::IDENTITY);
        let b = s.add("b", Some(a), Vec3::new(0.0, -1.0, 0.0), Quat::IDENTITY);
        let c = s.add("c", Some(b), Vec3::new(0.0, -1.0, 0.0), Quat::IDENTITY);
        // Bend a by 90 degrees about z: the chain now points along +x.
        let local = [
            Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
            Quat::IDENTITY,
            Quat::IDENTITY,
        ];
        let mut world = [Affine3A::IDENTITY; 3];
        s.forward(
            Affine3A::from_translation(Vec3::new(0.0, 5.0, 0.0)),
            &local,
            &mut world,
        );
        assert!((world[c].translation - glam::Vec3A::new(2.0, 5.0, 0.0)).length() < 1e-6);
        let q = s.local_for_world(b, Quat::from_rotation_z(1.0), Quat::from_rotation_x(0.5));
        let back = s.world_rotation(b, Quat::from_rotation_z(1.0), q);
        assert!(back.angle_between(Quat::from_rotation_x(0.5)) < 1e-3);
    }
}
