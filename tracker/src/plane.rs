//! A touch or hover plane, `n·p = d`, in the camera frame (mm).
//!
//! `n` is the unit normal pointing toward the side the hand comes from: away from the
//! camera for planes in the air before a camera that faces the user (the paper's setup; the
//! simulator's ground truth uses the same convention), toward the camera for planes in
//! front of a surface the camera looks at (a wall, a display, a table top; see
//! `vts calibrate`). The signed distance `n·p − d` is positive on the hand's side and
//! negative once a fingertip has pushed through.

use serde::{Deserialize, Serialize};

use crate::TrackerError;

/// A plane `normal · p = offset_mm`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plane {
    /// Unit normal, pointing toward the side the hand comes from.
    pub normal: [f32; 3],
    /// Offset, mm (± the distance from the camera for a plane perpendicular to the axis:
    /// negative when the normal faces the camera).
    pub offset_mm: f32,
}

impl Plane {
    /// The plane perpendicular to the optical axis at `z_mm`.
    pub fn at_z(z_mm: f32) -> Self {
        Self {
            normal: [0.0, 0.0, 1.0],
            offset_mm: z_mm,
        }
    }

    /// Signed distance of `p` (mm): negative once through.
    #[inline]
    pub fn signed_distance(&self, p: [f32; 3]) -> f32 {
        let n = self.normal;
        n[0] * p[0] + n[1] * p[1] + n[2] * p[2] - self.offset_mm
    }

    /// Whether the normal faces the camera (a touch surface the camera looks at, the hand
    /// coming from the camera's side).
    pub fn faces_camera(&self) -> bool {
        self.normal[2] < 0.0
    }

    /// Where the optical axis meets the plane, mm from the camera.
    pub fn axis_mm(&self) -> f32 {
        self.offset_mm / self.normal[2]
    }

    /// Checks that the plane is in front of the camera and not edge-on to it; `key` names
    /// it.
    pub fn validate(&self, key: &'static str) -> Result<(), TrackerError> {
        let n = self.normal;
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let axis = self.axis_mm();
        if !(len.is_finite()
            && (len - 1.0).abs() < 1e-3
            && n[2].abs() > 0.1
            && axis > 0.0
            && axis <= 1e6)
        {
            return Err(TrackerError::Config {
                key,
                value: format!("normal {:?}, offset {} mm", n, self.offset_mm),
                expected: "a unit normal with |z| > 0.1 (facing away from the camera, or toward \
                     it for a surface the camera looks at) and the plane 0 to 1e6 mm in front \
                     of the camera",
            });
        }
        Ok(())
    }

    /// The least-squares plane through `points` (mm), normal turned away from the camera;
    /// `None` for fewer than three points or points on a line. Solves the 3×3 scatter
    /// matrix's smallest eigenvector (nalgebra).
    pub fn fit(points: &[[f32; 3]]) -> Option<Self> {
        if points.len() < 3 {
            return None;
        }
        let n = points.len() as f64;
        let mut c = nalgebra::Vector3::<f64>::zeros();
        for p in points {
            c += nalgebra::Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64);
        }
        c /= n;
        let mut s = nalgebra::Matrix3::<f64>::zeros();
        for p in points {
            let d = nalgebra::Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64) - c;
            s += d * d.transpose();
        }
        let eig = nalgebra::SymmetricEigen::new(s);
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        // A line (two tiny eigenvalues) has no plane.
        if eig.eigenvalues[order[1]] <= 1e-9 * eig.eigenvalues[order[2]].max(1e-30) {
            return None;
        }
        let mut normal = eig.eigenvectors.column(order[0]).into_owned();
        if normal.z < 0.0 {
            normal = -normal;
        }
        let normal = normal.normalize();
        Some(Self {
            normal: [normal.x as f32, normal.y as f32, normal.z as f32],
            offset_mm: normal.dot(&c) as f32,
        })
    }

    /// This plane moved `mm` toward the camera along its normal.
    pub fn shifted_toward_camera(&self, mm: f32) -> Self {
        let toward = if self.faces_camera() { mm } else { -mm };
        Self {
            normal: self.normal,
            offset_mm: self.offset_mm + toward,
        }
    }

    /// The same plane with its normal reversed (the hand's side swapped).
    pub fn flipped(&self) -> Self {
        Self {
            normal: self.normal.map(|c| -c),
            offset_mm: -self.offset_mm,
        }
    }
}
