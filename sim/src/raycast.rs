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

/// A mesh with its BVH, in its own frame (built once).
#[derive(Debug, Clone)]
pub struct BlasMesh {
    /// `None` for meshes of at most [`DIRECT_TRIANGLES`] triangles.
    bvh: Option<CwBvh>,
    /// Triangles in BVH primitive order.
    tris: Vec<Triangle>,
    /// Per triangle (BVH order): plane and edge planes for the walk over convex meshes; the
    /// plane gives every hit its normal.
    walk_tris: Vec<WalkTri>,
    /// Per triangle (BVH order): what the walk needs of it besides its planes.
    walk_links: Vec<WalkLinks>,
    /// The mesh is a closed convex polyhedron with outward winding: a ray from outside that
    /// hits one of its triangles from the front has found its only entry, the closest hit.
    convex: bool,
    lo: Vec3A,
    hi: Vec3A,
}

/// Whether every vertex lies on the inner side of every triangle's plane (within `tol` m)
/// and every edge is shared by exactly two triangles: a closed, outward-wound convex mesh.
fn is_closed_convex(mesh: &Mesh, tol: f32) -> bool {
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
fn neighbours(mesh: &Mesh, order: &[u32]) -> Vec<[u32; 3]> {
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
    fn walk(&self, ray: &Ray, start: u32) -> Walk {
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
    fn prefetch(&self, i: u32) {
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
    fn closest(&self, ray: Ray) -> Option<(f32, u32)> {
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

/// Watertight ray–triangle intersection (Woop, Benthin and Wald, "Watertight Ray/Triangle
/// Intersection", JCGT 2013): the distance along `ray` within `[tmin, tmax]`, or infinity.
///
/// A closed mesh must not let a ray through the edge two triangles share. With the
/// Möller–Trumbore test of `obvhs::triangle::Triangle::intersect`, f32 rounding can put
/// such a ray just outside both, so it falls through the crack and hits the mesh's far side
/// (the parry3d oracle test found one 9.5 cm too deep). Here each edge's side test is a 2D
/// cross product in a frame sheared along the ray, computed from the same vertex values by
/// both triangles, so they always disagree exactly in sign; a zero is redone in f64.
#[inline]
fn intersect_watertight(tri: &Triangle, ray: &Ray) -> f32 {
    let d = ray.direction;
    let kz = d.abs().max_position();
    let (mut kx, mut ky) = ((kz + 1) % 3, (kz + 2) % 3);
    if d[kz] < 0.0 {
        std::mem::swap(&mut kx, &mut ky);
    }
    let (sx, sy, sz) = (d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]);
    let (a, b, c) = (
        tri.v0 - ray.origin,
        tri.v1 - ray.origin,
        tri.v2 - ray.origin,
    );
    let (ax, ay) = (a[kx] - sx * a[kz], a[ky] - sy * a[kz]);
    let (bx, by) = (b[kx] - sx * b[kz], b[ky] - sy * b[kz]);
    let (cx, cy) = (c[kx] - sx * c[kz], c[ky] - sy * c[kz]);
    let mut u = cx * by - cy * bx;
    let mut v = ax * cy - ay * cx;
    let mut w = bx * ay - by * ax;
    if u == 0.0 || v == 0.0 || w == 0.0 {
        let cross = |px: f32, py: f32, qx: f32, qy: f32| {
            (px as f64 * qy as f64 - py as f64 * qx as f64) as f32
        };
        (u, v, w) = (
            cross(cx, cy, bx, by),
            cross(ax, ay, cx, cy),
            cross(bx, by, ax, ay),
        );
    }
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return f32::INFINITY;
    }
    let det = u + v + w;
    if det == 0.0 || !det.is_finite() {
        return f32::INFINITY;
    }
    let (az, bz, cz) = (sz * a[kz], sz * b[kz], sz * c[kz]);
    let t = (u * az + v * bz + w * cz) / det;
    if t >= ray.tmin && t <= ray.tmax {
        t
    } else {
        f32::INFINITY
    }
}

/// A triangle as the walk needs it: its plane `n·p = w` (unit `n`, right-hand rule: outward
/// for the generators' meshes; also the normal hits report) and the three in-plane
/// edge lines `e_k·p = w_k` (`e_k` inward, unit), edge k running from vertex k to k + 1.
/// One cache line, so a walk step loads one line of planes.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct WalkTri {
    /// The three edge lines in lanes 0–2 and the plane in lane 3 (x, y, z of the unit
    /// normals, and the offsets).
    ex: glam::Vec4,
    ey: glam::Vec4,
    ez: glam::Vec4,
    ew: glam::Vec4,
}

/// The rest of what the walk reads of a triangle, kept apart from its planes so those fill
/// one cache line.
#[derive(Debug, Clone, Copy)]
struct WalkLinks {
    /// Distance from an edge under which the walk does not trust the side test, m.
    grazing: f32,
    /// The triangles across edges 0, 1, 2 (`u32::MAX`: none).
    next: [u32; 3],
}

impl WalkLinks {
    fn grazing(t: &Triangle) -> f32 {
        let size = (t.v1 - t.v0).length().max((t.v2 - t.v0).length());
        1e-6 + 1e-5 * size
    }
}

impl WalkTri {
    fn new(t: &Triangle) -> Self {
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
const WALK_STEPS: usize = 48;

/// What a walk over a convex mesh found.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Walk {
    /// The entry point (t, triangle).
    Hit(f32, u32),
    /// The ray misses the mesh (or hits it no nearer than `tmax`); the last front-facing
    /// triangle visited, where the next nearby ray's walk should start.
    Miss(u32),
    /// Undecided: traverse the BVH. The last front-facing triangle visited, nearer the
    /// ray than the start.
    GiveUp(u32),
}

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

#[derive(Debug, Clone, Copy)]
struct Prepared {
    to_local: Affine3A,
    rot_to_world: Mat3A,
    /// World bounds.
    lo: Vec3A,
    hi: Vec3A,
    /// Bounds of `x/z`, `y/z` over the corners of the oriented box; `None` when the box
    /// reaches behind the camera plane (it may then project anywhere).
    image: Option<[f32; 4]>,
    /// Distance from the camera centre to the world box (0 when inside).
    near: f32,
    /// For convex meshes: the triangle the ray toward the mesh's centre enters by, where the
    /// walk starts for rays that have no nearer hint (`u32::MAX`: none).
    seed: u32,
    mesh: u32,
    object: u16,
}

impl Prepared {
    fn new(inst: &Instance, mesh: &BlasMesh) -> Self {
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

    fn seeded(mut self, mesh: &BlasMesh) -> Self {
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

/// The sample rays of one sensor: `sub × sub` per pixel, row-major by pixel.
#[derive(Debug, Clone)]
pub struct RayGrid {
    width: u32,
    height: u32,
    sub: u32,
    dirs: Vec<Vec3A>,
    inv_dirs: Vec<Vec3A>,
    tiles_x: u32,
    tiles_y: u32,
    /// Per tile: min/max of x/z and y/z over its rays.
    tile_bounds: Vec<[f32; 4]>,
    col_bounds: Vec<[f32; 2]>,
    row_bounds: Vec<[f32; 2]>,
}

impl RayGrid {
    /// Rays for a `width × height` sensor with `sub × sub` samples per pixel, spread
    /// evenly over each pixel's square (`sub = 1`: one ray through the pixel centre).
    pub fn new(intrinsics: &Intrinsics, width: u32, height: u32, sub: u32) -> Self {
        let sub = sub.max(1);
        let spp = (sub * sub) as usize;
        let mut dirs = Vec::with_capacity(width as usize * height as usize * spp);
        for y in 0..height {
            for x in 0..width {
                for k in 0..sub * sub {
                    let (kx, ky) = (k % sub, k / sub);
                    let u = x as f32 + (kx as f32 + 0.5) / sub as f32 - 0.5;
                    let v = y as f32 + (ky as f32 + 0.5) / sub as f32 - 0.5;
                    dirs.push(Vec3A::from(intrinsics.ray_unit(u, v)));
                }
            }
        }
        let tiles_x = width.div_ceil(TILE);
        let tiles_y = height.div_ceil(TILE);
        let mut tile_bounds =
            vec![[f32::MAX, f32::MIN, f32::MAX, f32::MIN]; (tiles_x * tiles_y) as usize];
        for y in 0..height {
            for x in 0..width {
                let t = ((y / TILE) * tiles_x + x / TILE) as usize;
                let base = (y as usize * width as usize + x as usize) * spp;
                for d in &dirs[base..base + spp] {
                    let (nx, ny) = (d.x / d.z, d.y / d.z);
                    let b = &mut tile_bounds[t];
                    b[0] = b[0].min(nx);
                    b[1] = b[1].max(nx);
                    b[2] = b[2].min(ny);
                    b[3] = b[3].max(ny);
                }
            }
        }
        let mut col_bounds = vec![[f32::MAX, f32::MIN]; tiles_x as usize];
        let mut row_bounds = vec![[f32::MAX, f32::MIN]; tiles_y as usize];
        for ty in 0..tiles_y {
            for tx in 0..tiles_x {
                let b = tile_bounds[(ty * tiles_x + tx) as usize];
                let c = &mut col_bounds[tx as usize];
                c[0] = c[0].min(b[0]);
                c[1] = c[1].max(b[1]);
                let r = &mut row_bounds[ty as usize];
                r[0] = r[0].min(b[2]);
                r[1] = r[1].max(b[3]);
            }
        }
        let inv_dirs = dirs.iter().map(|&d| safe_inv(d)).collect();
        Self {
            width,
            height,
            sub,
            dirs,
            inv_dirs,
            tiles_x,
            tiles_y,
            tile_bounds,
            col_bounds,
            row_bounds,
        }
    }

    /// Sensor width, pixels.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Sensor height, pixels.
    pub fn height(&self) -> u32 {
        self.height
    }
    /// Samples per pixel along each axis.
    pub fn sub(&self) -> u32 {
        self.sub
    }
    /// Samples per pixel.
    pub fn samples_per_pixel(&self) -> usize {
        (self.sub * self.sub) as usize
    }
    /// Number of rays.
    pub fn len(&self) -> usize {
        self.dirs.len()
    }
    /// True when the grid has no ray.
    pub fn is_empty(&self) -> bool {
        self.dirs.is_empty()
    }
    /// Unit direction of ray `i` (pixel `i / spp`, sample `i % spp`).
    pub fn dir(&self, i: usize) -> Vec3 {
        self.dirs[i].into()
    }
}

/// Per tile of one hit buffer: whether it still holds exactly the static hits, so that
/// [`Caster::cast_all`] into the same buffer can skip copying them again. Keep one per
/// buffer, with that buffer only; it starts knowing nothing and forgets everything when the
/// caster's static instances change.
#[derive(Debug, Clone, Default)]
pub struct TileCache {
    holds_static: Vec<bool>,
    epoch: u64,
}

impl TileCache {
    fn reset_unless(&mut self, epoch: u64, tiles: usize) {
        if self.epoch != epoch || self.holds_static.len() != tiles {
            self.holds_static.clear();
            self.holds_static.resize(tiles, false);
            self.epoch = epoch;
        }
    }
}

/// A whole [`Caster::tile_rows`] pass, to be split into its tile rows.
#[derive(Debug)]
pub struct TileRows<'a> {
    caster: &'a Caster,
    hits: &'a mut [Option<Hit>],
    holds_static: &'a mut [bool],
}

impl<'a> TileRows<'a> {
    /// The tile rows, top to bottom, for casting on the current rayon pool.
    pub fn into_par_iter(self) -> impl IndexedParallelIterator<Item = TileRow<'a>> {
        let (caster, rays, tiles) = (self.caster, self.caster.tile_row_rays(), self.tiles_x());
        self.hits
            .par_chunks_mut(rays)
            .zip(self.holds_static.par_chunks_mut(tiles))
            .enumerate()
            .map(move |row| TileRow::new(caster, row))
    }

    /// The tile rows, top to bottom, for casting on the calling thread.
    pub fn into_serial_iter(self) -> impl Iterator<Item = TileRow<'a>> {
        let (caster, rays, tiles) = (self.caster, self.caster.tile_row_rays(), self.tiles_x());
        self.hits
            .chunks_mut(rays)
            .zip(self.holds_static.chunks_mut(tiles))
            .enumerate()
            .map(move |row| TileRow::new(caster, row))
    }

    fn tiles_x(&self) -> usize {
        self.caster.grid.tiles_x as usize
    }
}

/// One tile row's share of a [`Caster::tile_rows`] pass.
#[derive(Debug)]
pub struct TileRow<'a> {
    caster: &'a Caster,
    ty: u32,
    hits: &'a mut [Option<Hit>],
    holds_static: &'a mut [bool],
}

impl<'a> TileRow<'a> {
    /// Tile row `ty` with its slices of the hits and of the cache, as the chunk iterators
    /// zip them.
    #[allow(clippy::type_complexity)]
    fn new(
        caster: &'a Caster,
        (ty, (hits, holds_static)): (usize, (&'a mut [Option<Hit>], &'a mut [bool])),
    ) -> Self {
        Self {
            caster,
            ty: ty as u32,
            hits,
            holds_static,
        }
    }

    /// Casts the row's rays and returns their hits (the row's slice of the output).
    pub fn cast(self) -> &'a mut [Option<Hit>] {
        self.caster
            .cast_tile_row(self.ty, self.hits, Some(self.holds_static));
        self.hits
    }
}

/// The two-level caster. Meshes are fixed at construction; the static instances (the
/// room) once with [`Caster::set_static`]; the moving instances every frame with
/// [`Caster::prepare`].
///
/// Static instances never move and the rays never change, so each ray's closest static hit
/// is found once and kept; per frame only the moving instances are traced, each ray
/// starting with its static hit as the distance to beat.
#[derive(Debug, Clone)]
pub struct Caster {
    meshes: Vec<BlasMesh>,
    grid: RayGrid,
    statics: Vec<Prepared>,
    static_hits: Vec<Option<Hit>>,
    prepared: Vec<Prepared>,
    tile_start: Vec<u32>,
    tile_items: Vec<u16>,
    tile_fill: Vec<u32>,
    /// Per prepared instance: its tile rectangle (x0, x1, y0, y1; exclusive ends).
    cover: Vec<[u32; 4]>,
    /// Names this caster's current static hits for [`TileCache`]s (unique per process).
    static_epoch: u64,
}

/// Source of [`Caster::static_epoch`]s; 0 is never issued, so a new cache knows nothing.
static NEXT_STATIC_EPOCH: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

#[inline]
fn slab(lo: Vec3A, hi: Vec3A, origin: Vec3A, inv_dir: Vec3A) -> (f32, f32) {
    let t1 = (lo - origin) * inv_dir;
    let t2 = (hi - origin) * inv_dir;
    let tmin = t1.min(t2).max_element().max(0.0);
    let tmax = t1.max(t2).min_element();
    (tmin, tmax)
}

/// `obvhs::ray::safe_inverse` on all lanes at once (one vector division).
#[inline]
fn safe_inv(d: Vec3A) -> Vec3A {
    let tiny = d.abs().cmple(Vec3A::splat(f32::EPSILON));
    Vec3A::select(
        tiny,
        Vec3A::splat(1.0 / f32::EPSILON).copysign(d),
        Vec3A::ONE / d,
    )
}

impl Caster {
    /// A caster for `meshes` shooting the rays of `grid`, with no instance yet.
    pub fn new(meshes: Vec<BlasMesh>, grid: RayGrid) -> Self {
        let tiles = (grid.tiles_x * grid.tiles_y) as usize;
        let n = grid.len();
        Self {
            meshes,
            grid,
            statics: Vec::new(),
            static_hits: vec![None; n],
            prepared: Vec::new(),
            tile_start: vec![0; tiles + 1],
            tile_items: Vec::new(),
            tile_fill: vec![0; tiles],
            cover: Vec::new(),
            static_epoch: NEXT_STATIC_EPOCH.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        }
    }

    /// The ray grid.
    pub fn grid(&self) -> &RayGrid {
        &self.grid
    }

    fn prepare_list(&self, instances: &[Instance], out: &mut Vec<Prepared>) {
        out.clear();
        out.extend(instances.iter().filter_map(|inst| {
            self.meshes
                .get(inst.mesh as usize)
                .map(|m| Prepared::new(inst, m))
        }));
        out.sort_by(|a, b| a.near.total_cmp(&b.near).then(a.object.cmp(&b.object)));
    }

    /// Sets the instances that never move and finds every ray's closest hit among them
    /// (once; on the current rayon pool). Instances naming a missing mesh are skipped.
    pub fn set_static(&mut self, instances: &[Instance]) {
        let mut statics = Vec::new();
        self.prepare_list(instances, &mut statics);
        self.statics = statics;
        let mut hits = std::mem::take(&mut self.static_hits);
        let this = &*self;
        hits.par_iter_mut().enumerate().for_each(|(i, h)| {
            let dir = this.grid.dirs[i];
            *h = this.trace_all(&this.statics, Vec3A::ZERO, dir, f32::INFINITY);
        });
        self.static_hits = hits;
        self.static_epoch = NEXT_STATIC_EPOCH.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }

    /// Sets this frame's moving instances: world bounds, nearest-first order, tile bins.
    /// Instances naming a missing mesh are skipped; at most 65 535 are kept.
    pub fn prepare(&mut self, instances: &[Instance]) {
        let mut prepared = std::mem::take(&mut self.prepared);
        self.prepare_list(
            &instances[..instances.len().min(u16::MAX as usize)],
            &mut prepared,
        );
        self.prepared = prepared;
        self.bin();
    }

    /// Bins the prepared instances into tiles (counting pass, then filling pass).
    fn bin(&mut self) {
        let g = &self.grid;
        let (tx, ty) = (g.tiles_x as usize, g.tiles_y as usize);
        self.cover.clear();
        for p in &self.prepared {
            let [nx0, nx1, ny0, ny1] = p.image.unwrap_or([f32::MIN, f32::MAX, f32::MIN, f32::MAX]);
            let c0 = g.col_bounds.iter().position(|c| c[1] >= nx0).unwrap_or(tx);
            let c1 = g
                .col_bounds
                .iter()
                .rposition(|c| c[0] <= nx1)
                .map_or(0, |i| i + 1);
            let r0 = g.row_bounds.iter().position(|r| r[1] >= ny0).unwrap_or(ty);
            let r1 = g
                .row_bounds
                .iter()
                .rposition(|r| r[0] <= ny1)
                .map_or(0, |i| i + 1);
            let rect = if c0 < c1 && r0 < r1 {
                [c0 as u32, c1 as u32, r0 as u32, r1 as u32]
            } else {
                [0; 4]
            };
            self.cover.push(rect);
        }
        let overlaps = |tb: &[f32; 4], p: &Prepared| {
            p.image
                .is_none_or(|n| n[0] <= tb[1] && n[1] >= tb[0] && n[2] <= tb[3] && n[3] >= tb[2])
        };
        // Counting pass.
        self.tile_start.iter_mut().for_each(|s| *s = 0);
        for (r, p) in self.cover.iter().zip(&self.prepared) {
            for y in r[2]..r[3] {
                for x in r[0]..r[1] {
                    let t = y as usize * tx + x as usize;
                    if overlaps(&g.tile_bounds[t], p) {
                        self.tile_start[t + 1] += 1;
                    }
                }
            }
        }
        for t in 0..tx * ty {
            self.tile_start[t + 1] += self.tile_start[t];
        }
        self.tile_items.resize(self.tile_start[tx * ty] as usize, 0);
        self.tile_fill.copy_from_slice(&self.tile_start[..tx * ty]);
        // Filling pass, in nearest-first order.
        for (i, (r, p)) in self.cover.iter().zip(&self.prepared).enumerate() {
            for y in r[2]..r[3] {
                for x in r[0]..r[1] {
                    let t = y as usize * tx + x as usize;
                    if overlaps(&g.tile_bounds[t], p) {
                        let slot = &mut self.tile_fill[t];
                        self.tile_items[*slot as usize] = i as u16;
                        *slot += 1;
                    }
                }
            }
        }
    }

    /// Tests one instance: world box (when `WORLD_BOX`; camera rays skip it, as their
    /// image test and the tight local box reject all it would), then the ray in the
    /// instance's frame against its tight local box, then its triangles. Returns
    /// (t, triangle) when nearer than `best`.
    #[inline(always)]
    fn test_instance<const WORLD_BOX: bool>(
        &self,
        p: &Prepared,
        origin: Vec3A,
        dir: Vec3A,
        inv: Vec3A,
        best: f32,
        hint: &mut Option<u32>,
    ) -> Option<(f32, u32)> {
        if WORLD_BOX {
            let (tn, tf) = slab(p.lo, p.hi, origin, inv);
            if tn > tf || tn >= best {
                return None;
            }
        }
        let mesh = &self.meshes[p.mesh as usize];
        let lo = p.to_local.transform_point3a(origin);
        let ld = p.to_local.matrix3 * dir;
        let linv = safe_inv(ld);
        // The tight box in the instance's own frame rejects most rays that only cross the
        // corners of its world box.
        let (tn, tf) = slab(mesh.lo, mesh.hi, lo, linv);
        if tn > tf || tn >= best {
            return None;
        }
        // Neighbouring rays hit the same or a nearby triangle: on a convex mesh a short walk
        // from the last hit decides hit or miss exactly, and saves the traversal.
        if let Some(h) = hint.filter(|_| mesh.convex) {
            let ray = Ray {
                origin: lo,
                direction: ld,
                inv_direction: linv,
                tmin: 0.0,
                tmax: best,
            };
            match mesh.walk(&ray, h) {
                Walk::Hit(t, i) => {
                    *hint = Some(i);
                    return Some((t, i));
                }
                Walk::Miss(last) => {
                    *hint = Some(last);
                    return None;
                }
                Walk::GiveUp(last) => *hint = Some(last),
            }
        }
        let found = mesh.closest(Ray {
            origin: lo,
            direction: ld,
            inv_direction: linv,
            tmin: 0.0,
            tmax: best,
        });
        if let Some((_, i)) = found {
            *hint = Some(i);
        }
        found
    }

    /// Closest hit nearer than `best` over a nearest-first list `items` of `list`, for a ray
    /// from the camera centre.
    #[inline]
    fn trace_camera_ray(
        &self,
        dir: Vec3A,
        inv: Vec3A,
        items: &[u16],
        mut best: f32,
        hints: &mut [u32; HINTS],
    ) -> Option<(usize, u32, f32)> {
        // Where the ray crosses the plane z = 1 (NaN for a ray not going forward, which
        // the comparisons below then never cull).
        let (sx, sy) = (dir.x / dir.z, dir.y / dir.z);
        let mut found = None;
        for &pi in items {
            let p = &self.prepared[pi as usize];
            if p.near >= best {
                break;
            }
            // Outside the padded image of the instance's box: the box tests below would
            // reject it too, at several times the cost.
            if let Some([x0, x1, y0, y1]) = p.image {
                if sx < x0 || sx > x1 || sy < y0 || sy > y1 {
                    continue;
                }
            }
            let slot = p.object as usize % HINTS;
            let high = p.object as u32 / HINTS as u32;
            let mut h = Some(hints[slot])
                .filter(|&h| h != u32::MAX && (h >> 20) == high)
                .map(|h| h & 0xf_ffff)
                .or((p.seed != u32::MAX).then_some(p.seed));
            let before = h;
            if let Some((t, prim)) =
                self.test_instance::<false>(p, Vec3A::ZERO, dir, inv, best, &mut h)
            {
                best = t;
                found = Some((pi as usize, prim, t));
            }
            if h != before {
                if let Some(tri) = h.filter(|&t| t < 1 << 20) {
                    hints[slot] = (high << 20) | tri;
                }
            }
        }
        found
    }

    /// Closest hit over every instance of `list` for any ray: the simple reference path.
    fn trace_all(
        &self,
        list: &[Prepared],
        origin: Vec3A,
        dir: Vec3A,
        mut best: f32,
    ) -> Option<Hit> {
        let inv = safe_inv(dir);
        let mut found = None;
        for (pi, p) in list.iter().enumerate() {
            if let Some((t, prim)) =
                self.test_instance::<true>(p, origin, dir, inv, best, &mut None)
            {
                best = t;
                found = Some((pi, prim, t));
            }
        }
        found.map(|(pi, prim, t)| self.make_hit(&list[pi], prim, t, dir))
    }

    fn make_hit(&self, p: &Prepared, prim: u32, t: f32, dir: Vec3A) -> Hit {
        // The plane lane of the walk data: the triangle's unit normal, already in cache
        // when a walk found the hit.
        let w = &self.meshes[p.mesh as usize].walk_tris[prim as usize];
        let n_local = Vec3A::new(w.ex.w, w.ey.w, w.ez.w);
        // A rotation keeps the normal unit.
        let mut n = p.rot_to_world * n_local;
        if n.dot(dir) > 0.0 {
            n = -n;
        }
        Hit {
            distance: t,
            object: p.object,
            normal: n.into(),
        }
    }

    /// Casts every ray of the grid into `out` (one entry per ray, row-major by pixel, `spp`
    /// samples per pixel). Runs on the current rayon pool: tile rows are independent, so the
    /// result is the same on any number of threads. `out.len()` must equal the grid's.
    pub fn cast_all(&self, out: &mut [Option<Hit>], cache: &mut TileCache) {
        self.tile_rows(out, cache).into_par_iter().for_each(|row| {
            row.cast();
        });
    }

    /// The rays in one tile row ([`TILE`] pixel rows, fewer for a last partial one).
    pub fn tile_row_rays(&self) -> usize {
        let g = &self.grid;
        (g.width as usize) * (TILE as usize) * g.samples_per_pixel()
    }

    /// [`Caster::cast_all`] as one job per tile row, top to bottom, for a caller that does
    /// more with each row's hits right after casting them (while they are in cache).
    /// `out.len()` must equal the grid's.
    pub fn tile_rows<'a>(
        &'a self,
        out: &'a mut [Option<Hit>],
        cache: &'a mut TileCache,
    ) -> TileRows<'a> {
        let g = &self.grid;
        cache.reset_unless(self.static_epoch, (g.tiles_x * g.tiles_y) as usize);
        TileRows {
            caster: self,
            hits: out,
            holds_static: &mut cache.holds_static,
        }
    }

    /// [`Caster::cast_all`] on the calling thread only, with nothing known of `out`.
    pub fn cast_all_serial(&self, out: &mut [Option<Hit>]) {
        for (ty, chunk) in out.chunks_mut(self.tile_row_rays()).enumerate() {
            self.cast_tile_row(ty as u32, chunk, None);
        }
    }

    /// Casts the rays of tile row `ty` into `chunk` (that row's slice of the output);
    /// `holds_static`, when given, says per tile of the row whether `chunk` already holds
    /// its static hits, and is kept up to date.
    fn cast_tile_row(
        &self,
        ty: u32,
        chunk: &mut [Option<Hit>],
        mut holds_static: Option<&mut [bool]>,
    ) {
        let g = &self.grid;
        let spp = g.samples_per_pixel();
        let w = g.width as usize;
        let y0 = ty * TILE;
        let y1 = (y0 + TILE).min(g.height);
        // Per object: the triangle its last ray in this tile row ended on. The rows run
        // back and forth (boustrophedon) across the whole image, so each ray starts its
        // walks from its neighbour's triangles.
        let mut hints = [u32::MAX; HINTS];
        for (j, y) in (y0..y1).enumerate() {
            let row = y as usize * w;
            let local_row = (y - y0) as usize * w;
            let forward = j % 2 == 0;
            for k in 0..g.tiles_x {
                let tx = if forward { k } else { g.tiles_x - 1 - k };
                let t = (ty * g.tiles_x + tx) as usize;
                let items =
                    &self.tile_items[self.tile_start[t] as usize..self.tile_start[t + 1] as usize];
                let x0 = (tx * TILE) as usize;
                let x1 = ((tx + 1) * TILE).min(g.width) as usize;
                let known = holds_static
                    .as_deref()
                    .and_then(|h| h.get(tx as usize))
                    .copied();
                if items.is_empty() {
                    if known != Some(true) {
                        let (a, b) = ((local_row + x0) * spp, (local_row + x1) * spp);
                        chunk[a..b]
                            .copy_from_slice(&self.static_hits[(row + x0) * spp..(row + x1) * spp]);
                    }
                    // Marked after the tile's last row.
                    if y + 1 == y1 {
                        if let Some(h) = holds_static
                            .as_deref_mut()
                            .and_then(|h| h.get_mut(tx as usize))
                        {
                            *h = true;
                        }
                    }
                    continue;
                }
                if let Some(h) = holds_static
                    .as_deref_mut()
                    .and_then(|h| h.get_mut(tx as usize))
                {
                    *h = false;
                }
                for i in 0..x1 - x0 {
                    let x = if forward { x0 + i } else { x1 - 1 - i };
                    for k in 0..spp {
                        let ray = (row + x) * spp + k;
                        let stat = self.static_hits[ray];
                        let dir = g.dirs[ray];
                        let best = stat.map_or(f32::INFINITY, |h| h.distance);
                        chunk[(local_row + x) * spp + k] = match self.trace_camera_ray(
                            dir,
                            g.inv_dirs[ray],
                            items,
                            best,
                            &mut hints,
                        ) {
                            Some((pi, prim, t)) => {
                                Some(self.make_hit(&self.prepared[pi], prim, t, dir))
                            }
                            None => stat,
                        };
                    }
                }
            }
        }
    }

    /// Casts one ray (any origin, unit `dir`) through every static and moving instance, with
    /// no tiles and no cached hits: the simple reference, also used for ground-truth queries.
    pub fn cast_ray(&self, origin: Vec3, dir: Vec3) -> Option<Hit> {
        let (o, d) = (Vec3A::from(origin), Vec3A::from(dir));
        let s = self.trace_all(&self.statics, o, d, f32::INFINITY);
        let best = s.map_or(f32::INFINITY, |h| h.distance);
        self.trace_all(&self.prepared, o, d, best).or(s)
    }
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
