//! Filters against hand computation and their documented responses; the touch state
//! machine's hysteresis, debounce and pre-push position; plane fitting; screen axes.

use vts_tracker::filter::{
    FilterConfig, Imm, ImmConfig, KalmanConfig, OneEuroConfig, PointFilter, ProcessNoise,
};
use vts_tracker::touch::{ScreenMap, TouchConfig, TouchStep, TouchTracker};
use vts_tracker::{EventKind, Plane, TouchState};

const DT: f32 = 1.0 / 30.0;

/// What [`drive`] saw: (frame, event) pairs, the state per frame, the down position per frame.
type Drive = (
    Vec<(usize, EventKind)>,
    Vec<TouchState>,
    Vec<Option<[f32; 2]>>,
);

#[test]
fn the_kalman_filter_matches_a_hand_computed_step() {
    let cfg = KalmanConfig {
        process: ProcessNoise::Diagonal {
            q_pos: 0.5,
            q_vel: 400.0,
        },
        measurement_var: 4.0,
        initial_speed_sd_px_s: 100.0,
    };
    let mut f = PointFilter::new(&FilterConfig::Kalman(cfg), [10.0, 20.0]);
    // By hand, x axis: P = diag(4, 10000) (the filter's start: r and 100² px²/s²).
    let dt = DT as f64;
    let (p00, p01, p11) = (4.0 + dt * dt * 10000.0 + 0.5, dt * 10000.0, 10000.0 + 400.0);
    let s = p00 + 4.0;
    let (k0, k1) = (p00 / s, p01 / s);
    let (x, vx) = (10.0 + k0 * 3.0, k1 * 3.0);
    let _ = p11;
    let pred = f.predict(DT);
    assert_eq!(pred, [10.0, 20.0], "at rest the prediction stays put");
    f.update(Some([13.0, 20.0]));
    let pos = f.position();
    assert!((pos[0] as f64 - x).abs() < 1e-4, "{} vs {x}", pos[0]);
    assert!((pos[1] - 20.0).abs() < 1e-6);
    // The next prediction moves by the gained velocity.
    let next = f.predict(DT);
    assert!(
        (next[0] as f64 - (x + vx * dt)).abs() < 1e-3,
        "{} vs {}",
        next[0],
        x + vx * dt
    );
}

fn run(cfg: &FilterConfig, input: impl Fn(usize) -> [f32; 2], n: usize) -> Vec<[f32; 2]> {
    let mut f = PointFilter::new(cfg, input(0));
    (1..n)
        .map(|i| {
            f.predict(DT);
            f.update(Some(input(i)));
            f.position()
        })
        .collect()
}

fn filters() -> [(&'static str, FilterConfig); 3] {
    [
        ("kalman", FilterConfig::Kalman(KalmanConfig::default())),
        ("one euro", FilterConfig::OneEuro(OneEuroConfig::default())),
        ("imm", FilterConfig::Imm(ImmConfig::default())),
    ]
}

#[test]
fn every_filter_holds_a_constant_input_and_settles_after_a_step() {
    for (name, cfg) in filters() {
        let still = run(&cfg, |_| [100.0, 50.0], 60);
        for p in &still {
            assert!(
                (p[0] - 100.0).abs() < 1e-3 && (p[1] - 50.0).abs() < 1e-3,
                "{name}: {p:?}"
            );
        }
        let step = run(
            &cfg,
            |i| if i < 30 { [100.0, 50.0] } else { [160.0, 50.0] },
            90,
        );
        let last = step[step.len() - 1];
        assert!(
            (last[0] - 160.0).abs() < 0.5,
            "{name} did not settle: {last:?}"
        );
        // No filter overshoots wildly.
        assert!(step.iter().all(|p| p[0] < 175.0), "{name} overshoots");
    }
}

/// Deterministic noise in [-1, 1].
fn noise(i: usize, axis: usize) -> f32 {
    let mut s = (i as u64 * 2 + axis as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    s ^= s >> 29;
    s = s.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    s ^= s >> 32;
    (s % 20001) as f32 / 10000.0 - 1.0
}

fn jitter(p: &[[f32; 2]]) -> f32 {
    let d: f32 = p
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2))
        .sum();
    (d / (p.len() - 1) as f32).sqrt()
}

#[test]
fn the_imm_is_stiller_at_rest_and_quicker_on_a_jump_than_the_papers_kalman() {
    let kalman = FilterConfig::Kalman(KalmanConfig::default());
    let imm = FilterConfig::Imm(ImmConfig::default());
    let noisy = |i: usize| [100.0 + 1.5 * noise(i, 0), 50.0 + 1.5 * noise(i, 1)];
    let (jk, ji) = (
        jitter(&run(&kalman, noisy, 120)[20..]),
        jitter(&run(&imm, noisy, 120)[20..]),
    );
    assert!(
        ji * 2.0 < jk,
        "jitter at rest: imm {ji:.3} px, kalman {jk:.3} px"
    );
    // A sudden 60 px jump (the paper's weak spot).
    let jump = |i: usize| if i < 40 { [100.0, 50.0] } else { [160.0, 50.0] };
    let (k, m) = (run(&kalman, jump, 60), run(&imm, jump, 60));
    // Index i holds frame i + 1; frame 43 is the fourth after the jump.
    let (ek, em) = ((k[42][0] - 160.0).abs(), (m[42][0] - 160.0).abs());
    assert!(em < 10.0, "imm 4 frames after the jump: {em:.1} px off");
    assert!(
        em < ek,
        "imm {em:.1} px vs kalman {ek:.1} px off after 4 frames"
    );
}

/// Runs an IMM over `input` for `n` frames; its positions and its learned variance.
fn run_imm(cfg: ImmConfig, input: impl Fn(usize) -> [f32; 2], n: usize) -> (Vec<[f32; 2]>, f32) {
    let mut f = Imm::new(cfg, input(0));
    let p = (1..n)
        .map(|i| {
            f.predict(DT);
            f.update(input(i));
            let s = f.state();
            [s[0], s[1]]
        })
        .collect();
    (p, f.measurement_var())
}

#[test]
fn the_imm_learns_a_still_hands_scatter_and_smooths_it_more() {
    // Uniform noise of ±3.46 px: 2 px standard deviation per axis, variance 4 px².
    let noisy = |i: usize| [100.0 + 3.464 * noise(i, 0), 50.0 + 3.464 * noise(i, 1)];
    let fixed = ImmConfig {
        scatter_window_frames: 0,
        ..ImmConfig::default()
    };
    let (learned_p, learned_r) = run_imm(ImmConfig::default(), noisy, 300);
    let (fixed_p, fixed_r) = run_imm(fixed, noisy, 300);
    assert_eq!(fixed_r, 1.0, "a window of 0 keeps the configured variance");
    assert!(
        (learned_r - 4.0).abs() < 1.2,
        "learned {learned_r:.2} px² for a scatter of 4 px²"
    );
    let (jl, jf) = (jitter(&learned_p[100..]), jitter(&fixed_p[100..]));
    assert!(
        jl < 0.8 * jf,
        "jitter {jl:.3} px learned vs {jf:.3} px fixed"
    );
}

#[test]
fn the_imm_learns_nothing_from_a_clean_moving_hand_or_one_outlier() {
    let cfg = ImmConfig::default();
    // A hand circling 60 px across at one turn in 2 s, measured exactly: the calm model
    // trails it by more than any scatter, and none of that is learned.
    let circle = |i: usize| {
        let a = i as f32 * DT * std::f32::consts::PI;
        [160.0 + 30.0 * a.cos(), 120.0 + 30.0 * a.sin()]
    };
    let (_, r) = run_imm(cfg, circle, 200);
    assert_eq!(r, cfg.measurement_var, "circling: {r} px²");
    // Still and exact, but one frame 20 px off: it enters clipped.
    let outlier = |i: usize| {
        if i == 60 {
            [120.0, 50.0]
        } else {
            [100.0, 50.0]
        }
    };
    let (_, r) = run_imm(cfg, outlier, 62);
    let most = cfg.measurement_var * (1.0 + 9.0 * 2.0 / cfg.scatter_window_frames as f32);
    assert!(
        r <= most,
        "one outlier raised it to {r:.2} px² (at most {most:.2})"
    );
    assert!(r > cfg.measurement_var, "the outlier counted: {r} px²");
}

/// A setting's key and how to spoil it.
type Spoiled = (&'static str, fn(&mut ImmConfig));

#[test]
fn the_imms_scatter_settings_out_of_range_are_refused_by_key() {
    let bad: [Spoiled; 4] = [
        ("filter.scatter_window_frames", |c| {
            c.scatter_window_frames = 20_000
        }),
        ("filter.scatter_calm_prob", |c| c.scatter_calm_prob = 1.0),
        ("filter.scatter_still_px_s", |c| c.scatter_still_px_s = -1.0),
        ("filter.scatter_clip_sd", |c| c.scatter_clip_sd = f32::NAN),
    ];
    for (key, spoil) in bad {
        let mut imm = ImmConfig::default();
        spoil(&mut imm);
        let cfg = vts_tracker::TrackerConfig {
            filter: FilterConfig::Imm(imm),
            ..Default::default()
        };
        match cfg.validate() {
            Err(vts_tracker::TrackerError::Config { key: k, .. }) => assert_eq!(k, key),
            other => panic!("{key}: {other:?}"),
        }
    }
    assert!(vts_tracker::TrackerConfig::default().validate().is_ok());
}

#[test]
fn one_euro_smooths_at_rest_and_opens_with_speed() {
    let cfg = FilterConfig::OneEuro(OneEuroConfig::default());
    let noisy = |i: usize| [100.0 + noise(i, 0), 50.0 + noise(i, 1)];
    let raw: Vec<[f32; 2]> = (1..120).map(noisy).collect();
    let filtered = run(&cfg, noisy, 120);
    assert!(jitter(&filtered[20..]) * 3.0 < jitter(&raw[20..]));
    // A steady ramp of 600 px/s: lag shrinks as the cut-off opens.
    let ramp = run(&cfg, |i| [i as f32 * 20.0, 0.0], 60);
    let lag = 59.0 * 20.0 - ramp[58][0];
    assert!(
        lag > 0.0 && lag < 40.0,
        "lag {lag} px on a 20 px/frame ramp"
    );
}

fn touch_cfg() -> TouchConfig {
    TouchConfig {
        hover: Plane::at_z(1050.0),
        touch: Plane::at_z(950.0),
        ..TouchConfig::default()
    }
}

/// Steps a tracker through fingertip depths; returns (frame, event) pairs.
fn drive(depths: &[f32]) -> Drive {
    drive_sd(depths, f32::INFINITY)
}

/// [`drive`] with the depth's standard deviation `sd_mm`.
fn drive_sd(depths: &[f32], sd_mm: f32) -> Drive {
    drive_with(&touch_cfg(), depths, sd_mm)
}

/// The test settings, a touch too waiting for a second frame (as without the depth filter).
fn debounced_cfg() -> TouchConfig {
    TouchConfig {
        down_debounce_frames: 2,
        ..touch_cfg()
    }
}

/// [`drive_sd`] with touch settings `cfg`.
fn drive_with(cfg: &TouchConfig, depths: &[f32], sd_mm: f32) -> Drive {
    let cfg = *cfg;
    let mut t = TouchTracker::default();
    let (mut events, mut states, mut downs) = (vec![], vec![], vec![]);
    for (i, &z) in depths.iter().enumerate() {
        // The pointer slides right by one pixel a frame, so positions are tellable.
        let px = [i as f32, 0.0];
        let s = t.step(
            &cfg,
            i as f64 / 30.0,
            ([0.0, 0.0, z], sd_mm),
            px,
            [0.0, 0.0, z],
        );
        let mut down = None;
        match s {
            TouchStep::Down { px, .. } => {
                events.push((i, EventKind::TouchDown));
                down = Some(px);
            }
            TouchStep::Up { click } => {
                events.push((i, EventKind::TouchUp));
                if click.is_some() {
                    events.push((i, EventKind::Click));
                }
            }
            TouchStep::Move(_) => {}
        }
        downs.push(down);
        states.push(t.state());
    }
    (events, states, downs)
}

#[test]
fn noise_at_the_touch_plane_does_not_flicker() {
    // Hover well inside, then hover ±4 mm around the touch plane: within the hysteresis.
    let mut z = vec![1000.0; 10];
    z.extend((0..30).map(|i| if i % 2 == 0 { 946.0 } else { 954.0 }));
    let (events, states, _) = drive(&z);
    assert!(events.is_empty(), "{events:?}");
    assert!(states[5..].iter().all(|&s| s == TouchState::Hover));
}

#[test]
fn a_single_noisy_frame_through_the_plane_is_debounced_when_a_touch_waits_a_frame() {
    let mut z = vec![1000.0; 10];
    z.push(930.0);
    z.extend(vec![1000.0; 10]);
    let (events, _, _) = drive_with(&debounced_cfg(), &z, f32::INFINITY);
    assert!(events.is_empty(), "{events:?}");
    // By default a touch begins on its first frame through: the depth filter ahead of the
    // touch test holds a single-frame outlier, so waiting a frame more would only be late.
    let (events, _, _) = drive(&z);
    assert_eq!(events.first().map(|e| e.0), Some(10), "{events:?}");
}

#[test]
fn a_touch_ends_only_on_its_second_frame_back() {
    // Through (−10 mm: past the 5 mm hysteresis), one frame back out (+10 mm), through
    // again, then out for good.
    let mut z = vec![1000.0; 5];
    z.extend([940.0, 940.0, 960.0, 940.0, 940.0, 960.0, 960.0, 960.0]);
    let (events, _, _) = drive(&z);
    let kinds: Vec<_> = events.iter().map(|e| (e.0, e.1)).collect();
    assert_eq!(
        kinds,
        [
            (5, EventKind::TouchDown),
            (11, EventKind::TouchUp),
            (11, EventKind::Click)
        ]
    );
}

#[test]
fn a_push_gives_down_up_and_click_with_the_position_from_before_the_push() {
    // Hover at 1000 mm, push in 10 mm steps to 920 mm, hold, come back.
    let mut z: Vec<f32> = vec![1000.0; 10];
    z.extend((1..=8).map(|k| 1000.0 - 10.0 * k as f32));
    z.extend(vec![920.0; 5]);
    z.extend(vec![1000.0; 5]);
    let (events, states, downs) = drive(&z);
    let kinds: Vec<EventKind> = events.iter().map(|e| e.1).collect();
    assert_eq!(
        kinds,
        [EventKind::TouchDown, EventKind::TouchUp, EventKind::Click]
    );
    // Crossing −5 mm happens at 940 mm (frame 15): the touch begins there.
    assert_eq!(events[0].0, 15);
    assert_eq!(states[15], TouchState::Touch);
    // The down position is the pointer's at the last frame ≥ 30 mm in front: 980 mm, frame 11.
    let down = downs[15].expect("down position");
    assert_eq!(down, [11.0, 0.0]);
}

#[test]
fn planes_fit_a_tilted_capture_and_reject_a_line() {
    // The plane 0.2x + 0.1y + z = 1500 (normalised), sampled on a grid.
    let n = [0.2f32, 0.1, 1.0];
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    let mut pts = vec![];
    for i in -5..=5 {
        for j in -4..=4 {
            let (x, y) = (i as f32 * 40.0, j as f32 * 40.0);
            pts.push([x, y, 1500.0 - 0.2 * x - 0.1 * y]);
        }
    }
    let p = Plane::fit(&pts).expect("plane");
    for (got, want) in p.normal.iter().zip(n) {
        assert!((got - want / len).abs() < 1e-4, "{:?}", p.normal);
    }
    assert!((p.offset_mm - 1500.0 / len).abs() < 0.05, "{}", p.offset_mm);
    for q in &pts {
        assert!(p.signed_distance(*q).abs() < 0.05);
    }
    let touch = p.shifted_toward_camera(30.0);
    assert!((touch.signed_distance(pts[0]) - 30.0).abs() < 0.05);
    let line: Vec<[f32; 3]> = (0..10)
        .map(|i| [i as f32, 2.0 * i as f32, 1000.0])
        .collect();
    assert!(Plane::fit(&line).is_none());
    assert!(Plane::fit(&pts[..2]).is_none());
}

#[test]
fn screen_coordinates_are_the_users() {
    let cfg = TouchConfig {
        screen: vts_tracker::touch::ScreenConfig {
            width_mm: Some(400.0),
            height_mm: Some(300.0),
            centre_mm: [0.0, 0.0],
        },
        ..touch_cfg()
    };
    let map = ScreenMap::new(&cfg, [1.0, 0.75]);
    let (mm, s) = map.map([0.0, 0.0, 950.0]);
    assert_eq!(mm, [0.0, 0.0]);
    assert_eq!(s, [0.5, 0.5]);
    // The camera's −x is the user's right: a point at camera x = −100 mm is right of centre.
    let (mm, s) = map.map([-100.0, 60.0, 1000.0]);
    assert!(
        (mm[0] - 100.0).abs() < 1e-3 && (mm[1] - 60.0).abs() < 1e-3,
        "{mm:?}"
    );
    assert!(
        (s[0] - 0.75).abs() < 1e-5 && (s[1] - 0.7).abs() < 1e-5,
        "{s:?}"
    );
    // Default size: the view across the touch plane.
    let map = ScreenMap::new(&touch_cfg(), [1.0, 0.75]);
    assert_eq!(map.size_mm(), [950.0, 712.5]);
}

#[test]
fn a_crossing_far_beyond_the_noise_touches_at_once() {
    // Hover, then 20 mm through the touch plane: 15 mm past the 5 mm hysteresis, more than
    // 3 standard deviations of a 2 mm depth. The debounce waits for noise, not for this.
    let push = [1000.0, 1000.0, 1000.0, 930.0, 930.0, 930.0];
    let first_down = |d: &Drive| {
        d.0.iter()
            .find(|e| e.1 == EventKind::TouchDown)
            .map(|e| e.0)
    };
    // With a touch waiting a frame (`down_debounce_frames = 2`).
    let cfg = debounced_cfg();
    assert_eq!(first_down(&drive_with(&cfg, &push, 2.0)), Some(3));
    // Unknown noise, or a crossing within 3 σ (8 mm through: 3 mm past the hysteresis):
    // the second frame confirms it.
    assert_eq!(first_down(&drive_with(&cfg, &push, f32::INFINITY)), Some(4));
    let marginal = [1000.0, 1000.0, 1000.0, 942.0, 942.0, 942.0];
    assert_eq!(first_down(&drive_with(&cfg, &marginal, 2.0)), Some(4));
}

/// Drives a touch tracker with a fingertip moving `lateral_mm` a frame along the touch
/// plane and 20 mm a frame toward it, from 1010 mm; returns the touch-down's 3D point.
fn down_moving_along(lateral_mm: f32) -> [f32; 3] {
    let cfg = touch_cfg();
    let mut t = TouchTracker::default();
    for i in 0..12 {
        let p = [lateral_mm * i as f32, 0.0, 1010.0 - 20.0 * i as f32];
        if let TouchStep::Down { mm, .. } = t.step(&cfg, i as f64 / 30.0, (p, 1.0), [0.0; 2], p) {
            return mm;
        }
    }
    panic!("no touch down");
}

#[test]
fn a_hand_sweeping_in_touches_where_it_crossed_a_push_where_it_pointed() {
    // The fingertip crosses the plane (950 mm) at frame 3, x = 3·lateral.
    // Sweeping in, 50 mm a frame along the plane for 20 mm toward it: where it crossed.
    let swept = down_moving_along(50.0);
    assert!((swept[0] - 150.0).abs() < 1.0, "{swept:?}");
    assert!((swept[2] - 950.0).abs() < 1.0, "{swept:?}");
    // A push drifting 5 mm a frame: the last frame 30 mm in front (990 mm, frame 1).
    let pushed = down_moving_along(5.0);
    assert_eq!(pushed, [5.0, 0.0, 990.0]);
}

#[test]
fn frames_observed_before_confirmation_place_the_first_touch() {
    // A new hand pushes from 1000 mm in 25 mm steps; it is confirmed (stepped) only from the
    // frame it is already 25 mm through the plane (925 mm, frame 3). Observed before, the
    // touch lands where it pointed at the last frame at least 30 mm in front of the plane
    // (1000 mm, frame 0; the pointer slides a pixel a frame); unobserved, the history holds
    // no frame before the push and the touch lands where the confirmed hand was found,
    // already through.
    let cfg = touch_cfg();
    let z = [1000.0, 975.0, 950.0, 925.0, 900.0, 900.0];
    let first_down = |observe: bool| {
        let mut t = TouchTracker::default();
        for (i, &zi) in z.iter().enumerate() {
            let (p, px) = ([0.0, 0.0, zi], [i as f32, 0.0]);
            if i < 3 {
                if observe {
                    t.observe(&cfg, p, px, p);
                }
                continue;
            }
            if let TouchStep::Down { px, .. } = t.step(&cfg, i as f64 / 30.0, (p, 1.0), px, p) {
                return Some((i, px));
            }
        }
        None
    };
    assert_eq!(first_down(true), Some((3, [0.0, 0.0])));
    assert_eq!(first_down(false), Some((3, [3.0, 0.0])));
}
