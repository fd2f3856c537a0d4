//! The Kinect v2 preset's depth noise against the published measurement of the real
//! camera: Fankhauser et al. 2015 ("Kinect v2 for mobile robot navigation: evaluation and
//! modeling", ICAR), axial noise
//!
//! ```text
//! σ_z(z, θ) = 1.5 − 0.5·z + 0.3·z² + 0.1·z^1.5 · θ² / (π/2 − θ)²   mm   (z in m, θ incidence)
//! ```
//!
//! measured by Monte Carlo: a surface of albedo 0.8 (a white target, assumed) at z and θ,
//! many noise draws of the sensor model on the central pixels.
//!
//! Where they agree: from 1.5 m to 4 m, 0° to 40°, within 15 %. Where they do not, and
//! why:
//! - at 60°, from 2.5 m on, the model reads 10–27 % below the fit: the shot-noise model's
//!   σ grows as 1/√cos θ (the return falls as cos θ), the fit's empirical
//!   θ²/(π/2 − θ)² term faster. The test holds it within 30 % below to 15 % above.
//! - nearer than 1.5 m the shot-noise model falls 25–40 % below the fit (σ ∝ 1/√a grows
//!   with distance, while the fit flattens at about 1.2 mm: its constant and linear terms
//!   hold noise that is not the photons', such as the camera's own filtering, quantisation
//!   and temporal drift, which the simulator does not model). The test holds the model
//!   below the fit there, so a change that made it noisier than the real camera would
//!   show.

use glam::Quat;
use vts_camera::{DepthFrame, SensorProfile};
use vts_sim::raycast::{Hit, RayGrid};
use vts_sim::sensor::{Radiometry, SensorInputs, SensorModel, SensorOutputs};

const SIDE: u32 = 16;
const FRAMES: u64 = 60;

fn fankhauser_mm(z: f32, theta: f32) -> f32 {
    let half_pi = std::f32::consts::FRAC_PI_2;
    1.5 - 0.5 * z + 0.3 * z * z + 0.1 * z.powf(1.5) * theta * theta / (half_pi - theta).powi(2)
}

/// σ of the reported z over noise draws, mm: a plane at depth `z` seen at incidence
/// `theta` by a `SIDE`² patch of central pixels.
fn measured_mm(z: f32, theta: f32) -> f32 {
    let profile = SensorProfile::kinect_v2();
    let k = profile.intrinsics;
    // The patch at the image centre: the same focal length, a small image.
    let k = vts_camera::Intrinsics {
        cx: (SIDE as f32 - 1.0) / 2.0,
        cy: (SIDE as f32 - 1.0) / 2.0,
        ..k
    };
    let grid = RayGrid::new(&k, SIDE, SIDE, 1);
    let hits: Vec<Option<Hit>> = (0..grid.len())
        .map(|i| {
            let dir = grid.dir(i);
            let normal = Quat::from_rotation_x(theta) * -dir;
            Some(Hit {
                distance: z / dir.z,
                object: 0,
                normal: normal.normalize(),
            })
        })
        .collect();
    let model = SensorModel::Physical(Radiometry::for_profile(&profile).expect("preset"));
    let mut frame =
        DepthFrame::new_invalid(SIDE, SIDE, profile.encoding, profile.kind).expect("frame");
    let mut out = SensorOutputs::default();
    let n = (SIDE * SIDE) as usize;
    let (mut sum, mut sum_sq) = (vec![0.0f64; n], vec![0.0f64; n]);
    for f in 0..FRAMES {
        let inputs = SensorInputs {
            profile: &profile,
            grid: &grid,
            hits: &hits,
            phase_hits: None,
            multipath: None,
            albedo: &[0.8],
            seed: 3,
            frame: f,
            edge_filter: None,
        };
        model
            .measure(&inputs, &mut frame, &mut out)
            .expect("measure");
        for p in 0..n {
            let d = frame
                .metres(p as u32 % SIDE, p as u32 / SIDE)
                .expect("a white target is always reported") as f64;
            sum[p] += d;
            sum_sq[p] += d * d;
        }
    }
    let m = FRAMES as f64;
    let var: f64 = (0..n)
        .map(|p| (sum_sq[p] - sum[p] * sum[p] / m) / (m - 1.0))
        .sum::<f64>()
        / n as f64;
    (var.sqrt() * 1000.0) as f32
}

#[test]
fn kinect_v2_noise_follows_fankhauser_from_1_5_to_4_m() {
    let mut worst = 0.0f32;
    for z in [0.8f32, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0] {
        for deg in [0.0f32, 20.0, 40.0, 60.0] {
            let theta = deg.to_radians();
            let (model, real) = (measured_mm(z, theta), fankhauser_mm(z, theta));
            let ratio = model / real;
            eprintln!("z {z:.1} m, θ {deg:>2}°: model {model:.2} mm, Fankhauser {real:.2} mm, ratio {ratio:.3}");
            if z >= 1.5 && deg <= 40.0 {
                worst = worst.max((ratio - 1.0).abs());
                assert!(
                    (ratio - 1.0).abs() <= 0.15,
                    "z {z} m, θ {deg}°: {model:.2} mm against {real:.2} mm"
                );
            } else if z >= 1.5 {
                assert!(
                    ratio > 0.70 && ratio < 1.15,
                    "z {z} m, θ {deg}°: {model:.2} mm against {real:.2} mm"
                );
            } else {
                assert!(ratio < 1.0, "z {z} m, θ {deg}°: the model ({model:.2} mm) is noisier than the camera ({real:.2} mm)");
            }
        }
    }
    eprintln!(
        "worst relative difference from 1.5 to 4 m, 0–40°: {:.1} %",
        worst * 100.0
    );
}
