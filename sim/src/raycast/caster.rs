//! The two-level caster: binning of the instances into tiles, tracing of the camera's
//! rays, one-off rays for ground-truth queries.

use super::*;

/// The two-level caster. Meshes are fixed at construction; the static instances (the
/// room) once with [`Caster::set_static`]; the moving instances every frame with
/// [`Caster::prepare`].
///
/// Static instances never move and the rays never change, so each ray's closest static hit
/// is found once and kept; per frame only the moving instances are traced, each ray
/// starting with its static hit as the distance to beat.
#[derive(Debug, Clone)]
pub struct Caster {
    pub(super) meshes: Vec<BlasMesh>,
    pub(super) grid: RayGrid,
    pub(super) statics: Vec<Prepared>,
    pub(super) static_hits: Vec<Option<Hit>>,
    pub(super) prepared: Vec<Prepared>,
    pub(super) tile_start: Vec<u32>,
    pub(super) tile_items: Vec<u16>,
    pub(super) tile_fill: Vec<u32>,
    /// Per prepared instance: its tile rectangle (x0, x1, y0, y1; exclusive ends).
    pub(super) cover: Vec<[u32; 4]>,
    /// Names this caster's current static hits for [`TileCache`]s (unique per process).
    pub(super) static_epoch: u64,
}

/// Source of [`Caster::static_epoch`]s; 0 is never issued, so a new cache knows nothing.
pub(super) static NEXT_STATIC_EPOCH: std::sync::atomic::AtomicU64 =
    std::sync::atomic::AtomicU64::new(1);

#[inline]
pub(super) fn slab(lo: Vec3A, hi: Vec3A, origin: Vec3A, inv_dir: Vec3A) -> (f32, f32) {
    let t1 = (lo - origin) * inv_dir;
    let t2 = (hi - origin) * inv_dir;
    let tmin = t1.min(t2).max_element().max(0.0);
    let tmax = t1.max(t2).min_element();
    (tmin, tmax)
}

/// `obvhs::ray::safe_inverse` on all lanes at once (one vector division).
#[inline]
pub(super) fn safe_inv(d: Vec3A) -> Vec3A {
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

    pub(super) fn prepare_list(&self, instances: &[Instance], out: &mut Vec<Prepared>) {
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
    pub(super) fn bin(&mut self) {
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
    pub(super) fn test_instance<const WORLD_BOX: bool>(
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
    pub(super) fn trace_camera_ray(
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
    pub(super) fn trace_all(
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

    pub(super) fn make_hit(&self, p: &Prepared, prim: u32, t: f32, dir: Vec3A) -> Hit {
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
    pub(super) fn cast_tile_row(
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
