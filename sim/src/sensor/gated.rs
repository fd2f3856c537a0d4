//! Range-gated measurement (the Zcam's principle): a light pulse and two gates.
//!
//! The window [near, far] of the profile maps onto the pulse's delay. A return from
//! distance d with charge `a` (see [`super::radiometry`]) falls into the two gates as
//!
//! ```text
//! f = (d − near) / (far − near)      Q1 = a·(1 − f),  Q2 = a·f          (0 ≤ f ≤ 1)
//! d < near: all in the first gate (Q1 = a), so it reads as `near` (clipped);
//! d > far:  after both gates (no charge), so the pixel reads nothing.
//! ```
//!
//! Each gate also collects ambient light and dark current `E`, measured in a background
//! frame and subtracted, so a gate's noise variance is `Q + 2E`. Depth is
//! `d = near + (far − near) · Q2 / (Q1 + Q2)`, and its predicted σ from error propagation is
//! `(far − near) · √(Q1²·var Q2 + Q2²·var Q1) / (Q1 + Q2)²`. Several rays per pixel add
//! their charges, so a pixel on a silhouette reads a mixture.

use vts_camera::{DepthEncoding, SensorProfile};
use wide::{f32x8, i32x8};

use super::{encode_distance, flags, PixelRays, PixelResult, Radiometry, AMPLITUDE_UNIT_E};

/// The near and far edge of the gate window, metres.
fn window(profile: &SensorProfile) -> (f32, f32) {
    match profile.encoding {
        DepthEncoding::Codes8 { window } => (window.near_m, window.far_m),
        DepthEncoding::Unit16 { .. } => (profile.min_range_m, profile.max_range_m),
    }
}

/// The charges one pixel's rays leave in the two gates, before noise.
struct Charges {
    q1: f32,
    q2: f32,
    /// Background (ambient and dark) per gate, electrons.
    e: f32,
    /// Some ray returned.
    any: bool,
    /// Some ray returned from beyond the window.
    beyond: bool,
}

#[inline(always)]
fn charges(rays: &PixelRays, rad: &Radiometry, near: f32, span: f32) -> Charges {
    let spp = rays.hits.len();
    let mut c = Charges {
        q1: 0.0,
        q2: 0.0,
        e: 0.0,
        any: false,
        beyond: false,
    };
    for (k, h) in rays.hits.iter().enumerate() {
        match h {
            Some(h) => {
                c.any = true;
                let (_, albedo, a) = rays.ray_return(k, h, spp, rad);
                c.e += (rad.ambient_e * albedo + rad.dark_e) / spp as f32;
                let f = (h.distance - near) / span;
                if f < 0.0 {
                    c.q1 += a;
                } else if f <= 1.0 {
                    c.q1 += a * (1.0 - f);
                    c.q2 += a * f;
                } else {
                    c.beyond = true;
                }
            }
            None => c.e += rad.dark_e / spp as f32,
        }
    }
    c
}

/// One pixel, straight from the formulas above: the definition that [`measure_row`] must
/// reproduce exactly. `noise` is the pixel's pair of standard normal draws (one per gate).
pub(super) fn measure_pixel(
    profile: &SensorProfile,
    rad: &Radiometry,
    rays: &PixelRays,
    noise: [f32; 2],
) -> PixelResult {
    let (near, far) = window(profile);
    let span = far - near;
    let Charges {
        q1,
        q2,
        e,
        any,
        beyond,
    } = charges(rays, rad, near, span);
    let spp = rays.hits.len();
    let mut out = PixelResult::default();
    if rays.mixed() {
        out.flags |= flags::MIXED;
    }
    if !any {
        out.flags |= flags::INVALID;
        return out;
    }
    if q1 + e > rad.full_well_e || q2 + e > rad.full_well_e {
        out.flags |= flags::SATURATED;
        return out;
    }
    let (v1, v2) = (q1 + 2.0 * e, q2 + 2.0 * e);
    let m1 = q1 + v1.sqrt() * noise[0];
    let m2 = q2 + v2.sqrt() * noise[1];
    let s = m1 + m2;
    out.amplitude_e = s.max(0.0);
    if s < rad.min_amplitude_e {
        out.flags |= if beyond {
            flags::INVALID | flags::OUTSIDE
        } else {
            flags::INVALID
        };
        return out;
    }
    let d = near + span * (m2 / s).clamp(0.0, 1.0);
    let total = q1 + q2;
    out.sigma_m = span * (q1 * q1 * v2 + q2 * q2 * v1).sqrt() / (total * total).max(1e-6);
    let (raw, f) = encode_distance(profile, rays.grid, rays.first_ray + spp / 2, d);
    out.raw = raw;
    out.flags |= f;
    if raw == 0 {
        out.sigma_m = 0.0;
    }
    out
}

/// Scratch of a row, in row-long runs: first the noise, two standard normal draws a pixel
/// (the first gate's for the whole row, then the second's), filled by the caller for both
/// [`measure_row`] and [`measure_pixel`]; then [`measure_row`]'s own: the charges Q1, Q2,
/// the background E, the pixel's [`State`] and its mixed flag, and one spare.
pub(super) const ROW_RUNS: usize = 8;

/// What [`measure_row`] reads of one row besides the scratch and the outputs.
pub(super) struct RowInputs<'a> {
    /// The row's rays: `spp` per pixel.
    pub hits: &'a [Option<crate::raycast::Hit>],
    /// Index of the row's first ray in the grid.
    pub first_ray: usize,
    pub spp: usize,
    pub grid: &'a crate::raycast::RayGrid,
    pub albedo: &'a [f32],
    pub falloff: &'a [f32],
    /// Per pixel of the row: z of its centre ray's unit direction (radial → z).
    pub centre_z: &'a [f32],
}

/// A pixel's outcome after its charges, as a lane value (f32, so the vector passes can
/// compare it directly).
#[derive(Clone, Copy)]
enum State {
    /// Charges to measure.
    Measure = 0,
    /// No ray returned.
    NoReturn = 1,
    /// A gate is over the full well.
    Saturated = 2,
    /// Charges to measure, and some ray returned from beyond the window.
    MeasureBeyond = 3,
}

impl State {
    fn lane(self) -> f32 {
        self as u8 as f32
    }
}

/// [`measure_pixel`] over one row, in two passes: first each pixel's charges and early
/// outcome (no return, saturation); then the noise, depth, σ and encoding with no
/// data-dependent branch, [`LANES`] pixels at a time. Gives exactly [`measure_pixel`]'s
/// results (checked by a proptest in `sensor`). `scratch` holds [`ROW_RUNS`] runs of the
/// row's width, the noise filled.
#[allow(clippy::too_many_arguments)]
pub(super) fn measure_row(
    profile: &SensorProfile,
    rad: &Radiometry,
    row: &RowInputs,
    scratch: &mut [f32],
    raw: &mut [u16],
    amplitude: &mut [u16],
    sigma: &mut [f32],
    flags_out: &mut [u8],
) {
    let w = raw.len();
    let (n1, rest) = scratch.split_at_mut(w);
    let (n2, rest) = rest.split_at_mut(w);
    let (q1, rest) = rest.split_at_mut(w);
    let (q2, rest) = rest.split_at_mut(w);
    let (e, rest) = rest.split_at_mut(w);
    let (state, rest) = rest.split_at_mut(w);
    let (mixed, spare) = rest.split_at_mut(w);
    let mut runs = Runs {
        q1,
        q2,
        e,
        n1,
        n2,
        state,
        mixed,
        spare,
    };
    // A constant ray count lets the per-ray divisions by it fold away.
    match row.spp {
        1 => gather_one_ray(profile, rad, row, &mut runs),
        4 => gather(profile, rad, row, 4, &mut runs),
        n => gather(profile, rad, row, n, &mut runs),
    }
    finish(profile, rad, row, &runs, raw, amplitude, sigma, flags_out);
}

/// One row's runs of [`measure_row`]'s scratch.
struct Runs<'a> {
    q1: &'a mut [f32],
    q2: &'a mut [f32],
    e: &'a mut [f32],
    /// The row's noise: standard normal draws for the first and the second gate.
    n1: &'a [f32],
    n2: &'a [f32],
    /// [`State`] lane values.
    state: &'a mut [f32],
    /// [`flags::MIXED`] or 0.
    mixed: &'a mut [f32],
    /// Room for one more input of the first pass.
    spare: &'a mut [f32],
}

/// First pass for several rays a pixel, one pixel at a time.
#[inline(always)]
fn gather(profile: &SensorProfile, rad: &Radiometry, row: &RowInputs, spp: usize, runs: &mut Runs) {
    let (near, far) = window(profile);
    let span = far - near;
    for (x, hits) in row.hits.chunks_exact(spp).enumerate().take(runs.q1.len()) {
        let rays = PixelRays {
            hits,
            first_ray: row.first_ray + x * spp,
            grid: row.grid,
            albedo: row.albedo,
            falloff: row.falloff,
            phase_hits: None,
            multipath: None,
        };
        let c = charges(&rays, rad, near, span);
        runs.mixed[x] = if rays.mixed() {
            flags::MIXED as f32
        } else {
            0.0
        };
        runs.state[x] = if !c.any {
            State::NoReturn
        } else if c.q1 + c.e > rad.full_well_e || c.q2 + c.e > rad.full_well_e {
            State::Saturated
        } else if c.beyond {
            State::MeasureBeyond
        } else {
            State::Measure
        }
        .lane();
        (runs.q1[x], runs.q2[x], runs.e[x]) = (c.q1, c.q2, c.e);
    }
}

/// First pass for one ray a pixel (never mixed), the charges [`LANES`] pixels at a time:
/// first each pixel's distance, albedo, incidence cosine and falloff into the runs (a pixel
/// with no return as albedo 0 at the near edge, which leaves only the dark current), then
/// the charges and outcomes in place.
fn gather_one_ray(profile: &SensorProfile, rad: &Radiometry, row: &RowInputs, runs: &mut Runs) {
    let w = runs.q1.len();
    let (near, far) = window(profile);
    let span = far - near;
    // Inputs, parked in the runs they will be replaced by (the falloff in the spare, and
    // whether the ray returned in the state).
    let (dist, alb, cos) = (&mut *runs.q1, &mut *runs.q2, &mut *runs.e);
    let (fall, ret) = (&mut *runs.spare, &mut *runs.state);
    for (x, h) in row.hits.iter().enumerate().take(w) {
        let ray = row.first_ray + x;
        (dist[x], alb[x], cos[x], fall[x], ret[x]) = match h {
            Some(h) => (
                h.distance,
                row.albedo.get(h.object as usize).copied().unwrap_or(0.5),
                -h.normal.dot(row.grid.dir(ray)),
                row.falloff.get(ray).copied().unwrap_or(0.0),
                1.0,
            ),
            None => (near, 0.0, 0.0, 0.0, 0.0),
        };
    }
    runs.mixed.fill(0.0);
    let splat = f32x8::splat;
    for x0 in (0..w).step_by(LANES) {
        let (d, albedo) = (lanes(runs.q1, x0), lanes(runs.q2, x0));
        let (c, falloff) = (lanes(runs.e, x0), lanes(runs.spare, x0));
        let returned = lanes(runs.state, x0).simd_eq(splat(1.0));
        // `Radiometry::amplitude` and `charges`, in their order of operations.
        let r2 = (d * d).max(splat(1e-6));
        let a = splat(rad.signal_at_1m_e) * albedo * c.max(splat(0.0)) / r2 * falloff;
        let e = splat(0.0) + (splat(rad.ambient_e) * albedo + splat(rad.dark_e));
        let f = (d - splat(near)) / splat(span);
        let before = f.simd_lt(splat(0.0));
        let inside = f.simd_le(splat(1.0)) & !before;
        let q1 = before.select(
            a,
            inside.select(splat(0.0) + a * (splat(1.0) - f), splat(0.0)),
        );
        let q2 = inside.select(splat(0.0) + a * f, splat(0.0));
        let full = splat(rad.full_well_e);
        let saturated = (q1 + e).simd_gt(full) | (q2 + e).simd_gt(full);
        let beyond = !(before | inside);
        let state = returned.select(
            saturated.select(
                splat(State::Saturated.lane()),
                beyond.select(
                    splat(State::MeasureBeyond.lane()),
                    splat(State::Measure.lane()),
                ),
            ),
            splat(State::NoReturn.lane()),
        );
        store(q1, runs.q1, x0);
        store(q2, runs.q2, x0);
        store(e, runs.e, x0);
        store(state, runs.state, x0);
    }
}

/// Stores `v` at `out[x0..]`, as many lanes as fit.
#[inline(always)]
fn store(v: f32x8, out: &mut [f32], x0: usize) {
    let v = v.to_array();
    match out.get_mut(x0..x0 + LANES) {
        Some(group) => group.copy_from_slice(&v),
        None => {
            let n = out.len().saturating_sub(x0);
            out[x0..].copy_from_slice(&v[..n]);
        }
    }
}

/// `v[x0..]`'s first [`LANES`] values, zero-padded.
#[inline(always)]
fn lanes(v: &[f32], x0: usize) -> f32x8 {
    // A whole group loads directly; a copy into a stack array would stall the load.
    if let Some(group) = v
        .get(x0..x0 + LANES)
        .and_then(|g| <[f32; LANES]>::try_from(g).ok())
    {
        return f32x8::from(group);
    }
    let mut a = [0.0f32; LANES];
    let n = v.len().saturating_sub(x0).min(LANES);
    a[..n].copy_from_slice(&v[x0..x0 + n]);
    f32x8::from(a)
}

/// Lanes of the vector passes.
const LANES: usize = 8;

/// Second pass, [`LANES`] pixels at a time: noisy charges, depth, σ, amplitude, the code
/// (8-bit codes in the lanes; 16-bit units through [`encode_distance`]) and the flags, kept
/// by the first pass's [`State`]. The last, partial group runs on zero-padded copies.
#[allow(clippy::too_many_arguments)]
fn finish(
    profile: &SensorProfile,
    rad: &Radiometry,
    row: &RowInputs,
    runs: &Runs,
    raw: &mut [u16],
    amplitude: &mut [u16],
    sigma: &mut [f32],
    flags_out: &mut [u8],
) {
    let w = raw.len();
    let (near, far) = window(profile);
    let span = far - near;
    let codes8 = match profile.encoding {
        DepthEncoding::Codes8 { window } => Some(window),
        DepthEncoding::Unit16 { .. } => None,
    };
    let kind_z = profile.kind == vts_camera::DepthKind::Z;
    let (win_near, win_far, step) =
        codes8.map_or((0.0, 0.0, 1.0), |c| (c.near_m, c.far_m, c.step_m()));
    let splat = f32x8::splat;
    let zero = splat(0.0);
    let lane = |s: State| splat(s.lane());
    let flag = |f: u8| splat(f as f32);
    for x0 in (0..w).step_by(LANES) {
        let (q1, q2, e) = (lanes(runs.q1, x0), lanes(runs.q2, x0), lanes(runs.e, x0));
        let (n1, n2) = (lanes(runs.n1, x0), lanes(runs.n2, x0));
        let (v1, v2) = (q1 + splat(2.0) * e, q2 + splat(2.0) * e);
        let m1 = q1 + v1.sqrt() * n1;
        let m2 = q2 + v2.sqrt() * n2;
        let s = m1 + m2;
        // `f32::clamp` keeps a NaN (0/0), and so must this.
        let ratio = m2 / s;
        let ratio = ratio
            .is_nan()
            .select(ratio, ratio.max(zero).min(splat(1.0)));
        let d = splat(near) + splat(span) * ratio;
        let total = q1 + q2;
        let sd =
            splat(span) * (q1 * q1 * v2 + q2 * q2 * v1).sqrt() / (total * total).max(splat(1e-6));
        let n = LANES.min(w - x0);
        let code = match codes8 {
            // `encode_distance` with `DepthEncoding::encode` for 8-bit codes.
            Some(_) => {
                let in_range =
                    d.simd_ge(splat(profile.min_range_m)) & d.simd_le(splat(profile.max_range_m));
                let dz = if kind_z {
                    d * lanes(row.centre_z, x0)
                } else {
                    d
                };
                let in_window = in_range & dz.simd_ge(splat(win_near)) & dz.simd_le(splat(win_far));
                let steps = ((dz - splat(win_near)) / splat(step) + splat(0.5)).trunc_int();
                let code = (i32x8::splat(255) - steps)
                    .max(i32x8::splat(1))
                    .min(i32x8::splat(255));
                in_window.select(code.round_float(), zero)
            }
            None => {
                let d = d.to_array();
                let mut c = [0.0f32; LANES];
                for (l, c) in c.iter_mut().enumerate().take(n) {
                    let ray = row.first_ray + (x0 + l) * row.spp + row.spp / 2;
                    *c = encode_distance(profile, row.grid, ray, d[l]).0 as f32;
                }
                f32x8::from(c)
            }
        };
        let amp = s.max(zero) / splat(AMPLITUDE_UNIT_E) + splat(0.5);
        let amp = amp.min(splat(u16::MAX as f32)).trunc_int().round_float();
        let state = lanes(runs.state, x0);
        let beyond = state.simd_eq(lane(State::MeasureBeyond));
        let measured = state.simd_eq(lane(State::Measure)) | beyond;
        let dark = s.simd_lt(splat(rad.min_amplitude_e));
        let coded = code.simd_ne(zero);
        let reported = measured & !dark;
        store((reported & coded).select(sd, zero), sigma, x0);
        // Whole numbers within u16 / u8 range by construction: truncation is exact. Flag
        // bits are disjoint, so + is |.
        let raw_v = reported.select(code, zero).fast_trunc_int().to_array();
        let amp_v = measured.select(amp, zero).fast_trunc_int().to_array();
        let outcome = measured.select(
            dark.select(
                beyond.select(
                    flag(flags::INVALID) + flag(flags::OUTSIDE),
                    flag(flags::INVALID),
                ),
                coded.select(zero, flag(flags::OUTSIDE)),
            ),
            state
                .simd_eq(lane(State::Saturated))
                .select(flag(flags::SATURATED), flag(flags::INVALID)),
        );
        let flags_v = (lanes(runs.mixed, x0) + outcome)
            .fast_trunc_int()
            .to_array();
        let outs = raw[x0..]
            .iter_mut()
            .zip(&mut amplitude[x0..])
            .zip(&mut flags_out[x0..]);
        for (l, ((r, a), f)) in outs.take(LANES).enumerate() {
            (*r, *a, *f) = (raw_v[l] as u16, amp_v[l] as u16, flags_v[l] as u8);
        }
    }
}
