//! `vts cloud`: a recorded frame as a PLY point cloud, whole or only the tracked hand, and
//! the hand's points lie around the ground-truth hand.

use vts::cloud::{cloud_of_frame, write_cloud};
use vts::evaluate::load_truth;
use vts::generate::generate;
use vts::scenario::{Scenario, DEFAULT_SCENARIO};
use vts::settings::Settings;
use vts_camera::recording::Recording;
use vts_camera::{PlyFormat, PointCloud};

#[test]
fn the_hand_cloud_surrounds_the_true_hand_and_the_full_cloud_has_every_sample() {
    let tmp = tempfile::tempdir().expect("tmp");
    let text = vts::scenario::cut_to(DEFAULT_SCENARIO, 1.2, "default").expect("cut");
    let sc = Scenario::parse(&text, "short").expect("scenario");
    let rec = tmp.path().join("rec");
    generate(&sc, &text, &rec, 0, Default::default(), &mut |_, _| {}).expect("generate");
    let truth = load_truth(&rec).expect("truth");
    let frame = Recording::open(&rec)
        .expect("open")
        .frame(30)
        .expect("frame");

    let all = cloud_of_frame(&rec, 30, None).expect("cloud");
    assert_eq!(all.len(), frame.valid_count());

    let (cfg, _) = Settings::default().for_recording(&rec).expect("config");
    let out = tmp.path().join("hand.ply");
    let n = write_cloud(
        &rec,
        30,
        Some(cfg),
        &out,
        PlyFormat::BinaryLittleEndian,
        Default::default(),
    )
    .expect("write");
    let hand = PointCloud::read_ply(&out).expect("read");
    assert_eq!(hand.len(), n);
    assert!(n > 100, "{n} hand points");
    // Every hand point lies within 30 cm of a true palm or fingertip of this frame (a hand
    // with its fingers and at most its forearm, 26 cm on the simulated body: at this frame
    // the arm points at the camera, pushing through the touch plane), and most within 12 cm.
    let anchors: Vec<[f32; 3]> = truth[30]
        .hands
        .iter()
        .flat_map(|h| [h.palm_m, h.fingertip_m])
        .collect();
    let near = |p: &[f32; 3]| {
        anchors
            .iter()
            .map(|a| ((p[0] - a[0]).powi(2) + (p[1] - a[1]).powi(2) + (p[2] - a[2]).powi(2)).sqrt())
            .fold(f32::INFINITY, f32::min)
    };
    let dists: Vec<f32> = hand.points.iter().map(near).collect();
    assert!(
        dists.iter().all(|&d| d < 0.30),
        "max {}",
        dists.iter().fold(0.0f32, |a, &b| a.max(b))
    );
    let close = dists.iter().filter(|&&d| d < 0.12).count();
    assert!(close * 10 >= n * 8, "{close} of {n} within 12 cm");
}
