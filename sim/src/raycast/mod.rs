//! Primary-ray casting: one obvhs CWBVH per rigid mesh, instanced, under a screen-space top
//! level rebuilt each frame.
//!
//! The bottom level (one [`BlasMesh`] per segment shape) is built once, in the segment's own
//! frame, and never rebuilt. Each frame [`Caster::prepare`] takes the instances' rigid
//! transforms, computes their world bounds and bins them into 8×8-pixel tiles by the
//! projection of those bounds (a box seen from the camera covers the range of `x/z` and
//! `y/z` of its corners, a linear-fractional function whose extremes lie at vertices), in
//! order of distance from the camera. A ray then visits only its tile's instances, nearest
//! first, stops once the next instance is farther than its best hit, and tests each
//! instance with the ray moved into the instance's frame (rigid, so distances are
//! unchanged). Rays start at the optical centre; `distance` is the radial distance.
//!
//! Two shortcuts, both exact: the static instances' (the room's) closest hit per ray is
//! found once in [`Caster::set_static`] and is the distance each frame's ray has to beat;
//! and on closed convex meshes (every body segment) a ray walks across triangle edges from
//! where its neighbouring ray ended (see `BlasMesh::walk`), falling back to the obvhs
//! traversal only when the walk cannot decide.
//!
//! [`Caster::cast_ray`] casts one arbitrary ray through every instance (for ground-truth
//! queries), and serves as the simple reference the tiled path is tested against.

use glam::{Affine3A, Mat3A, Vec3, Vec3A};
use obvhs::{
    cwbvh::{builder::build_cwbvh_from_tris, CwBvh},
    ray::{Ray, RayHit},
    triangle::Triangle,
    BvhBuildParams,
};
use rayon::prelude::*;
use vts_camera::Intrinsics;

use crate::mesh::Mesh;

/// Side of a binning tile, pixels.
pub const TILE: u32 = 8;

/// Slots of the per-tile-row hit hints, indexed by object id modulo this. A slot holds the
/// object's high bits (above bit 20) and the triangle (low 20 bits) it was last hit on.
const HINTS: usize = 256;

/// Meshes with at most this many triangles are tested triangle by triangle: for a wall or
/// a box, a BVH traversal costs more than the few triangle tests it would save.
pub const DIRECT_TRIANGLES: usize = 16;

mod blas;
mod caster;
mod grid;
mod prepared;
mod tiles;
mod triangle;
mod walk;

use self::{caster::*, prepared::*, triangle::*, walk::*};
pub use blas::BlasMesh;
pub use caster::Caster;
pub use grid::RayGrid;
pub use tiles::{TileCache, TileRow, TileRows};

/// A placed copy of a mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Instance {
    /// Index into the caster's meshes.
    pub mesh: u32,
    /// Rigid transform from the mesh's frame to the camera frame (no scale).
    pub to_world: Affine3A,
    /// The object id reported in hits.
    pub object: u16,
}

/// The closest surface along a ray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Distance from the ray origin along the unit direction, metres.
    pub distance: f32,
    /// Object id of the instance hit.
    pub object: u16,
    /// Unit geometric normal in the camera frame, turned to face the ray.
    pub normal: Vec3,
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn vector_safe_inverse_equals_obvhs(x in -2.0f32..2.0, y in prop_oneof![Just(0.0f32), Just(-0.0), Just(1e-9), -2.0f32..2.0], z in -1e-6f32..1e-6) {
            let v = safe_inv(Vec3A::new(x, y, z));
            for (a, b) in [(v.x, x), (v.y, y), (v.z, z)] {
                prop_assert_eq!(a, obvhs::ray::safe_inverse(b));
            }
        }

        /// A ray through a point of the edge two triangles share hits at least one of them,
        /// from anywhere; counted against obvhs's Möller–Trumbore, which lets some through.
        #[test]
        fn shared_edges_are_watertight(
            b in prop::array::uniform3(-1.0f32..1.0),
            c in prop::array::uniform3(-1.0f32..1.0),
            p in prop::array::uniform3(-1.0f32..1.0),
            q in prop::array::uniform3(-1.0f32..1.0),
            origin in prop::array::uniform3(-3.0f32..3.0),
            s in 0.0f32..1.0,
        ) {
            let (b, c, p, q) = (Vec3A::from(b), Vec3A::from(c), Vec3A::from(p), Vec3A::from(q));
            let o = Vec3A::from(origin) + Vec3A::new(0.0, 0.0, -4.0);
            let target = b.lerp(c, s);
            let dir = (target - o).normalize_or_zero();
            prop_assume!(dir != Vec3A::ZERO && (c - b).length() > 1e-3);
            let ray = Ray { origin: o, direction: dir, inv_direction: safe_inv(dir), tmin: 0.0, tmax: f32::INFINITY };
            // The two triangles (b, c, p) and (c, b, q): one edge, opposite directions.
            let t1 = Triangle { v0: b, v1: c, v2: p };
            let t2 = Triangle { v0: c, v1: b, v2: q };
            let n1 = (c - b).cross(p - b);
            let n2 = (b - c).cross(q - c);
            // Only when the ray meets the pair from one side (a fold seen edge-on has gaps).
            prop_assume!(n1.length() > 1e-4 && n2.length() > 1e-4 && n1.dot(dir).signum() == n2.dot(dir).signum());
            let hit = intersect_watertight(&t1, &ray).min(intersect_watertight(&t2, &ray));
            prop_assert!(hit.is_finite(), "ray through the shared edge missed both");
            prop_assert!((hit - (target - o).length()).abs() < 1e-4 * (1.0 + hit));
        }

        /// Away from edges it finds what obvhs's Möller–Trumbore finds.
        #[test]
        fn watertight_equals_moller_trumbore_inside(
            v in prop::array::uniform3(prop::array::uniform3(-1.0f32..1.0)),
            bary in (0.02f32..0.96, 0.02f32..0.96),
            origin in prop::array::uniform3(-3.0f32..3.0),
        ) {
            let [a, b, c] = v.map(Vec3A::from);
            prop_assume!((b - a).cross(c - a).length() > 1e-2 && bary.0 + bary.1 < 0.98);
            let target = a + (b - a) * bary.0 + (c - a) * bary.1;
            let o = Vec3A::from(origin) + Vec3A::new(0.0, 0.0, -4.0);
            let dir = (target - o).normalize();
            let ray = Ray { origin: o, direction: dir, inv_direction: safe_inv(dir), tmin: 0.0, tmax: f32::INFINITY };
            let tri = Triangle { v0: a, v1: b, v2: c };
            prop_assume!((b - a).cross(c - a).normalize().dot(dir).abs() > 0.05);
            let ours = intersect_watertight(&tri, &ray);
            let theirs = tri.intersect(&ray);
            prop_assert!((ours - theirs).abs() < 1e-4 * (1.0 + theirs), "{ours} vs {theirs}");
            let short = Ray { tmax: theirs * 0.99, ..ray };
            prop_assert_eq!(intersect_watertight(&tri, &short), f32::INFINITY);
        }
    }
}
