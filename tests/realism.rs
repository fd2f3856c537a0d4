//! The realism report: its statistics measure what they say on drawn frames, the optics'
//! spread frays a simulated edge as a real one frays, the Azure Kinect preset's hexagonal
//! mask lies where the real camera's does, and the mirror scenarios are held to the real
//! frames (`../shared/realdata`; under CI a missing folder
//! fails, elsewhere the test says on the terminal that it skipped).

use std::io::Write;
use std::path::PathBuf;

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use vts::realism::{self, frame_stats};
use vts::scenario::Scenario;
use vts_camera::{DepthEncoding, DepthFrame, DepthKind, DepthSamples};
use vts_sim::sensor::PresetPhysics;

const MM: DepthEncoding = DepthEncoding::Unit16 { unit_m: 0.0001 };

fn frame(w: u32, h: u32, depth_m: impl Fn(u32, u32) -> Option<f32>) -> DepthFrame {
    let samples = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| depth_m(x, y).map_or(0, |d| MM.encode(d)))
        .collect();
    DepthFrame::from_samples(w, h, MM, DepthKind::Z, DepthSamples::Unit16(samples)).expect("frame")
}

#[test]
fn a_step_with_two_dropped_columns_frays_two_pixels() {
    // A hand plane at 1 m on the left, a wall at 2 m on the right, columns 30 and 31 with
    // no depth between them.
    let f = frame(64, 40, |x, _| match x {
        0..30 => Some(1.0),
        30 | 31 => None,
        _ => Some(2.0),
    });
    let s = frame_stats(&f);
    assert_eq!(
        s.edges.steps, 40,
        "one step per row, none along the columns"
    );
    assert!((s.edges.fray_width_px - 2.0).abs() < 1e-9, "{:?}", s.edges);
    assert!(
        (s.edges.invalid_fraction - 2.0 / 7.0).abs() < 1e-9,
        "{:?}",
        s.edges
    );
    assert_eq!(s.edges.intermediate_fraction, 0.0);
    assert!((s.invalid_fraction - 2.0 / 64.0).abs() < 1e-9);
    // Every dropped pixel has more valid than invalid neighbours: it is scattered, and it
    // lies in the band of its neighbours' median depth.
    let dropped: usize = s.invalid_by_depth.iter().map(|b| b.invalid).sum();
    assert_eq!(dropped, 80);
}

#[test]
fn a_flying_pixel_column_is_intermediate() {
    let f = frame(64, 40, |x, _| match x {
        0..30 => Some(1.0),
        30 => Some(1.5),
        _ => Some(2.0),
    });
    let s = frame_stats(&f);
    assert!((s.edges.fray_width_px - 1.0).abs() < 1e-9, "{:?}", s.edges);
    assert!(
        (s.edges.intermediate_fraction - 1.0 / 7.0).abs() < 1e-9,
        "{:?}",
        s.edges
    );
    assert_eq!(s.edges.invalid_fraction, 0.0);
}

#[test]
fn noise_grows_with_depth_at_the_slope_drawn() {
    // Two planes tilted along y: σ 2 mm at 0.75 m, 6 mm at 1.75 m (4 mm per m).
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let (near, far) = (
        Normal::new(0.0, 0.002).expect("n"),
        Normal::new(0.0, 0.006).expect("n"),
    );
    let noise: Vec<f32> = (0..200 * 120)
        .map(|i| {
            if i % 200 < 100 {
                near.sample(&mut rng)
            } else {
                far.sample(&mut rng)
            }
        })
        .collect();
    let f = frame(200, 120, |x, y| {
        let base = if x < 100 { 0.75 } else { 1.75 };
        Some(base + 0.0002 * y as f32 + noise[(y * 200 + x) as usize])
    });
    let s = frame_stats(&f);
    let slope = s.noise_slope_mm_per_m.expect("two bands");
    assert!(
        (slope - 4.0).abs() < 0.4,
        "{slope} mm per m; {:?}",
        s.noise_by_depth
    );
    let near_band = s.noise_by_depth[1].median_mm;
    assert!((near_band - 2.0).abs() < 0.25, "{near_band} mm");
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The real frame of a case, or `None` with a visible skip (under CI a missing folder
/// fails inside `real_frame`).
fn real(case: &str) -> Option<DepthFrame> {
    let path = root().join("scenarios/real").join(case);
    let f =
        realism::real_frame(&path, 0).expect("real frame (under CI a missing folder fails here)");
    if f.is_none() {
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED: {}: its real frame is absent",
            path.display()
        );
    }
    f
}

fn mirror(name: &str) -> (Scenario, DepthFrame) {
    let path = root().join("scenarios/realism").join(name);
    let s = Scenario::load(&path).expect("mirror scenario");
    let f = realism::simulated_frame(&s, 0, 0).expect("simulated frame");
    (s, f)
}

/// Per row, the first and last pixel with depth.
fn row_extent(f: &DepthFrame, y: u32) -> Option<(u32, u32)> {
    let valid: Vec<u32> = (0..f.width())
        .filter(|&x| f.metres(x, y).is_some())
        .collect();
    Some((*valid.first()?, *valid.last()?))
}

#[test]
fn the_azure_kinect_mask_lies_where_the_real_cameras_does() {
    let Some(real) = real("azure-kinect-mug.toml") else {
        return;
    };
    let (_, sim) = mirror("azure-kinect-mug.toml");
    assert_eq!((sim.width(), sim.height()), (real.width(), real.height()));
    let mut off = Vec::new();
    for y in (0..real.height()).step_by(8) {
        if let (Some(r), Some(s)) = (row_extent(&real, y), row_extent(&sim, y)) {
            // Only where the mask, not the image border, bounds the row.
            if r.0 > 0 && s.0 > 0 {
                off.push(r.0.abs_diff(s.0));
            }
            if r.1 + 1 < real.width() && s.1 + 1 < sim.width() {
                off.push(r.1.abs_diff(s.1));
            }
        }
    }
    off.sort_unstable();
    assert!(off.len() > 60, "{} rows bounded by the mask", off.len());
    let median = off[off.len() / 2];
    assert!(
        median <= 6,
        "the mask's edge is {median} px from the real one (median); {off:?}"
    );
    // Outside the mask nothing comes back: the simulated frame's corners have no depth.
    assert!(sim.metres(0, 0).is_none() && sim.metres(sim.width() - 1, sim.height() - 1).is_none());
}

/// The goals of the report for a mirror; prints the table so a shortfall is seen, and
/// returns which goals are met.
fn report(case: &str, scenario: &str) -> Option<Vec<(String, bool)>> {
    let real = real(case)?;
    let (_, sim) = mirror(scenario);
    let rows = realism::rows(&frame_stats(&real), &frame_stats(&sim));
    let _ = writeln!(
        std::io::stderr(),
        "{case} against {scenario}:\n{}",
        realism::table(&rows)
    );
    Some(
        rows.into_iter()
            .filter_map(|r| r.goal.map(|(_, met)| (r.name, met)))
            .collect(),
    )
}

#[test]
fn the_optics_spread_fray_an_edge_over_pixels_and_a_sharp_lens_does_not() {
    // The ADI mirror's person (a hand and an arm before a wall) with the preset's
    // point-spread function and with none; no real data needed. Its furniture and ceiling
    // are taken away and the wall brought to 2.1 m, so the speckle of the room's darkest
    // surfaces does not count as edges.
    let path = root().join("scenarios/realism/adi-tof-wave.toml");
    let mut scenario = Scenario::load(&path).expect("mirror scenario");
    scenario.room.furniture.clear();
    scenario.room.ceiling = false;
    scenario.room.wall_distance_m = 2.1;
    let blurred = realism::simulated_frame(&scenario, 0, 0).expect("frame");
    // The spread frame on one thread: the same bytes as on all cores.
    let one = {
        let mut sim = vts_sim::Simulator::new(scenario.sim_config(1).expect("cfg")).expect("sim");
        sim.render(0).expect("render").0
    };
    assert_eq!(
        one, blurred,
        "the point-spread path depends on the thread count"
    );
    let profile = scenario.profile().expect("profile");
    let mut sharp = PresetPhysics::for_profile(&profile)
        .expect("preset")
        .radiometry;
    assert!(sharp.psf_sigma_px > 0.0);
    sharp.psf_sigma_px = 0.0;
    scenario.sensor.radiometry = Some(sharp);
    let sharp = realism::simulated_frame(&scenario, 0, 0).expect("frame");
    let (b, s) = (frame_stats(&blurred).edges, frame_stats(&sharp).edges);
    assert!(s.fray_width_px < 0.5, "sharp: {s:?}");
    assert!(b.fray_width_px >= 2.0, "blurred: {b:?}");
}

#[test]
fn the_mirror_scenarios_against_the_real_frames() {
    for (case, scenario) in [
        ("adi-tof-wave.toml", "adi-tof-wave.toml"),
        ("azure-kinect-mug.toml", "azure-kinect-mug.toml"),
    ] {
        let Some(goals) = report(case, scenario) else {
            continue;
        };
        // Every goal of the issue, on both mirrors: the invalid fraction (ADI: the speckle
        // of its darkest surfaces; Azure Kinect: its mask, the saturated print, the
        // invalidated edges), the edge fray, and the noise slope (ADI: the preset's noise
        // read off this frame by band; Azure Kinect: its background, fitted to the frame).
        for (goal, what) in [
            ("invalid pixels", "invalid fraction within 25 %"),
            ("edge fray", "fray within 1 px"),
            ("noise slope", "slope within 20 %"),
        ] {
            let met = goals.iter().find(|(n, _)| n.starts_with(goal));
            assert_eq!(met.map(|g| g.1), Some(true), "{case}: {what}");
        }
        assert!(
            goals.iter().all(|g| g.1),
            "{case}: every goal met: {goals:?}"
        );
    }
}

/// The frame's depth in mm (0: none) as the tracker's image, and its amplitude.
fn depth_mm_and_amplitude(f: &DepthFrame) -> (vts_tracker::image::DepthImage, Vec<u16>) {
    let (w, h) = (f.width() as usize, f.height() as usize);
    let mm = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x as u32, y as u32)))
        .map(|(x, y)| f.metres(x, y).map_or(0, |m| (m * 1000.0).round() as u16))
        .collect();
    let amp = f.amplitude().expect("the ADI frame has amplitude").to_vec();
    (
        vts_tracker::image::DepthImage::from_vec(w, h, mm).expect("size"),
        amp,
    )
}

#[test]
fn the_tracker_measures_the_real_adi_frames_noise_falling_with_its_amplitude() {
    // The tracker's seed test and fingertip-depth filter read the frame's own depth noise
    // by amplitude (vts_tracker::noise). On the real ADI frame it must fall as a TOF
    // camera's does (σ ∝ √(A + B)/A): measured 15.7 mm at the 5th percentile of its
    // amplitude, 3.1 mm at the median, 1.0 mm at the 95th.
    let Some(f) = real("adi-tof-wave.toml") else {
        return;
    };
    let (z, amp) = depth_mm_and_amplitude(&f);
    let mut noise = vts_tracker::noise::DepthNoise::default();
    noise.prepare(&z, Some(&amp));
    let mut lit: Vec<u16> = amp
        .iter()
        .zip(z.data())
        .filter(|&(&a, &d)| a > 0 && d > 0)
        .map(|(&a, _)| a)
        .collect();
    lit.sort_unstable();
    let at = |q: f32| noise.sigma_mm(lit[((lit.len() - 1) as f32 * q) as usize]);
    let (dim, mid, bright) = (at(0.05), at(0.5), at(0.95));
    assert!(
        dim > 3.0 * bright && dim >= mid && mid >= bright,
        "σ {dim} / {mid} / {bright} mm at the 5th / 50th / 95th percentile of amplitude"
    );
    assert!((4.0..40.0).contains(&dim), "dimmest σ {dim} mm");
    assert!(bright <= 3.0, "brightest σ {bright} mm");
}
