//! What the walk across a convex mesh's triangle edges reads of each triangle, and what
//! a walk finds.

use super::*;

/// A triangle as the walk needs it: its plane `n·p = w` (unit `n`, right-hand rule: outward
/// for the generators' meshes; also the normal hits report) and the three in-plane
/// edge lines `e_k·p = w_k` (`e_k` inward, unit), edge k running from vertex k to k + 1.
/// One cache line, so a walk step loads one line of planes.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
pub(super) struct WalkTri {
    /// The three edge lines in lanes 0–2 and the plane in lane 3 (x, y, z of the unit
    /// normals, and the offsets).
    pub(super) ex: glam::Vec4,
    pub(super) ey: glam::Vec4,
    pub(super) ez: glam::Vec4,
    pub(super) ew: glam::Vec4,
}

/// The rest of what the walk reads of a triangle, kept apart from its planes so those fill
/// one cache line.
#[derive(Debug, Clone, Copy)]
pub(super) struct WalkLinks {
    /// Distance from an edge under which the walk does not trust the side test, m.
    pub(super) grazing: f32,
    /// The triangles across edges 0, 1, 2 (`u32::MAX`: none).
    pub(super) next: [u32; 3],
}

impl WalkLinks {
    pub(super) fn grazing(t: &Triangle) -> f32 {
        let size = (t.v1 - t.v0).length().max((t.v2 - t.v0).length());
        1e-6 + 1e-5 * size
    }
}

impl WalkTri {
    pub(super) fn new(t: &Triangle) -> Self {
        let n = t.compute_normal();
        let v = [t.v0, t.v1, t.v2];
        let edges: [glam::Vec4; 3] = std::array::from_fn(|k| {
            let e = n.cross(v[(k + 1) % 3] - v[k]).normalize_or_zero();
            e.extend(e.dot(v[k]))
        });
        let plane = n.extend(n.dot(t.v0));
        let lane = |f: fn(&glam::Vec4) -> f32| {
            glam::Vec4::new(f(&edges[0]), f(&edges[1]), f(&edges[2]), f(&plane))
        };
        Self {
            ex: lane(|e| e.x),
            ey: lane(|e| e.y),
            ez: lane(|e| e.z),
            ew: lane(|e| e.w),
        }
    }
}

/// Longest walk before falling back to the BVH. Neighbouring rays need 0–2 steps; a walk
/// that starts from a far hint still costs less than a traversal up to a few dozen steps.
pub(super) const WALK_STEPS: usize = 48;

/// What a walk over a convex mesh found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Walk {
    /// The entry point (t, triangle).
    Hit(f32, u32),
    /// The ray misses the mesh (or hits it no nearer than `tmax`); the last front-facing
    /// triangle visited, where the next nearby ray's walk should start.
    Miss(u32),
    /// Undecided: traverse the BVH. The last front-facing triangle visited, nearer the
    /// ray than the start.
    GiveUp(u32),
}
