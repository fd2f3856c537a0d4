//! The sample rays of one sensor.

use super::*;

/// The sample rays of one sensor: `sub × sub` per pixel, row-major by pixel.
#[derive(Debug, Clone)]
pub struct RayGrid {
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) sub: u32,
    pub(super) dirs: Vec<Vec3A>,
    pub(super) inv_dirs: Vec<Vec3A>,
    pub(super) tiles_x: u32,
    pub(super) tiles_y: u32,
    /// Per tile: min/max of x/z and y/z over its rays.
    pub(super) tile_bounds: Vec<[f32; 4]>,
    pub(super) col_bounds: Vec<[f32; 2]>,
    pub(super) row_bounds: Vec<[f32; 2]>,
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
