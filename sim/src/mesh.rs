//! Triangle meshes and the procedural shapes the bodies and rooms are built from.
//!
//! Units are metres. Every generator returns a closed mesh with shared vertices (no
//! cracks between neighbouring triangles) and outward counter-clockwise winding.

use glam::{Affine3A, Vec3};

/// An indexed triangle mesh.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions, metres.
    pub positions: Vec<Vec3>,
    /// Triangles as indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
}

/// Longitude direction for a generator's ring: (cos, sin) at `j` of `n`.
fn ring_dir(j: usize, n: usize) -> (f32, f32) {
    let a = std::f32::consts::TAU * j as f32 / n as f32;
    (a.cos(), a.sin())
}

impl Mesh {
    /// Triangulates vertices laid out as: bottom pole, `rings` rings of `segments` vertices
    /// (bottom to top, in the order the generators emit them), top pole; outward winding.
    fn stitch_rings(&mut self, rings: usize, segments: usize) {
        let top = (self.positions.len() - 1) as u32;
        let idx = |ring: usize, j: usize| 1 + (ring * segments + j % segments) as u32;
        for j in 0..segments {
            self.triangles.push([0, idx(0, j + 1), idx(0, j)]);
        }
        for ring in 0..rings - 1 {
            for j in 0..segments {
                let (a, b) = (idx(ring, j), idx(ring, j + 1));
                let (c, d) = (idx(ring + 1, j), idx(ring + 1, j + 1));
                self.triangles.push([a, b, d]);
                self.triangles.push([a, d, c]);
            }
        }
        for j in 0..segments {
            self.triangles
                .push([top, idx(rings - 1, j), idx(rings - 1, j + 1)]);
        }
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The three corners of triangle `i`.
    pub fn triangle(&self, i: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[i];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// Appends `other` (its indices shifted).
    pub fn append(&mut self, other: &Mesh) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
    }

    /// This mesh with every vertex mapped by `m`.
    pub fn transformed(&self, m: Affine3A) -> Mesh {
        Mesh {
            positions: self
                .positions
                .iter()
                .map(|&p| m.transform_point3(p))
                .collect(),
            triangles: self.triangles.clone(),
        }
    }

    /// Axis-aligned bounds `(min, max)`; `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))),
        )
    }

    /// A surface of revolution about the +Y axis. `profile` lists `(y, radius)` from the
    /// bottom pole to the top pole; the first and last radii must be 0 (the poles).
    /// `sx`, `sz` scale the cross-section along x and z (1, 1 for a round one).
    pub fn revolve(profile: &[(f32, f32)], segments: usize, sx: f32, sz: f32) -> Mesh {
        let segments = segments.max(3);
        let n = profile.len();
        debug_assert!(n >= 3);
        let mut m = Mesh::default();
        m.positions.push(Vec3::new(0.0, profile[0].0, 0.0));
        for &(y, r) in &profile[1..n - 1] {
            for j in 0..segments {
                let (c, s) = ring_dir(j, segments);
                m.positions.push(Vec3::new(r * c * sx, y, -r * s * sz));
            }
        }
        m.positions.push(Vec3::new(0.0, profile[n - 1].0, 0.0));
        m.stitch_rings(n - 2, segments);
        m
    }

    /// A capsule along +Y from y = 0 to y = `length`, radius `r0` at the bottom and `r1` at
    /// the top, each end closed by a hemisphere (so it spans y = −r0 … length + r1).
    pub fn capsule(length: f32, r0: f32, r1: f32, segments: usize, cap_rings: usize) -> Mesh {
        Self::capsule_scaled(length, r0, r1, segments, cap_rings, 1.0, 1.0)
    }

    /// [`Mesh::capsule`] with its cross-section scaled by `sx`, `sz` (a flattened limb).
    pub fn capsule_scaled(
        length: f32,
        r0: f32,
        r1: f32,
        segments: usize,
        cap_rings: usize,
        sx: f32,
        sz: f32,
    ) -> Mesh {
        let cap_rings = cap_rings.max(2);
        let mut profile = Vec::with_capacity(2 * cap_rings + 2);
        for i in 0..=cap_rings {
            let a = -std::f32::consts::FRAC_PI_2 * (1.0 - i as f32 / cap_rings as f32);
            profile.push((r0 * a.sin(), r0 * a.cos()));
        }
        for i in 0..=cap_rings {
            let a = std::f32::consts::FRAC_PI_2 * i as f32 / cap_rings as f32;
            profile.push((length + r1 * a.sin(), r1 * a.cos()));
        }
        profile[0].1 = 0.0;
        if let Some(last) = profile.last_mut() {
            last.1 = 0.0;
        }
        Self::revolve(&profile, segments, sx, sz)
    }

    /// A superellipsoid centred at the origin with half extents `half`, its poles on ±Y.
    /// `e_lat` and `e_lon` are the shape exponents: 1 gives an ellipsoid, smaller values
    /// a box with rounded edges.
    pub fn superellipsoid(
        half: Vec3,
        e_lat: f32,
        e_lon: f32,
        segments: usize,
        rings: usize,
    ) -> Mesh {
        let f = |c: f32, e: f32| c.signum() * c.abs().powf(e);
        let rings = rings.max(3);
        let mut profile_y = Vec::with_capacity(rings + 1);
        for i in 0..=rings {
            let eta = -std::f32::consts::FRAC_PI_2 + std::f32::consts::PI * i as f32 / rings as f32;
            profile_y.push((f(eta.sin(), e_lat) * half.y, f(eta.cos(), e_lat)));
        }
        let segments = segments.max(3);
        let mut m = Mesh::default();
        m.positions.push(Vec3::new(0.0, -half.y, 0.0));
        for &(y, rc) in &profile_y[1..rings] {
            for j in 0..segments {
                let (c, s) = ring_dir(j, segments);
                m.positions.push(Vec3::new(
                    half.x * rc * f(c, e_lon),
                    y,
                    -half.z * rc * f(s, e_lon),
                ));
            }
        }
        m.positions.push(Vec3::new(0.0, half.y, 0.0));
        m.stitch_rings(rings - 1, segments);
        m
    }

    /// An axis-aligned box centred at the origin with half extents `half` (12 triangles).
    pub fn cuboid(half: Vec3) -> Mesh {
        let mut m = Mesh::default();
        for i in 0..8u32 {
            let s = |bit: u32| if i & bit != 0 { 1.0 } else { -1.0 };
            m.positions
                .push(Vec3::new(s(1) * half.x, s(2) * half.y, s(4) * half.z));
        }
        // Faces as quads (outward, counter-clockwise).
        let quads: [[u32; 4]; 6] = [
            [0, 4, 6, 2], // -x
            [1, 3, 7, 5], // +x
            [0, 1, 5, 4], // -y
            [2, 6, 7, 3], // +y
            [0, 2, 3, 1], // -z
            [4, 5, 7, 6], // +z
        ];
        for [a, b, c, d] in quads {
            m.triangles.push([a, b, c]);
            m.triangles.push([a, c, d]);
        }
        m
    }

    /// A rectangle (two triangles) with corner `origin` spanned by edges `u` and `v`.
    pub fn quad(origin: Vec3, u: Vec3, v: Vec3) -> Mesh {
        Mesh {
            positions: vec![origin, origin + u, origin + u + v, origin + v],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        }
    }

    /// An icosphere-like UV sphere of radius `r` centred at the origin.
    pub fn sphere(r: f32, segments: usize, rings: usize) -> Mesh {
        Self::superellipsoid(Vec3::splat(r), 1.0, 1.0, segments, rings)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    /// Every edge of a closed mesh is shared by exactly two triangles, once in each direction.
    fn assert_closed(m: &Mesh) {
        let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
        for t in &m.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *edges.entry((a.min(b), a.max(b))).or_default() += if a < b { 1 } else { -1 };
            }
        }
        assert!(
            edges.values().all(|&v| v == 0),
            "open or inconsistently wound mesh"
        );
    }

    /// Signed volume by the divergence theorem; positive for outward winding.
    fn volume(m: &Mesh) -> f32 {
        (0..m.triangle_count())
            .map(|i| {
                let [a, b, c] = m.triangle(i);
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    #[test]
    fn generators_are_closed_outward_and_of_the_right_size() {
        let pi = std::f32::consts::PI;
        let cap = Mesh::capsule(0.1, 0.02, 0.02, 48, 12);
        assert_closed(&cap);
        let exact = pi * 0.02f32.powi(2) * 0.1 + 4.0 / 3.0 * pi * 0.02f32.powi(3);
        assert!(
            (volume(&cap) - exact).abs() / exact < 0.02,
            "{} vs {exact}",
            volume(&cap)
        );
        let (lo, hi) = cap.bounds().expect("bounds");
        assert!((lo.y + 0.02).abs() < 1e-6 && (hi.y - 0.12).abs() < 1e-6);

        let s = Mesh::sphere(0.5, 64, 32);
        assert_closed(&s);
        let exact = 4.0 / 3.0 * pi * 0.125;
        assert!((volume(&s) - exact).abs() / exact < 0.01);

        let b = Mesh::cuboid(Vec3::new(0.5, 1.0, 1.5));
        assert_closed(&b);
        assert!((volume(&b) - 6.0).abs() < 1e-5);

        let boxy = Mesh::superellipsoid(Vec3::new(0.2, 0.3, 0.1), 0.3, 0.3, 32, 16);
        assert_closed(&boxy);
        let v = volume(&boxy);
        assert!(v > 0.8 * 0.4 * 0.6 * 0.2 && v < 0.4 * 0.6 * 0.2, "{v}");
    }
}
