//! The watertight ray–triangle test the caster uses on every mesh.

use super::*;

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
pub(super) fn intersect_watertight(tri: &Triangle, ray: &Ray) -> f32 {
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
