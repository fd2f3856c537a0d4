//! `vts calibrate`: the touch planes of a real setup, from a capture of the empty scene.
//!
//! 1. The surface: each pixel's median over the captured frames (noise and flicker out),
//!    back-projected through the intrinsics (radial or z) to camera-frame points, mm;
//!    at most [`MAX_POINTS`] of them, on a regular grid.
//! 2. RANSAC: planes through three points drawn by a fixed-seed generator (the same
//!    capture gives the same planes), scored by the points within `inlier_mm`; the best,
//!    refitted by least squares ([`Plane::fit`]) to its inliers, twice.
//! 3. Refused when the plane does not fit: fewer than [`MIN_INLIER_SHARE`] of the points
//!    within `inlier_mm` of it, or an RMS residual over half of `inlier_mm`.
//! 4. The touch plane `touch_mm` and the hover plane `hover_mm` in front of the surface
//!    (toward the camera), their normals facing the camera (the hand comes from the
//!    camera's side), with the surface-band segmentation
//!    ([`vts_tracker::segment::surface_band`]) keeping samples down to
//!    `max(10 mm, 4 × RMS)` above the surface, so the surface's own noise stays out; written
//!    as a tracker settings file (`--config` of `vts track`, `vts live`) with the fit's
//!    report as comments.
//!
//! The defaults: a finger is 10–20 mm thick and the camera sees its top, so a fingertip
//! resting on the surface measures about 15 mm in front of it; the touch plane at 30 mm
//! is passed by the hysteresis (5 mm) when the finger is within about 10 mm of the surface,
//! the hover plane at 80 mm starts the pointer a little before.

use std::path::Path;

use vts_camera::{DepthFrame, DepthSource, Intrinsics};
use vts_tracker::Plane;

use crate::output::Replace;
use crate::HarnessError;

/// Largest number of points fitted (a regular grid over the image).
pub const MAX_POINTS: usize = 20_000;

/// Least share of the points within `inlier_mm` of the surface for it to count as fitted.
pub const MIN_INLIER_SHARE: f64 = 0.3;

/// Samples this near the surface are left out of the hand band at least, mm (more when
/// the surface's noise is larger: 4 × its RMS).
pub const SURFACE_CLEARANCE_MM: f32 = 10.0;

/// RANSAC draws.
const DRAWS: usize = 400;

/// How the planes are placed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrateOptions {
    /// Frames captured (their per-pixel median is the surface).
    pub frames: usize,
    /// The touch plane's distance in front of the surface, mm.
    pub touch_mm: f32,
    /// The hover plane's distance in front of the surface, mm (more than `touch_mm`).
    pub hover_mm: f32,
    /// Largest distance of a point from the surface to count as on it, mm.
    pub inlier_mm: f32,
    /// The part of the image the surface fills, `[x, y, width, height]` pixels (`None`:
    /// the whole image).
    pub roi: Option<[u32; 4]>,
}

impl Default for CalibrateOptions {
    fn default() -> Self {
        Self {
            frames: 10,
            touch_mm: 30.0,
            hover_mm: 80.0,
            inlier_mm: 10.0,
            roi: None,
        }
    }
}

/// What a calibration found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// The surface, its normal facing the camera.
    pub surface: Plane,
    /// How far beyond the touch plane (toward the surface) the band keeps samples, mm.
    pub band_below_mm: f32,
    /// How near the surface samples stay out of the band, mm.
    pub clearance_mm: f32,
    /// The touch plane (nearer the surface).
    pub touch: Plane,
    /// The hover plane.
    pub hover: Plane,
    /// Points fitted, and how many lie within `inlier_mm` of the surface.
    pub points: usize,
    /// Points on the surface.
    pub inliers: usize,
    /// RMS distance of the inliers from the surface, mm.
    pub rms_mm: f32,
    /// Angle between the surface's normal and the optical axis, degrees.
    pub tilt_deg: f32,
    /// Frames used.
    pub frames: usize,
}

/// The per-pixel median of `frames` back-projected, mm, on a grid of at most
/// [`MAX_POINTS`] pixels of `roi` (`[x, y, width, height]`, clipped to the image; `None`:
/// all of it); pixels valid in fewer than half the frames are left out.
pub fn surface_points(
    frames: &[DepthFrame],
    k: &Intrinsics,
    roi: Option<[u32; 4]>,
) -> Vec<[f32; 3]> {
    let Some(first) = frames.first() else {
        return Vec::new();
    };
    let (w, h) = (first.width() as usize, first.height() as usize);
    let [x0, y0, rw, rh] = roi.map_or([0, 0, w, h], |r| r.map(|v| v as usize));
    let (x1, y1) = ((x0 + rw).min(w), (y0 + rh).min(h));
    let area = x1.saturating_sub(x0) * y1.saturating_sub(y0);
    let step = (area as f64 / MAX_POINTS as f64).sqrt().ceil().max(1.0) as usize;
    let mut samples = Vec::with_capacity(frames.len());
    let mut points = Vec::new();
    for y in (y0..y1).step_by(step) {
        for x in (x0..x1).step_by(step) {
            samples.clear();
            samples.extend(frames.iter().filter_map(|f| f.metres(x as u32, y as u32)));
            if samples.len() * 2 < frames.len() || samples.is_empty() {
                continue;
            }
            samples.sort_by(f32::total_cmp);
            let d = samples[samples.len() / 2];
            let p = k.point_from_depth(x as f32, y as f32, d, first.kind());
            points.push(p.map(|c| c * 1000.0));
        }
    }
    points
}

/// SplitMix64: a small fixed-seed generator, so a capture always gives the same planes.
fn next(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn within(points: &[[f32; 3]], plane: &Plane, mm: f32) -> Vec<[f32; 3]> {
    points
        .iter()
        .copied()
        .filter(|p| plane.signed_distance(*p).abs() <= mm)
        .collect()
}

/// The surface through `points` (mm): RANSAC, then least squares on its inliers. Returns
/// the plane, its inliers and their RMS distance; `None` without three points off a line.
pub fn fit_surface(points: &[[f32; 3]], inlier_mm: f32) -> Option<(Plane, usize, f32)> {
    if points.len() < 3 {
        return None;
    }
    let mut state = 0x5EED_u64;
    let mut best: Option<(Plane, usize)> = None;
    for _ in 0..DRAWS {
        let pick = |s: &mut u64| points[(next(s) % points.len() as u64) as usize];
        let three = [pick(&mut state), pick(&mut state), pick(&mut state)];
        let Some(plane) = Plane::fit(&three) else {
            continue;
        };
        let n = points
            .iter()
            .filter(|p| plane.signed_distance(**p).abs() <= inlier_mm)
            .count();
        if best.is_none_or(|(_, m)| n > m) {
            best = Some((plane, n));
        }
    }
    let (mut plane, _) = best?;
    for _ in 0..2 {
        plane = Plane::fit(&within(points, &plane, inlier_mm))?;
    }
    let inliers = within(points, &plane, inlier_mm);
    let ss: f64 = inliers
        .iter()
        .map(|p| (plane.signed_distance(*p) as f64).powi(2))
        .sum();
    let rms = (ss / inliers.len().max(1) as f64).sqrt() as f32;
    Some((plane, inliers.len(), rms))
}

/// Calibrates from the next `opts.frames` frames of `source`.
pub fn calibrate(
    source: &mut dyn DepthSource,
    opts: &CalibrateOptions,
) -> Result<Calibration, HarnessError> {
    let bad = |what: &'static str, value: String, message: &str| HarnessError::Usage {
        what,
        value,
        message: message.into(),
    };
    if opts.frames == 0 {
        return Err(bad("--frames", "0".into(), "expected at least 1 frame"));
    }
    let positive = |v: f32| v.is_finite() && v > 0.0;
    if !(positive(opts.touch_mm) && positive(opts.hover_mm) && opts.hover_mm > opts.touch_mm) {
        return Err(bad(
            "--touch-mm / --hover-mm",
            format!("{} / {}", opts.touch_mm, opts.hover_mm),
            "expected 0 < touch < hover, mm in front of the surface",
        ));
    }
    if !positive(opts.inlier_mm) {
        return Err(bad(
            "--inlier-mm",
            opts.inlier_mm.to_string(),
            "expected > 0 mm",
        ));
    }
    let k = source.info().intrinsics;
    let mut frames = Vec::with_capacity(opts.frames);
    while frames.len() < opts.frames {
        match source.next_frame()? {
            Some(f) => frames.push(f),
            None => break,
        }
    }
    let points = surface_points(&frames, &k, opts.roi);
    let refuse = |message: String| HarnessError::Calibration { message };
    let Some((surface, inliers, rms_mm)) = fit_surface(&points, opts.inlier_mm) else {
        return Err(refuse(format!(
            "{} valid points in {} frames: no plane through them; expected an empty \
             surface (a wall, a display, a table top) filling much of the view",
            points.len(),
            frames.len()
        )));
    };
    let share = inliers as f64 / points.len() as f64;
    if share < MIN_INLIER_SHARE || rms_mm > 0.5 * opts.inlier_mm {
        return Err(refuse(format!(
            "the best plane holds {:.0} % of {} points within {} mm (RMS {rms_mm:.1} mm); \
             expected at least {:.0} % and an RMS under {} mm: clear the surface, or point \
             the camera at it",
            100.0 * share,
            points.len(),
            opts.inlier_mm,
            100.0 * MIN_INLIER_SHARE,
            0.5 * opts.inlier_mm
        )));
    }
    // The hand comes from the camera's side: the planes' normals face the camera.
    let surface = surface.flipped();
    let tilt_deg = surface.normal[2].abs().min(1.0).acos().to_degrees();
    let clearance = (4.0 * rms_mm).max(SURFACE_CLEARANCE_MM);
    let band_below_mm = opts.touch_mm - clearance;
    // The fingertip must pass the touch plane by the hysteresis while inside the band:
    // room for twice the tracker's default.
    let min_below = 2.0 * vts_tracker::touch::TouchConfig::default().hysteresis_mm;
    if band_below_mm < min_below {
        return Err(bad(
            "--touch-mm",
            opts.touch_mm.to_string(),
            &format!(
                "the surface's noise (RMS {rms_mm:.1} mm) keeps samples within \
                 {clearance:.0} mm of it out, so a touch plane {} mm in front leaves a \
                 fingertip less than {min_below} mm to pass it: expected at least {} mm",
                opts.touch_mm,
                clearance + min_below
            ),
        ));
    }
    Ok(Calibration {
        surface,
        band_below_mm,
        clearance_mm: clearance,
        touch: surface.shifted_toward_camera(opts.touch_mm),
        hover: surface.shifted_toward_camera(opts.hover_mm),
        points: points.len(),
        inliers,
        rms_mm,
        tilt_deg,
        frames: frames.len(),
    })
}

/// The calibration as a tracker settings file: the two planes, the fit as comments.
pub fn settings_toml(c: &Calibration, from: &str) -> String {
    let plane = |name: &str, p: &Plane| {
        let [x, y, z] = p.normal;
        format!(
            "[touch.{name}]\nnormal = [{x:.6}, {y:.6}, {z:.6}]\noffset_mm = {:.2}\n",
            p.offset_mm
        )
    };
    let [x, y, z] = c.surface.normal;
    format!(
        "# vts calibrate: touch planes from {from}\n\
         # surface: normal ({x:.4}, {y:.4}, {z:.4}) facing the camera, {:.1} mm from it \
         along the normal, tilted {:.1}° from the optical axis\n\
         # fit: {} of {} points within the inlier distance, RMS {:.2} mm, over {} frames\n\
         # use with: vts track REC --config THIS, vts live --config THIS\n\n\
         # The hand comes from the camera's side: it is what lies just in front of the surface.\n\
         segmentation = \"surface_band\"\n\n\
         [surface_band]\n\
         # Samples nearer the surface than {:.1} mm (its noise) stay out.\n\
         below_mm = {:.2}\n\n{}\n{}",
        -c.surface.offset_mm,
        c.tilt_deg,
        c.inliers,
        c.points,
        c.rms_mm,
        c.frames,
        c.clearance_mm,
        c.band_below_mm,
        plane("hover", &c.hover),
        plane("touch", &c.touch),
    )
}

/// The first bytes of a settings file `vts calibrate` wrote.
pub fn is_calibration(head: &[u8]) -> bool {
    head.starts_with(b"# vts calibrate:")
}

/// Writes `c` to `out` whole (never over a file vts did not write, unless `replace`).
pub fn write_settings(
    out: &Path,
    c: &Calibration,
    from: &str,
    replace: Replace,
) -> Result<(), HarnessError> {
    let text = settings_toml(c, from);
    vts_camera::output::write_output_file(out, replace, is_calibration, |tmp| {
        std::fs::write(tmp, &text).map_err(|source| HarnessError::Io {
            path: out.into(),
            source,
        })
    })
}
