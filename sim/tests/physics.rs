//! The sensor physics against its formulas (DESIGN.md): Lange's σ by Monte Carlo, wrapping,
//! the Zcam window, flying pixels from supersampling, saturation and dropout, and the
//! `cw20` profile's repeatability.

use vts_camera::{DepthFrame, SensorProfile};
use vts_sim::actor::ActorSpec;
use vts_sim::room::RoomSpec;
use vts_sim::script::Gesture;
use vts_sim::sensor::{flags, Radiometry, SensorModel};
use vts_sim::{BodyParams, SceneSpec, Side, SimConfig, Simulator, Truth};

fn config(
    profile: SensorProfile,
    room: RoomSpec,
    people: Vec<ActorSpec>,
    frames: u32,
    sub: u32,
) -> SimConfig {
    let sensor = SensorModel::Physical(Radiometry::for_profile(&profile).expect("preset"));
    let duration_s = frames as f32 / profile.fps;
    SimConfig {
        profile,
        sensor,
        rays_per_pixel_axis: sub,
        scene: SceneSpec {
            room,
            people,
            props: vec![],
            detail: 0.5,
            camera: Default::default(),
        },
        planes: vec![],
        duration_s,
        seed: 11,
        threads: 0,
        phase_interval_s: None,
        multipath_patches: None,
        edge_filter: None,
    }
}

fn wall(distance_m: f32, albedo: f32) -> RoomSpec {
    RoomSpec {
        wall_distance_m: distance_m,
        wall_albedo: Some(albedo),
        side_walls: false,
        ..RoomSpec::default()
    }
}

fn frames(cfg: SimConfig) -> Vec<(DepthFrame, Truth)> {
    let mut sim = Simulator::new(cfg).expect("sim");
    (0..sim.frame_count())
        .map(|i| sim.render(i).expect("frame"))
        .collect()
}

/// Standard deviation of (depth − pixel mean) / predicted σ over the central 8×8 pixels.
fn normalised_spread(frames: &[(DepthFrame, Truth)]) -> (f64, f64) {
    let (w, h) = (frames[0].0.width(), frames[0].0.height());
    let (mut sum_sq, mut count, mut sigma_sum) = (0.0f64, 0usize, 0.0f64);
    for y in h / 2 - 4..h / 2 + 4 {
        for x in w / 2 - 4..w / 2 + 4 {
            let i = (y * w + x) as usize;
            let d: Vec<f64> = frames
                .iter()
                .map(|(f, t)| {
                    f.metres(x, y).unwrap_or_else(|| {
                        panic!(
                            "no depth at {x},{y}: flags {} raw {:?}",
                            t.flags[(y * f.width() + x) as usize],
                            f.raw(x, y)
                        )
                    }) as f64
                })
                .collect();
            let sigma = frames[0].1.sigma_m[i] as f64;
            assert!(sigma > 0.0);
            let mean = d.iter().sum::<f64>() / d.len() as f64;
            sum_sq += d.iter().map(|v| ((v - mean) / sigma).powi(2)).sum::<f64>();
            count += d.len() - 1;
            sigma_sum += sigma;
        }
    }
    ((sum_sq / count as f64).sqrt(), sigma_sum / 64.0)
}

#[test]
fn continuous_wave_noise_matches_lange_within_five_percent() {
    for albedo in [0.3f32, 0.8] {
        for distance in [1.5f32, 2.0, 3.0, 4.5, 6.5] {
            let f = frames(config(
                SensorProfile::cw20(),
                wall(distance, albedo),
                vec![],
                45,
                1,
            ));
            let (spread, sigma) = normalised_spread(&f);
            eprintln!("cw20 wall {distance} m albedo {albedo}: predicted σ {:.2} mm, measured/predicted {spread:.3}", sigma * 1e3);
            assert!((spread - 1.0).abs() < 0.05, "wall at {distance} m, albedo {albedo}: measured/predicted σ = {spread:.3} (σ {sigma:.4} m)");
        }
    }
}

#[test]
fn range_gated_noise_matches_its_propagated_sigma() {
    for distance in [1.2f32, 2.4] {
        // 8-bit codes (9 mm steps) are coarser than the noise: the σ check reads the 16-bit
        // variant of the same sensor.
        let mut p = SensorProfile::zcam();
        p.encoding = vts_camera::DepthEncoding::Unit16 { unit_m: 0.0001 };
        p.min_range_m = 0.7;
        p.max_range_m = 3.0;
        let mut cfg = config(p, wall(distance, 0.8), vec![], 45, 1);
        cfg.sensor =
            SensorModel::Physical(Radiometry::for_profile(&SensorProfile::zcam()).expect("preset"));
        let f = frames(cfg);
        let (spread, sigma) = normalised_spread(&f);
        eprintln!(
            "gated wall {distance} m: predicted σ {:.2} mm, measured/predicted {spread:.3}",
            sigma * 1e3
        );
        assert!(
            (spread - 1.0).abs() < 0.06,
            "gated wall at {distance} m: measured/predicted σ = {spread:.3} (σ {sigma:.4} m)"
        );
    }
}

#[test]
fn the_cw20_profile_has_4mm_repeatability_at_its_reference() {
    let (d, albedo, sigma) = vts_sim::sensor::radiometry::CW20_REFERENCE;
    let f = frames(config(
        SensorProfile::cw20(),
        wall(d, albedo),
        vec![],
        60,
        1,
    ));
    let (w, h) = (f[0].0.width(), f[0].0.height());
    let i = (h / 2 * w + w / 2) as usize;
    assert!(
        (f[0].1.sigma_m[i] - sigma).abs() < 0.1 * sigma,
        "predicted {}",
        f[0].1.sigma_m[i]
    );
    let (spread, predicted) = normalised_spread(&f);
    let measured = spread * predicted;
    eprintln!(
        "cw20 at {d} m, albedo {albedo}: predicted {predicted:.5} m, measured {measured:.5} m"
    );
    assert!(
        (measured - sigma as f64).abs() < 0.1 * sigma as f64,
        "measured repeatability {measured:.5} m"
    );
}

#[test]
fn the_20mhz_profile_wraps_a_wall_at_8m_to_half_a_metre() {
    let f = frames(config(SensorProfile::cw20(), wall(8.0, 0.8), vec![], 3, 1));
    let (frame, truth) = &f[2];
    let (w, h) = (frame.width(), frame.height());
    let d = frame.metres(w / 2, h / 2).expect("a wrapped reading");
    assert!((d - 0.505).abs() < 0.02, "{d}");
    assert!(truth.flags[(h / 2 * w + w / 2) as usize] & flags::WRAPPED != 0);
}

#[test]
fn the_zcam_clips_outside_its_window() {
    let far = frames(config(SensorProfile::zcam(), wall(3.4, 0.8), vec![], 2, 1));
    let (frame, truth) = &far[1];
    assert_eq!(frame.valid_count(), 0, "a wall beyond 3.0 m reads nothing");
    assert!(truth.flags.iter().all(|&f| f & flags::INVALID != 0));
    let near = frames(config(SensorProfile::zcam(), wall(0.55, 0.8), vec![], 2, 1));
    let (frame, _) = &near[1];
    let (w, h) = (frame.width(), frame.height());
    assert_eq!(
        frame.raw(w / 2, h / 2),
        Some(255),
        "a wall nearer than 0.7 m reads as the near edge"
    );
}

fn person_in_front_of_wall() -> Vec<ActorSpec> {
    vec![ActorSpec {
        body: BodyParams::default(),
        position_m: [0.0, 1.5],
        yaw_deg: 0.0,
        sway_m: 0.0,
        walk: None,
        gestures: vec![],
        skin_albedo: None,
        clothing: Default::default(),
    }]
}

#[test]
fn supersampling_makes_flying_pixels_and_one_ray_per_pixel_does_not() {
    let count_between = |sub: u32| {
        let f = frames(config(
            SensorProfile::cw20(),
            wall(3.0, 0.8),
            person_in_front_of_wall(),
            2,
            sub,
        ));
        let (frame, truth) = &f[1];
        let (w, h) = (frame.width(), frame.height());
        let mut between = 0;
        let mut flagged = 0;
        for y in 0..h {
            for x in 0..w {
                // Nothing in the scene lies between 1.9 and 2.8 m.
                if frame.metres(x, y).is_some_and(|d| d > 1.9 && d < 2.8) {
                    between += 1;
                    if truth.flags[(y * w + x) as usize] & flags::MIXED != 0 {
                        flagged += 1;
                    }
                }
            }
        }
        (between, flagged)
    };
    assert_eq!(count_between(1).0, 0);
    let (between, flagged) = count_between(2);
    assert!(between > 20, "{between} flying pixels with 2x2 rays");
    assert_eq!(flagged, between, "every flying pixel is flagged mixed");
}

#[test]
fn a_hand_20cm_away_saturates_and_a_black_wall_at_3m_drops_out() {
    let mut people = person_in_front_of_wall();
    people[0].position_m = [0.0, 0.6];
    people[0].gestures = vec![Gesture::Push {
        hand: Side::Right,
        at: [0.0, 0.0, 0.2],
        start_s: 0.0,
        duration_s: 0.05,
    }];
    let f = frames(config(SensorProfile::cw20(), wall(3.0, 0.8), people, 4, 1));
    let (_, truth) = &f[3];
    let hand: Vec<usize> = (0..truth.labels.len())
        .filter(|&i| truth.labels[i] == vts_sim::Label::RightHand as u8)
        .collect();
    assert!(hand.len() > 100);
    let saturated = hand
        .iter()
        .filter(|&&i| truth.flags[i] & flags::SATURATED != 0)
        .count();
    assert!(
        saturated * 2 > hand.len(),
        "{saturated} of {} hand pixels saturated",
        hand.len()
    );

    let f = frames(config(SensorProfile::cw20(), wall(3.0, 0.02), vec![], 2, 1));
    let (frame, truth) = &f[1];
    let (w, h) = (frame.width(), frame.height());
    assert_eq!(frame.raw(w / 2, h / 2), Some(0));
    assert!(truth.flags[(h / 2 * w + w / 2) as usize] & flags::INVALID != 0);
    // The same wall in white paint is measured.
    let f = frames(config(SensorProfile::cw20(), wall(3.0, 0.8), vec![], 2, 1));
    assert!(f[1].0.metres(w / 2, h / 2).is_some());
}

#[test]
fn physical_frames_are_byte_identical_on_one_and_two_threads() {
    let run = |threads: usize| {
        let mut cfg = config(
            SensorProfile::zcam(),
            wall(2.8, 0.8),
            person_in_front_of_wall(),
            4,
            2,
        );
        cfg.threads = threads;
        frames(cfg)
    };
    let (a, b) = (run(1), run(2));
    for ((fa, ta), (fb, tb)) in a.iter().zip(&b) {
        assert!(fa == fb && ta == tb && ta.flags == tb.flags && ta.sigma_m == tb.sigma_m);
    }
    // And the noise changes from frame to frame.
    assert!(a[1].0 != a[2].0);
}

#[test]
fn staggered_phase_images_smear_a_fast_ball_and_simultaneous_ones_do_not() {
    // A ball thrown across the view at 6 m/s, 1.1 m in front of the wall.
    let between = |interval: Option<f32>| {
        let mut cfg = config(SensorProfile::cw20(), wall(2.3, 0.8), vec![], 8, 1);
        cfg.scene.props = vec![vts_sim::props::PropSpec {
            shape: vts_sim::props::PropShape::Ball { radius_m: 0.1 },
            position_m: [-0.7, 0.0, 1.2],
            velocity_mps: [6.0, 0.0, 0.0],
            spin_radps: [0.0; 3],
            start_s: 0.0,
            restitution: 0.5,
        }];
        cfg.phase_interval_s = interval;
        let f = frames(cfg);
        f[1..8]
            .iter()
            .map(|(frame, _)| {
                let (w, h) = (frame.width(), frame.height());
                (0..h)
                    .flat_map(|y| (0..w).map(move |x| (x, y)))
                    // Between the ball (1.1–1.3 m) and the wall (2.3 m and beyond): empty.
                    .filter(|&(x, y)| frame.metres(x, y).is_some_and(|d| d > 1.4 && d < 2.2))
                    .count()
            })
            .sum::<usize>()
    };
    let simultaneous = between(None);
    let staggered = between(Some(0.004));
    assert_eq!(
        simultaneous, 0,
        "one ray per pixel, all phases at once: no depth between ball and wall"
    );
    assert!(
        staggered > 20,
        "smeared pixels with staggered phase images: {staggered}"
    );
}

#[test]
fn multipath_from_the_back_wall_biases_a_side_wall_near_the_corner_long() {
    // A narrow room: the side walls at ±0.7 m meet the back wall at 2.5 m in view.
    let room = RoomSpec {
        wall_distance_m: 2.5,
        width_m: 1.4,
        side_walls: true,
        wall_albedo: Some(0.8),
        ..RoomSpec::default()
    };
    let depth = |model: Option<SensorModel>, patches: Option<(u32, u32)>| {
        let mut cfg = config(SensorProfile::cw20(), room.clone(), vec![], 2, 1);
        if let Some(m) = model {
            cfg.sensor = m;
        }
        cfg.multipath_patches = patches;
        frames(cfg).pop().expect("a frame")
    };
    let (truth_frame, _) = depth(Some(SensorModel::Ideal), None);
    let (direct, _) = depth(None, None);
    let (bounced, _) = depth(None, Some((8, 6)));
    // Pixels on the right side wall (near the image's right edge, mid height).
    let (w, h) = (truth_frame.width(), truth_frame.height());
    let mut err_direct = Vec::new();
    let mut err_bounced = Vec::new();
    for y in h / 2 - 10..h / 2 + 10 {
        for x in w - 12..w - 2 {
            let (Some(t), Some(a), Some(b)) = (
                truth_frame.metres(x, y),
                direct.metres(x, y),
                bounced.metres(x, y),
            ) else {
                continue;
            };
            if t < 2.4 {
                err_direct.push(a - t);
                err_bounced.push(b - t);
            }
        }
    }
    let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
    assert!(
        err_direct.len() > 50,
        "{} side-wall pixels",
        err_direct.len()
    );
    let (d, b) = (mean(&err_direct), mean(&err_bounced));
    eprintln!(
        "side wall near the corner: mean error direct {:.1} mm, with multipath {:.1} mm",
        d * 1e3,
        b * 1e3
    );
    assert!(d.abs() < 0.003, "direct light alone is unbiased: {d}");
    assert!(
        b > 0.005,
        "multipath lengthens the side wall's distance: {b}"
    );
}
