//! An instance as one frame sees it: its transforms, world and image bounds, distance.

use super::*;

#[derive(Debug, Clone, Copy)]
pub(super) struct Prepared {
    pub(super) to_local: Affine3A,
    pub(super) rot_to_world: Mat3A,
    /// World bounds.
    pub(super) lo: Vec3A,
    pub(super) hi: Vec3A,
    /// Bounds of `x/z`, `y/z` over the corners of the oriented box; `None` when the box
    /// reaches behind the camera plane (it may then project anywhere).
    pub(super) image: Option<[f32; 4]>,
    /// Distance from the camera centre to the world box (0 when inside).
    pub(super) near: f32,
    /// For convex meshes: the triangle the ray toward the mesh's centre enters by, where the
    /// walk starts for rays that have no nearer hint (`u32::MAX`: none).
    pub(super) seed: u32,
    pub(super) mesh: u32,
    pub(super) object: u16,
}

impl Prepared {
    pub(super) fn new(inst: &Instance, mesh: &BlasMesh) -> Self {
        let (mut lo, mut hi) = (Vec3A::splat(f32::MAX), Vec3A::splat(f32::MIN));
        let (mut nx0, mut nx1, mut ny0, mut ny1) = (f32::MAX, f32::MIN, f32::MAX, f32::MIN);
        let mut in_front = true;
        for k in 0..8 {
            let c = Vec3A::new(
                if k & 1 == 0 { mesh.lo.x } else { mesh.hi.x },
                if k & 2 == 0 { mesh.lo.y } else { mesh.hi.y },
                if k & 4 == 0 { mesh.lo.z } else { mesh.hi.z },
            );
            let w = inst.to_world.transform_point3a(c);
            lo = lo.min(w);
            hi = hi.max(w);
            if w.z > 1e-4 {
                nx0 = nx0.min(w.x / w.z);
                nx1 = nx1.max(w.x / w.z);
                ny0 = ny0.min(w.y / w.z);
                ny1 = ny1.max(w.y / w.z);
            } else {
                in_front = false;
            }
        }
        // A little slack so rays grazing a face that lies on the box still enter it.
        let pad = 1e-5 + 1e-6 * hi.abs().max(lo.abs()).max_element();
        lo -= Vec3A::splat(pad);
        hi += Vec3A::splat(pad);
        let closest = Vec3A::ZERO.clamp(lo, hi);
        let slack = 1e-3 * (nx1 - nx0 + ny1 - ny0).max(1e-3);
        Self {
            to_local: inst.to_world.inverse(),
            rot_to_world: inst.to_world.matrix3,
            lo,
            hi,
            image: in_front.then_some([nx0 - slack, nx1 + slack, ny0 - slack, ny1 + slack]),
            near: closest.length(),
            seed: u32::MAX,
            mesh: inst.mesh,
            object: inst.object,
        }
        .seeded(mesh)
    }

    pub(super) fn seeded(mut self, mesh: &BlasMesh) -> Self {
        if mesh.convex {
            let o = self.to_local.translation;
            let d = ((mesh.lo + mesh.hi) * 0.5 - o).normalize_or_zero();
            if d != Vec3A::ZERO {
                let ray = Ray::new(o, d, 0.0, f32::INFINITY);
                if let Some((_, prim)) = mesh.closest(ray) {
                    self.seed = prim;
                }
            }
        }
        self
    }
}
