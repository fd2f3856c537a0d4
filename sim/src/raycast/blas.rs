//! The bottom level: a rigid mesh with its CWBVH, built once in the mesh's own frame,
//! with what the walk over a convex mesh needs of each triangle.

use super::*;

/// A mesh with its BVH, in its own frame (built once).
#[derive(Debug, Clone)]
pub struct BlasMesh {
    /// `None` for meshes of at most [`DIRECT_TRIANGLES`] triangles.
    pub(super) bvh: Option<CwBvh>,
    /// Triangles in BVH primitive order.
    pub(super) tris: Vec<Triangle>,
    /// Per triangle (BVH order): plane and edge planes for the walk over convex meshes; the
    /// plane gives every hit its normal.
    pub(super) walk_tris: Vec<WalkTri>,
    /// Per triangle (BVH order): what the walk needs of it besides its planes.
    pub(super) walk_links: Vec<WalkLinks>,
    /// The mesh is a closed convex polyhedron with outward winding: a ray from outside that
    /// hits one of its triangles from the front has found its only entry, the closest hit.
    pub(super) convex: bool,
    pub(super) lo: Vec3A,
    pub(super) hi: Vec3A,
}

/// Whether every vertex lies on the inner side of every triangle's plane (within `tol` m)
/// and every edge is shared by exactly two triangles: a closed, outward-wound convex mesh.
pub(super) fn is_closed_convex(mesh: &Mesh, tol: f32) -> bool {
    let mut edges = std::collections::HashMap::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *edges.entry((a.min(b), a.max(b))).or_insert(0i32) += if a < b { 1 } else { -1 };
        }
    }
    if mesh.triangles.len() < 4 || edges.values().any(|&v| v != 0) {
        return false;
    }
    (0..mesh.triangle_count()).all(|i| {
        let [a, b, c] = mesh.triangle(i);
        let n = (b - a).cross(c - a);
        let len = n.length();
        len > 0.0 && {
            let n = n / len;
            mesh.positions.iter().all(|&v| n.dot(v - a) <= tol)
        }
    })
}

/// Edge neighbours of each triangle of `mesh`, in the order of `order` (BVH order).
pub(super) fn neighbours(mesh: &Mesh, order: &[u32]) -> Vec<[u32; 3]> {
    let mut rank = vec![0u32; order.len()];
    for (new, &old) in order.iter().enumerate() {
        rank[old as usize] = new as u32;
    }
    let mut by_edge: std::collections::HashMap<(u32, u32), Vec<u32>> =
        std::collections::HashMap::new();
    for (i, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            by_edge
                .entry((a.min(b), a.max(b)))
                .or_default()
                .push(rank[i]);
        }
    }
    let mut out = vec![[u32::MAX; 3]; order.len()];
    for (i, t) in mesh.triangles.iter().enumerate() {
        let me = rank[i];
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if let Some(other) = by_edge[&(a.min(b), a.max(b))].iter().find(|&&o| o != me) {
                out[me as usize][k] = *other;
            }
        }
    }
    out
}

impl BlasMesh {
    /// Builds the BVH of `mesh`.
    pub fn new(mesh: &Mesh) -> Self {
        let tris: Vec<Triangle> = (0..mesh.triangle_count())
            .map(|i| {
                let [a, b, c] = mesh.triangle(i);
                Triangle {
                    v0: a.into(),
                    v1: b.into(),
                    v2: c.into(),
                }
            })
            .collect();
        let (lo, hi) = mesh.bounds().unwrap_or((Vec3::ZERO, Vec3::ZERO));
        let convex = is_closed_convex(mesh, 1e-6 + 1e-6 * (hi - lo).max_element());
        let (bvh, order): (Option<CwBvh>, Vec<u32>) = if tris.len() <= DIRECT_TRIANGLES {
            (None, (0..tris.len() as u32).collect())
        } else {
            let mut params = BvhBuildParams::medium_build();
            params.pre_split = false;
            let bvh = build_cwbvh_from_tris(&tris, params, &mut std::time::Duration::default());
            let order = bvh.primitive_indices.clone();
            (Some(bvh), order)
        };
        let tris: Vec<Triangle> = order.iter().map(|&i| tris[i as usize]).collect();
        let nb = neighbours(mesh, &order);
        Self {
            bvh,
            walk_tris: tris.iter().map(WalkTri::new).collect(),
            walk_links: tris
                .iter()
                .zip(&nb)
                .map(|(t, n)| WalkLinks {
                    grazing: WalkLinks::grazing(t),
                    next: *n,
                })
                .collect(),
            tris,
            convex,
            lo: lo.into(),
            hi: hi.into(),
        }
    }

    /// Whether the mesh was found closed and convex.
    pub fn is_convex(&self) -> bool {
        self.convex
    }

    /// For a convex mesh: walks from triangle `start` across edges toward the ray.
    ///
    /// On a convex polyhedron seen from outside, the front-facing triangles form one patch
    /// whose central projection is the silhouette. The ray meets a front-facing triangle's
    /// plane at `p`; if `p` is inside all three edges the ray enters there (the closest
    /// hit). Otherwise `p` lies beyond an edge, which is the same as the ray passing on the
    /// outer side of the plane through the eye and that edge, so the walk crosses it. If the
    /// triangle across is back-facing, that edge is on the silhouette and the ray passes
    /// outside the silhouette: a miss. The walk gives up after a few steps, near grazing
    /// cases, or when the start is not front-facing; the caller then traverses the BVH.
    #[inline]
    pub(super) fn walk(&self, ray: &Ray, start: u32) -> Walk {
        let o = ray.origin;
        let d = ray.direction;
        let mut cur = start;
        let mut prev = start;
        for step in 0..WALK_STEPS {
            let (Some(w), Some(links)) = (
                self.walk_tris.get(cur as usize),
                self.walk_links.get(cur as usize),
            ) else {
                return Walk::GiveUp(prev);
            };
            // The next step, or the next ray's first, goes to one of the neighbours: fetch
            // their planes now, while this one is tested (each triangle is about a pixel, so
            // a walk keeps reaching triangles no recent ray has touched).
            for &n in &links.next {
                self.prefetch(n);
            }
            // Lanes 0–2: the edge lines; lane 3: the triangle's plane. So `eo` holds each
            // line's (and the plane's) signed distance of the eye, and `ed` the direction's
            // component along each normal: lane 3 of `ed` is n·d.
            let eo = w.ex * o.x + w.ey * o.y + w.ez * o.z - w.ew;
            let ed = w.ex * d.x + w.ey * d.y + w.ez * d.z;
            let nd = ed.w;
            if nd >= 0.0 {
                // Back-facing: stale hint at the start; beyond a silhouette edge later on.
                return if step == 0 {
                    Walk::GiveUp(prev)
                } else {
                    Walk::Miss(prev)
                };
            }
            // The side of each edge at the plane point p = o + t·d, t = h / (n·d) with
            // h = w − n·o, scaled by n·d < 0 to stay free of divisions: q = side · (n·d), so
            // inside is q ≤ 0 and the most violated edge has the largest q. Lane 3 comes out
            // as exactly 0 and decides nothing.
            let h = -eo.w;
            let q = eo * nd + ed * h;
            let worst = q.max_element();
            if worst <= 0.0 {
                let t = h / nd;
                return if !(t > 0.0 && t.is_finite()) {
                    Walk::GiveUp(cur)
                } else if t < ray.tmax {
                    Walk::Hit(t, cur)
                } else {
                    Walk::Miss(cur)
                };
            }
            if worst < -links.grazing * nd {
                // Too close to an edge to trust the sign: let the BVH decide.
                return Walk::GiveUp(cur);
            }
            // The most violated edge, the first of any ties (without a data-dependent branch).
            let edge = ((q.cmpeq(glam::Vec4::splat(worst)).bitmask() & 7).trailing_zeros()
                as usize)
                .min(2);
            prev = cur;
            cur = links.next[edge];
        }
        Walk::GiveUp(prev)
    }

    /// Asks the cache for triangle `i`'s walk data (no effect on results; none for an index
    /// out of range).
    #[inline(always)]
    pub(super) fn prefetch(&self, i: u32) {
        #[cfg(target_arch = "x86_64")]
        if let (Some(t), Some(l)) = (
            self.walk_tris.get(i as usize),
            self.walk_links.get(i as usize),
        ) {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            // SAFETY: SSE is part of every x86_64 target, and a prefetch reads nothing
            // (both pointers come from references anyway).
            unsafe {
                _mm_prefetch::<_MM_HINT_T0>((t as *const WalkTri).cast());
                _mm_prefetch::<_MM_HINT_T0>((l as *const WalkLinks).cast());
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = i;
    }

    /// Closest hit of a ray given in the mesh's frame, nearer than `ray.tmax`: (t, triangle).
    #[inline]
    pub(super) fn closest(&self, ray: Ray) -> Option<(f32, u32)> {
        let tris = &self.tris;
        match &self.bvh {
            Some(bvh) => {
                let mut hit = RayHit::none();
                bvh.ray_traverse(ray, &mut hit, |r, id| intersect_watertight(&tris[id], r))
                    .then_some((hit.t, hit.primitive_id))
            }
            None => {
                let mut best: Option<(f32, u32)> = None;
                let mut r = ray;
                for (i, tri) in tris.iter().enumerate() {
                    let t = intersect_watertight(tri, &r);
                    if t < r.tmax {
                        r.tmax = t;
                        best = Some((t, i as u32));
                    }
                }
                best
            }
        }
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }
}
