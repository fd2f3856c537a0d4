//! Point clouds of simulated frames keep the geometry: a wall at 1.5 m back-projects to a
//! plane at 1.5 m, flat within the sensor's predicted σ, for a radial (cw20) and a z
//! (Kinect v2) profile.

use vts_camera::{DepthKind, PointCloud, SensorProfile};
use vts_sim::room::RoomSpec;
use vts_sim::sensor::{Radiometry, SensorModel};
use vts_sim::{SceneSpec, SimConfig, Simulator};

fn wall_frame(profile: SensorProfile) -> (vts_camera::DepthFrame, vts_sim::Truth, SensorProfile) {
    let sensor = SensorModel::Physical(Radiometry::for_profile(&profile).expect("preset"));
    let cfg = SimConfig {
        profile: profile.clone(),
        sensor,
        rays_per_pixel_axis: 1,
        scene: SceneSpec {
            room: RoomSpec {
                wall_distance_m: 1.5,
                wall_albedo: Some(0.8),
                side_walls: false,
                ..RoomSpec::default()
            },
            people: vec![],
            props: vec![],
            detail: 0.5,
            camera: Default::default(),
        },
        planes: vec![],
        duration_s: 1.0 / profile.fps,
        seed: 21,
        threads: 0,
        phase_interval_s: None,
        multipath_patches: None,
        edge_filter: None,
    };
    let mut sim = Simulator::new(cfg).expect("sim");
    let (frame, truth) = sim.render(0).expect("frame");
    (frame, truth, profile)
}

/// Least-squares plane z = a·x + b·y + c: (unit normal toward the camera, distance, RMS
/// distance of the points from it).
fn fit_plane(points: &[[f32; 3]]) -> ([f64; 3], f64, f64) {
    let mut m = [[0.0f64; 3]; 3];
    let mut r = [0.0f64; 3];
    for p in points {
        let row = [p[0] as f64, p[1] as f64, 1.0];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += row[i] * row[j];
            }
            r[i] += row[i] * p[2] as f64;
        }
    }
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&m);
    let solve = |k: usize| {
        let mut mk = m;
        for i in 0..3 {
            mk[i][k] = r[i];
        }
        det(&mk) / d
    };
    let (a, b, c) = (solve(0), solve(1), solve(2));
    let norm = (a * a + b * b + 1.0).sqrt();
    let rms = (points
        .iter()
        .map(|p| ((p[2] as f64 - a * p[0] as f64 - b * p[1] as f64 - c) / norm).powi(2))
        .sum::<f64>()
        / points.len() as f64)
        .sqrt();
    ([a / norm, b / norm, -1.0 / norm], c / norm, rms)
}

#[test]
fn a_wall_at_1_5_m_stays_a_plane_at_1_5_m_within_sigma() {
    for (profile, kind) in [
        (SensorProfile::cw20(), DepthKind::Radial),
        (SensorProfile::kinect_v2(), DepthKind::Z),
    ] {
        let (frame, truth, profile) = wall_frame(profile);
        assert_eq!(frame.kind(), kind);
        let (w, h) = (frame.width() as usize, frame.height() as usize);
        // The central half of the image, where only the wall is seen.
        let mask: Vec<bool> = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                x >= w / 4 && x < 3 * w / 4 && y >= h / 4 && y < 3 * h / 4
            })
            .collect();
        let cloud =
            PointCloud::from_frame(&frame, &profile.intrinsics, Some(&mask)).expect("cloud");
        assert!(
            cloud.len() > w * h / 5,
            "{}: {} points",
            profile.name,
            cloud.len()
        );
        let (normal, distance, rms) = fit_plane(&cloud.points);
        // Predicted spread along the normal: each sample's σ along its ray, projected.
        let k = &profile.intrinsics;
        let predicted = (cloud
            .pixels
            .iter()
            .map(|&[u, v]| {
                let s = truth.sigma_m[v as usize * w + u as usize] as f64;
                let cos = k.ray_unit(u as f32, v as f32)[2] as f64;
                (s * cos).powi(2)
            })
            .sum::<f64>()
            / cloud.len() as f64)
            .sqrt();
        let tilt_deg = normal[2].abs().acos().to_degrees();
        println!(
            "{}: {} points, distance {distance:.5} m, tilt {tilt_deg:.3} deg, rms {:.2} mm, predicted sigma {:.2} mm",
            profile.name,
            cloud.len(),
            rms * 1e3,
            predicted * 1e3
        );
        assert!(
            (distance - 1.5).abs() < 3.0 * predicted / (cloud.len() as f64).sqrt() + 1e-3,
            "{}: plane at {distance} m",
            profile.name
        );
        assert!(
            tilt_deg < 0.2,
            "{}: plane tilted {tilt_deg} deg",
            profile.name
        );
        // Quantisation (1 mm steps) adds (1 mm)²/12 to the variance.
        let expected = (predicted * predicted + 1e-6 / 12.0).sqrt();
        assert!(
            (rms / expected - 1.0).abs() < 0.1,
            "{}: rms {rms} against {expected}",
            profile.name
        );
    }
}
