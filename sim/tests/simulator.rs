//! The simulator end to end: determinism across thread counts, the ideal sensor against the
//! geometry, ground truth against the image.

use vts_camera::{DepthKind, SensorProfile};
use vts_sim::simulator::reference_config;
use vts_sim::{Label, Simulator};

#[test]
fn same_seed_same_bytes_on_one_and_two_threads() {
    let render = |threads: usize| {
        let mut cfg = reference_config();
        cfg.threads = threads;
        let mut sim = Simulator::new(cfg).expect("sim");
        (0..sim.frame_count())
            .step_by(7)
            .map(|i| sim.render(i).expect("frame"))
            .collect::<Vec<_>>()
    };
    let one = render(1);
    let two = render(2);
    assert_eq!(one.len(), two.len());
    for ((fa, ta), (fb, tb)) in one.iter().zip(&two) {
        assert!(
            fa == fb,
            "frame {} differs between 1 and 2 threads",
            fa.sequence
        );
        assert!(
            ta == tb,
            "truth {} differs between 1 and 2 threads",
            ta.frame
        );
    }
}

/// A frame does not depend on which frames were rendered before it (the caster keeps what
/// each buffer holds between frames, and the sensor its scratch).
#[test]
fn frames_are_the_same_in_any_order() {
    let render = |order: &[u64]| {
        let mut cfg = reference_config();
        cfg.sensor = vts_sim::sensor::SensorModel::Physical(
            vts_sim::sensor::Radiometry::for_profile(&cfg.profile).expect("preset"),
        );
        cfg.threads = 1;
        let mut sim = Simulator::new(cfg).expect("sim");
        let mut out: Vec<_> = order
            .iter()
            .map(|&i| sim.render(i).expect("frame"))
            .collect();
        out.sort_by_key(|(f, _)| f.sequence);
        out
    };
    let n = Simulator::new(reference_config())
        .expect("sim")
        .frame_count();
    let forward: Vec<u64> = (0..n).step_by(5).collect();
    let mut shuffled = forward.clone();
    shuffled.reverse();
    shuffled.swap(1, 4);
    assert_eq!(render(&forward), render(&shuffled));
}

#[test]
fn the_ideal_sensor_reports_the_fingertip_where_the_truth_puts_it() {
    let mut sim = Simulator::new(reference_config()).expect("sim");
    let enc = sim.config().profile.encoding;
    let k = sim.config().profile.intrinsics;
    let mut checked = 0;
    for i in 0..sim.frame_count() {
        let (frame, truth) = sim.render(i).expect("frame");
        for hand in &truth.hands {
            let Some([u, v]) = hand.fingertip_px.filter(|_| hand.fingertip_visible) else {
                continue;
            };
            // Some pixel next to the projected tip sees the finger within its radius of the
            // tip point (the tip itself may lie on the silhouette), labelled as a hand.
            let tip = glam::Vec3::from(hand.fingertip_m);
            let near = (-1i32..=1)
                .flat_map(|dy| (-1i32..=1).map(move |dx| (dx, dy)))
                .any(|(dx, dy)| {
                    let (x, y) = (
                        (u.round() as i32 + dx) as u32,
                        (v.round() as i32 + dy) as u32,
                    );
                    let Some(d) = frame.metres(x, y) else {
                        return false;
                    };
                    let p = glam::Vec3::from(k.point_from_depth(
                        x as f32,
                        y as f32,
                        d,
                        DepthKind::Radial,
                    ));
                    let label = truth.labels[(y * frame.width() + x) as usize];
                    p.distance(tip) < 0.015 + enc.half_step_m()
                        && (label == Label::LeftHand as u8 || label == Label::RightHand as u8)
                });
            assert!(
                near,
                "frame {i}: no hand pixel near the visible fingertip {tip}"
            );
            checked += 1;
        }
    }
    assert!(checked > 30, "only {checked} visible fingertips checked");
}

#[test]
fn a_z_profile_reports_z_and_a_radial_profile_reports_radial() {
    let mut cfg = reference_config();
    cfg.profile = SensorProfile::kinect_v2();
    let mut sim = Simulator::new(cfg).expect("sim");
    let (frame, _) = sim.render(10).expect("frame");
    let k = sim.config().profile.intrinsics;
    // The back wall is the plane z = 2.8: a z profile reads 2.8 everywhere it is seen.
    let corner = frame.metres(5, 212).expect("wall at the left edge");
    assert!((corner - 2.8).abs() < 0.002, "{corner}");
    let mut cfg = reference_config();
    cfg.profile.kind = DepthKind::Radial;
    cfg.profile.encoding = vts_camera::DepthEncoding::Unit16 { unit_m: 0.0001 };
    cfg.profile.max_range_m = 6.0;
    let mut sim = Simulator::new(cfg).expect("sim");
    let (frame, _) = sim.render(10).expect("frame");
    let r = frame.metres(2, 2).expect("wall");
    let _ = k;
    let kz = sim.config().profile.intrinsics;
    assert!((r - kz.z_to_radial(2.0, 2.0, 2.8)).abs() < 0.001, "{r}");
    assert!(
        r > 2.8 + 0.1,
        "a corner pixel's radial distance exceeds the wall's z: {r}"
    );
}

#[test]
fn the_zcam_window_clips_what_lies_outside_it() {
    let mut cfg = reference_config();
    cfg.scene.room.wall_distance_m = 3.5;
    let mut sim = Simulator::new(cfg).expect("sim");
    let (frame, truth) = sim.render(5).expect("frame");
    // The wall at 3.5 m is beyond the 3.0 m window: no return there, but the person is seen.
    assert_eq!(frame.raw(3, 3), Some(0));
    assert!(frame.valid_count() > 5_000);
    assert!(
        truth
            .labels
            .iter()
            .filter(|&&l| l == Label::Body as u8)
            .count()
            > 5_000
    );
}

#[test]
fn bad_configurations_are_errors_not_panics() {
    let mut cfg = reference_config();
    cfg.duration_s = -1.0;
    assert!(Simulator::new(cfg)
        .expect_err("negative duration")
        .to_string()
        .contains("duration_s"));
    let mut cfg = reference_config();
    cfg.planes.push(vts_sim::TouchPlane {
        normal: [0.0, 0.0, -1.0],
        offset_m: 0.5,
    });
    assert!(Simulator::new(cfg)
        .expect_err("plane")
        .to_string()
        .contains("in front of the camera"));
    let mut cfg = reference_config();
    cfg.scene.people[0].position_m = [0.0, -1.0];
    assert!(Simulator::new(cfg)
        .expect_err("behind")
        .to_string()
        .contains("position_m"));
}

/// Another noise seed over the same rays gives the frame a simulator seeded with it gives
/// (zcam, and a 20 MHz camera with staggered phase images), and a different one.
#[test]
fn remeasuring_with_another_noise_seed_is_rendering_with_it() {
    let physical = |profile: &str, phase_interval_s: Option<f32>| {
        let mut cfg = reference_config();
        cfg.profile = SensorProfile::preset(profile).expect("profile");
        cfg.sensor = vts_sim::sensor::SensorModel::Physical(
            vts_sim::sensor::Radiometry::for_profile(&cfg.profile).expect("preset"),
        );
        cfg.phase_interval_s = phase_interval_s;
        cfg.threads = 1;
        cfg
    };
    for (profile, phases) in [("zcam", None), ("cw20", Some(0.004))] {
        let mut shared = Simulator::new(physical(profile, phases)).expect("sim");
        let mut alone = Simulator::new(physical(profile, phases)).expect("sim");
        alone.set_noise_seed(99);
        let mut again = shared.blank_frame().expect("frame");
        for i in (0..shared.frame_count()).step_by(9) {
            let (first, _) = shared.render(i).expect("frame");
            shared.remeasure_into(i, 99, &mut again).expect("remeasure");
            let (want, _) = alone.render(i).expect("frame");
            assert!(again == want, "{profile} frame {i}: remeasured differs");
            assert!(
                first != want,
                "{profile} frame {i}: the noise seed changes nothing"
            );
        }
    }
}
