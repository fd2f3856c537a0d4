//! Moments of a hand's component: centroid (from central moments), area, orientation, and
//! the fingertip, all back-projected to 3D.
//!
//! - centroid `(m10/m00, m01/m00)`, pixels; its 3D point at the component's mean depth;
//! - orientation of the major axis, `½·atan2(2μ11, μ20 − μ02)`, radians from the image's
//!   +x axis toward +y;
//! - area in pixels and in mm² (each pixel `(z/fx)·(z/fy)`);
//! - fingertip: the hand's distal end, by a [`TipCriterion`]: when the segmentation knows
//!   where the hand goes on into its wrist, the point farthest from there (3D); otherwise
//!   the point nearest the touch plane (smallest signed distance). Either way it is refined
//!   as the mean of the pixels within `tip_band_mm` of the best value (its pixel position),
//!   moved along the criterion's gradient to the mean value of the band's nearest half (at
//!   most 4 pixels: the apex of the fingertip's dome, where the band's mean lies up to
//!   10 mm behind it); its 3D point (mm). When fewer than 4 pixels lie within the band (the
//!   best value is a noisy pixel standing out of the rest: with the zcam at 2.5 m one pixel
//!   is 6 mm and the depth scatters by 10 mm after the median), the pixel position is the mean of the
//!   pixels up to the 4th-best value instead, and the 3D point is moved across to it at
//!   the same depth: an order statistic, so that no single pixel decides where the
//!   fingertip is, while its depth still comes from the nearest samples.
//!
//! A region's other end ([`other_end`]) is read the same way, nearest the touch plane
//! among its points within `OTHER_END_MM` of the point farthest from the fingertip: where a
//! track finds its hand when the fingertip was read at the elbow ([`crate::tracks`]).
//!
//! Nearest the plane is the fingertip of a hand pointing at the plane, but not of an open
//! palm facing the camera: a palm tilted back by a few degrees puts its heel nearest, 5–10 cm
//! from the fingertips (a wave). Farthest from the wrist is the fingertip either way: a hand
//! is 17–21 cm from wrist crease to the middle fingertip (ANSUR II 2012, 5th–95th
//! percentiles) and every other point of it is nearer the wrist.

use crate::geometry::{distance2, PixelRays};
use crate::image::{DepthImage, Image};
use crate::label::Component;
use crate::plane::Plane;

/// Rows of a component's box whose smallest distance to the plane is kept (taller boxes'
/// further rows are all visited by the band's pass).
const MAX_ROWS: usize = 1024;

/// Nearest pixels whose mean signed distance is the fingertip's apex.
const TIP_DEPTH_SAMPLES: usize = 4;

/// What the fingertip is the best point of (the smallest value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TipCriterion {
    /// The signed distance to the touch plane, mm.
    NearestPlane,
    /// Minus the 3D distance from the wrist (where the hand goes on into its forearm),
    /// camera frame, mm.
    FarthestFrom([f32; 3]),
    /// The signed distance to the touch plane over the points at least `.1` mm from `.0`
    /// (camera frame, mm); no other point is a fingertip.
    NearestPlaneBeyond([f32; 3], f32),
}

impl TipCriterion {
    /// The criterion's value at `p` (camera frame, mm): smaller is more the fingertip.
    #[inline]
    pub(crate) fn value(&self, touch: &Plane, p: [f32; 3]) -> f32 {
        match *self {
            Self::NearestPlane => touch.signed_distance(p),
            Self::FarthestFrom(w) => -distance2(p, w).sqrt(),
            Self::NearestPlaneBeyond(from, least) if distance2(p, from) >= least * least => {
                touch.signed_distance(p)
            }
            Self::NearestPlaneBeyond(..) => f32::INFINITY,
        }
    }

    /// The criterion without its restriction to some points: the value its fingertip's
    /// apex is read in.
    pub(crate) fn unrestricted(&self) -> Self {
        match *self {
            Self::NearestPlaneBeyond(..) => Self::NearestPlane,
            other => other,
        }
    }

    /// The unit direction at `p` in which the value grows.
    fn gradient(&self, touch: &Plane, p: [f32; 3]) -> [f32; 3] {
        match *self {
            Self::NearestPlane | Self::NearestPlaneBeyond(..) => touch.normal,
            Self::FarthestFrom(w) => {
                let r = distance2(p, w).sqrt().max(1e-3);
                [0, 1, 2].map(|a| (w[a] - p[a]) / r)
            }
        }
    }
}

/// How far from a region's far end its other end's fingertip may lie, mm: the fingers and
/// the distal half of the palm (a hand is 17–21 cm from wrist crease to the middle
/// fingertip, ANSUR II 2012).
const OTHER_END_MM: f32 = 100.0;

/// The fingertip at the other end of blob `b`'s region (component `c`) from its fingertip:
/// nearest the touch plane within `OTHER_END_MM` of the region's point farthest from the
/// fingertip (pixels, camera frame mm; `None` if there is none). See
/// [`crate::tracks::take_other_ends`].
pub fn other_end(
    b: &Blob,
    c: &Component,
    (labels, depth): (&Image<u32>, &DepthImage),
    rays: &PixelRays,
    touch: &Plane,
    tip_band_mm: f32,
) -> Option<([f32; 2], [f32; 3])> {
    let at = |tip| measure(b.label, c, labels, depth, rays, touch, tip, tip_band_mm);
    let far = at(TipCriterion::FarthestFrom(b.tip_mm));
    let span = distance2(far.tip_mm, b.tip_mm).sqrt();
    let least = (span - OTHER_END_MM).max(0.0);
    let end = at(TipCriterion::NearestPlaneBeyond(b.tip_mm, least));
    let finite = end.tip_px.iter().chain(&end.tip_mm).all(|v| v.is_finite());
    finite.then_some((end.tip_px, end.tip_mm))
}

/// Keeps the `N` smallest values seen in `smallest`, in increasing order.
fn insert_smallest<const N: usize>(smallest: &mut [f32; N], v: f32) {
    if v >= smallest[N - 1] {
        return;
    }
    let mut i = N - 1;
    while i > 0 && smallest[i - 1] > v {
        smallest[i] = smallest[i - 1];
        i -= 1;
    }
    smallest[i] = v;
}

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
    /// The segmentation's number for this hand (its mask value).
    pub hand: u8,
    /// The number ([`Blob::hand`]) of the hand found before whose limb this blob is the far
    /// end of (see [`crate::segment::DepthStep::far_end_of`]): at most one of the two is a
    /// hand.
    pub far_end_of: Option<u8>,
    /// The number ([`Blob::hand`]) of the hand found before that this blob is joined to by
    /// a forearm's surface (see [`crate::segment::DepthStep::arm_of`]): at most one of the
    /// two is a hand.
    pub arm_of: Option<u8>,
    /// A hand only where a confirmed track expects it (see
    /// [`crate::segment::DepthStep::weak`]): it starts no track.
    pub weak: bool,
    /// The noise the sensor predicts for the fingertip's depth this frame (σ, mm; 0:
    /// unknown): a raw sample's at its amplitude ([`crate::noise`]) through the median.
    pub tip_noise_mm: f32,
}

/// Measures component `label` (1-based, `c` its statistics), its fingertip by `tip`.
#[allow(clippy::too_many_arguments)]
pub fn measure(
    label: u32,
    c: &Component,
    labels: &Image<u32>,
    depth: &DepthImage,
    rays: &PixelRays,
    touch: &Plane,
    tip: TipCriterion,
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
    // The smallest values of the tip criterion, in order.
    let mut smallest = [f32::INFINITY; TIP_DEPTH_SAMPLES];
    let (mut sum_z, mut count, mut area_mm2) = (0.0f64, 0u32, 0.0f64);
    let mut nearest = u16::MAX;
    let k = rays.mm_per_px(1.0) as f64;
    // Each row's smallest value: the band's pass visits only the rows that reach it.
    let mut row_best = [f32::INFINITY; MAX_ROWS];
    for y in y0..=y1 {
        let (lr, dr) = (&labels.row(y)[x0..=x1], &depth.row(y)[x0..=x1]);
        let mut rb = f32::INFINITY;
        for (i, (&l, &z)) in lr.iter().zip(dr).enumerate() {
            if l != label || z == 0 {
                continue;
            }
            let s = tip.value(touch, rays.point_mm(x0 + i, y, z as f32));
            rb = rb.min(s);
            insert_smallest(&mut smallest, s);
            sum_z += z as f64;
            count += 1;
            area_mm2 += (z as f64 * k) * (z as f64 * k);
            nearest = nearest.min(z);
        }
        best = best.min(rb);
        if let Some(r) = row_best.get_mut(y - y0) {
            *r = rb;
        }
    }
    let mean_z = if count > 0 {
        (sum_z / count as f64) as f32
    } else {
        0.0
    };
    let (mut tu, mut tv, mut tp, mut tn) = (0.0f64, 0.0f64, [0.0f64; 3], 0u32);
    // The band, and the values up to the `TIP_DEPTH_SAMPLES`-th best when it holds fewer.
    let band = best + tip_band_mm;
    let wide = smallest[(TIP_DEPTH_SAMPLES - 1).min((count as usize).saturating_sub(1))];
    let wide = if wide.is_finite() {
        wide.max(band)
    } else {
        band
    };
    let (mut wu, mut wv, mut wn) = (0.0f64, 0.0f64, 0u32);
    for y in y0..=y1 {
        if row_best.get(y - y0).is_some_and(|&r| r > wide) {
            continue;
        }
        let (lr, dr) = (&labels.row(y)[x0..=x1], &depth.row(y)[x0..=x1]);
        for (i, (&l, &z)) in lr.iter().zip(dr).enumerate() {
            if l != label || z == 0 {
                continue;
            }
            let p = rays.point_mm(x0 + i, y, z as f32);
            let v = tip.value(touch, p);
            if v <= wide {
                wu += (x0 + i) as f64;
                wv += y as f64;
                wn += 1;
            }
            if v <= band {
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
    // The band's mean lies behind the fingertip's apex (the band takes in the sides of the
    // fingertip's dome and of the finger): it is moved along the criterion's gradient to
    // the mean value of the band's nearest half, at most `TIP_DEPTH_SAMPLES` pixels (more
    // average the noise, fewer keep to the apex).
    let band_mean = tp.map(|v| (v / tn) as f32);
    let n_near = (tn as usize).div_ceil(2).min(TIP_DEPTH_SAMPLES);
    let apex = smallest[..n_near].iter().sum::<f32>() / n_near as f32;
    let lift = tip.unrestricted().value(touch, band_mean) - apex;
    let up = tip.gradient(touch, band_mean);
    let mut tip_mm = [0, 1, 2].map(|a| band_mean[a] - up[a] * lift);
    let mut tip_px = [(tu / tn) as f32, (tv / tn) as f32];
    if wide > band && wn > 0 {
        tip_px = [(wu / wn as f64) as f32, (wv / wn as f64) as f32];
        tip_mm = rays.point_at_mm(tip_px[0], tip_px[1], tip_mm[2]);
    }
    Blob {
        label,
        area_px: c.area,
        area_mm2: area_mm2 as f32,
        centroid_px,
        centroid_mm: rays.point_at_mm(centroid_px[0], centroid_px[1], mean_z),
        orientation_rad: orientation as f32,
        tip_px,
        tip_mm,
        nearest_mm: if count > 0 { nearest } else { 0 },
        bbox_px: c.bbox,
        hand: c.value,
        far_end_of: None,
        arm_of: None,
        weak: false,
        tip_noise_mm: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use vts_camera::Intrinsics;

    /// A 21 × 21-pixel patch at `z(x, y)` mm (0: none), columns and rows 20–40 of a
    /// 64 × 64 image 44° across: its component, labels, depths and rays.
    fn patch(z: impl Fn(usize, usize) -> u16) -> (Component, Image<u32>, DepthImage, PixelRays) {
        let (w, h) = (64, 64);
        let mut rays = PixelRays::default();
        rays.prepare(&Intrinsics::from_hfov(w as u32, h as u32, 44.0), w, h);
        let (mut labels, mut depth) = (Image::<u32>::new(w, h), DepthImage::new(w, h));
        let mut c = Component {
            bbox: [20, 20, 40, 40],
            value: 1,
            ..Component::default()
        };
        for y in 20..=40 {
            for x in 20..=40 {
                labels.row_mut(y)[x] = 1;
                depth.row_mut(y)[x] = z(x, y);
                c.area += 1;
                (c.sx, c.sy) = (c.sx + x as f64, c.sy + y as f64);
                (c.sxx, c.syy, c.sxy) = (
                    c.sxx + (x * x) as f64,
                    c.syy + (y * y) as f64,
                    c.sxy + (x * y) as f64,
                );
            }
        }
        (c, labels, depth, rays)
    }

    /// A patch's blob, its fingertip nearest the plane z = 500 mm.
    fn nearest_plane(
        (c, labels, depth, rays): &(Component, Image<u32>, DepthImage, PixelRays),
    ) -> Blob {
        let plane = Plane::at_z(500.0);
        let tip = TipCriterion::NearestPlane;
        measure(1, c, labels, depth, rays, &plane, tip, 15.0)
    }

    /// The patch's fingertip nearest the plane z = 500 mm: its pixel and 3D point.
    fn tip_of(z: impl Fn(usize, usize) -> u16) -> ([f32; 2], [f32; 3]) {
        let b = nearest_plane(&patch(z));
        (b.tip_px, b.tip_mm)
    }

    #[test]
    fn the_other_end_of_a_forearm_read_from_its_elbow_is_the_finger_pointing_at_the_plane() {
        // A forearm 7 px (88 mm) broad up the patch: its elbow at the bottom row, 900 mm
        // away, rising to 1000 mm at row 30; the hand above, its finger at (31, 24) 40 mm
        // nearer than the palm. Read from the elbow, the other end is the finger: the
        // region's point farthest from the elbow is the palm's top edge, and the nearest
        // point of all is the elbow itself.
        let limb = |x: usize, y: usize| match (x, y) {
            (28..=34, 30..) => 900 + 10 * (40 - y as u16),
            (30..=32, 23..=25) => 960,
            (28..=34, _) => 1000,
            _ => 0,
        };
        let p = patch(limb);
        let elbow = nearest_plane(&p);
        assert!(
            elbow.tip_px[1] > 39.0,
            "read at the elbow: {:?}",
            elbow.tip_px
        );
        let (c, labels, depth, rays) = &p;
        let plane = Plane::at_z(500.0);
        let (px, mm) = other_end(&elbow, c, (labels, depth), rays, &plane, 15.0).expect("an end");
        assert!(
            (px[0] - 31.0).abs() < 1.1 && (px[1] - 24.0).abs() < 1.1,
            "the finger: {px:?}"
        );
        assert!((mm[2] - 960.0).abs() < 5.0, "at its depth: {mm:?}");
    }

    #[test]
    fn a_single_noisy_pixel_does_not_decide_where_the_fingertip_is() {
        // A slope rising toward x = 40 (5 mm a column nearer), its nearest column the
        // fingertip. One pixel at (22, 30), on the far side, reads 30 mm nearer than anything
        // (noise): within 15 mm of it lies no other pixel, so the position is read up to the
        // 4th-best value, the near column; the depth stays the nearest sample's.
        let slope = |x: usize, _y: usize| 1000 - 5 * x as u16;
        let (px, mm) = tip_of(|x, y| if (x, y) == (22, 30) { 770 } else { slope(x, y) });
        assert!(px[0] > 39.0, "the fingertip is on the near edge: {px:?}");
        assert!((mm[2] - 770.0).abs() < 1.0, "its depth: {mm:?}");
        // Without the noisy pixel the band holds the 4 nearest columns (84 pixels) and the
        // rule does not apply: the mean of columns 37-40.
        let (clean, _) = tip_of(slope);
        assert!(
            (clean[0] - 38.5).abs() < 0.6 && (clean[1] - 30.0).abs() < 0.1,
            "{clean:?}"
        );
    }

    proptest! {
        #[test]
        fn insert_smallest_keeps_the_smallest_in_order(v in prop::collection::vec(-1e4f32..1e4, 0..60)) {
            let mut smallest = [f32::INFINITY; 8];
            for &x in &v {
                insert_smallest(&mut smallest, x);
            }
            let mut sorted = v.clone();
            sorted.sort_by(f32::total_cmp);
            sorted.resize(8.max(sorted.len()), f32::INFINITY);
            prop_assert_eq!(&smallest[..], &sorted[..8]);
        }
    }
}
