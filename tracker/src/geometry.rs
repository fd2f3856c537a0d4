//! Per-pixel viewing rays, computed once for a camera: what turns a pixel and a depth into a
//! 3D point, and a radial distance into z.
//!
//! Lens distortion is honoured here (through [`Intrinsics::ray_xy1`]), so later stages work
//! with plain table look-ups.

use vts_camera::Intrinsics;

/// Dot product of two 3D vectors.
pub(crate) fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `v` less its component along the unit vector `n` (its part in the plane normal to `n`).
pub(crate) fn reject(v: [f32; 3], n: [f32; 3]) -> [f32; 3] {
    let d = dot(v, n);
    [v[0] - d * n[0], v[1] - d * n[1], v[2] - d * n[2]]
}

/// `v` scaled to unit length (a zero vector stays near zero).
pub(crate) fn unit(v: [f32; 3]) -> [f32; 3] {
    let l = dot(v, v).sqrt().max(1e-12);
    [v[0] / l, v[1] / l, v[2] / l]
}

/// Squared distance between two 3D points.
pub(crate) fn distance2(a: [f32; 3], b: [f32; 3]) -> f32 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    dot(d, d)
}

/// The rays of every pixel of a `width × height` camera.
#[derive(Debug, Clone, Default)]
pub struct PixelRays {
    width: usize,
    height: usize,
    intrinsics: Option<Intrinsics>,
    /// `(X/Z, Y/Z)` of pixel `i`'s ray.
    xy: Vec<[f32; 2]>,
    /// `Z / |P|` of pixel `i`'s ray: multiplies a radial distance into z.
    z_per_radial: Vec<f32>,
}

impl PixelRays {
    /// Makes the table current for `intrinsics` at `width × height`; does nothing (and
    /// allocates nothing) when it already is.
    pub fn prepare(&mut self, intrinsics: &Intrinsics, width: usize, height: usize) {
        if self.width == width && self.height == height && self.intrinsics == Some(*intrinsics) {
            return;
        }
        self.width = width;
        self.height = height;
        self.intrinsics = Some(*intrinsics);
        self.xy.clear();
        self.z_per_radial.clear();
        for v in 0..height {
            for u in 0..width {
                let [x, y, _] = intrinsics.ray_xy1(u as f32, v as f32);
                self.xy.push([x, y]);
                self.z_per_radial.push(1.0 / (x * x + y * y + 1.0).sqrt());
            }
        }
    }

    /// The intrinsics the table was made for.
    pub fn intrinsics(&self) -> Option<&Intrinsics> {
        self.intrinsics.as_ref()
    }

    /// `Z / |P|` per pixel, row-major.
    pub fn z_per_radial(&self) -> &[f32] {
        &self.z_per_radial
    }

    /// The camera-frame point (mm) at integer pixel `(x, y)` with depth `z_mm`.
    #[inline]
    pub fn point_mm(&self, x: usize, y: usize, z_mm: f32) -> [f32; 3] {
        let [a, b] = self.xy[y * self.width + x];
        [a * z_mm, b * z_mm, z_mm]
    }

    /// The camera-frame point (mm) at sub-pixel coordinates `(u, v)` and depth `z_mm`
    /// (through the intrinsics; for centroids and filtered positions).
    pub fn point_at_mm(&self, u: f32, v: f32, z_mm: f32) -> [f32; 3] {
        match &self.intrinsics {
            Some(k) => {
                let [a, b, _] = k.ray_xy1(u, v);
                [a * z_mm, b * z_mm, z_mm]
            }
            None => [0.0, 0.0, z_mm],
        }
    }

    /// Millimetres per pixel across the image at depth `z_mm` (from fx).
    pub fn mm_per_px(&self, z_mm: f32) -> f32 {
        self.intrinsics.map_or(1.0, |k| z_mm / k.fx)
    }
}
