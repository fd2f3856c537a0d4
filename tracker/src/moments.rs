//! Moments of a hand's component: centroid (from central moments), area, orientation, and
//! the fingertip, all back-projected to 3D.
//!
//! - centroid `(m10/m00, m01/m00)`, pixels; its 3D point at the component's mean depth;
//! - orientation of the major axis, `½·atan2(2μ11, μ20 − μ02)`, radians from the image's
//!   +x axis toward +y;
//! - area in pixels and in mm² (each pixel `(z/fx)·(z/fy)`);
//! - fingertip: the component's point nearest the touch plane (smallest signed distance),
//!   refined as the mean of its pixels within `tip_band_mm` of that distance; its pixel
//!   position and 3D point (mm).

use crate::geometry::PixelRays;
use crate::image::{DepthImage, Image};
use crate::label::Component;
use crate::plane::Plane;

/// One hand candidate measured in one frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Blob {
    /// Its label in the label image.
    pub label: u32,
    /// Pixels.
    pub area_px: u32,
    /// Area on the surface, mm².
    pub area_mm2: f32,
    /// Centroid, pixels.
    pub centroid_px: [f32; 2],
    /// Centroid at the mean depth, camera frame, mm.
    pub centroid_mm: [f32; 3],
    /// Major-axis angle, radians.
    pub orientation_rad: f32,
    /// Fingertip, pixels.
    pub tip_px: [f32; 2],
    /// Fingertip, camera frame, mm.
    pub tip_mm: [f32; 3],
    /// Nearest depth of the component, mm.
    pub nearest_mm: u16,
    /// Bounding box, pixels: `[x0, y0, x1, y1]`, inclusive.
    pub bbox_px: [u32; 4],
}

/// Measures component `label` (1-based, `c` its statistics).
pub fn measure(
    label: u32,
    c: &Component,
    labels: &Image<u32>,
    depth: &DepthImage,
    rays: &PixelRays,
    touch: &Plane,
    tip_band_mm: f32,
) -> Blob {
    let n = c.area.max(1) as f64;
    let (cx, cy) = (c.sx / n, c.sy / n);
    let mu20 = c.sxx / n - cx * cx;
    let mu02 = c.syy / n - cy * cy;
    let mu11 = c.sxy / n - cx * cy;
    let orientation = 0.5 * (2.0 * mu11).atan2(mu20 - mu02);
    let [x0, y0, x1, y1] = c.bbox.map(|v| v as usize);
    let mut best = f32::INFINITY;
    let (mut sum_z, mut count, mut area_mm2) = (0.0f64, 0u32, 0.0f64);
    let mut nearest = u16::MAX;
    let k = rays.mm_per_px(1.0) as f64;
    for y in y0..=y1 {
        let (lr, dr) = (&labels.row(y)[x0..=x1], &depth.row(y)[x0..=x1]);
        for (i, (&l, &z)) in lr.iter().zip(dr).enumerate() {
            if l != label || z == 0 {
                continue;
            }
            let s = touch.signed_distance(rays.point_mm(x0 + i, y, z as f32));
            best = best.min(s);
            sum_z += z as f64;
            count += 1;
            area_mm2 += (z as f64 * k) * (z as f64 * k);
            nearest = nearest.min(z);
        }
    }
    let mean_z = if count > 0 {
        (sum_z / count as f64) as f32
    } else {
        0.0
    };
    let (mut tu, mut tv, mut tp, mut tn) = (0.0f64, 0.0f64, [0.0f64; 3], 0u32);
    for y in y0..=y1 {
        let (lr, dr) = (&labels.row(y)[x0..=x1], &depth.row(y)[x0..=x1]);
        for (i, (&l, &z)) in lr.iter().zip(dr).enumerate() {
            if l != label || z == 0 {
                continue;
            }
            let p = rays.point_mm(x0 + i, y, z as f32);
            if touch.signed_distance(p) <= best + tip_band_mm {
                tu += (x0 + i) as f64;
                tv += y as f64;
                for a in 0..3 {
                    tp[a] += p[a] as f64;
                }
                tn += 1;
            }
        }
    }
    let tn = tn.max(1) as f64;
    let centroid_px = [cx as f32, cy as f32];
    Blob {
        label,
        area_px: c.area,
        area_mm2: area_mm2 as f32,
        centroid_px,
        centroid_mm: rays.point_at_mm(centroid_px[0], centroid_px[1], mean_z),
        orientation_rad: orientation as f32,
        tip_px: [(tu / tn) as f32, (tv / tn) as f32],
        tip_mm: tp.map(|v| (v / tn) as f32),
        nearest_mm: if count > 0 { nearest } else { 0 },
        bbox_px: c.bbox,
    }
}
