//! A turned camera (`[camera]` pitch, yaw, roll) sees the room where geometry puts it, and
//! the ground truth it reports is in its own frame: the fingertip the truth projects into
//! the image is where the hand was rendered.

use vts::scenario::Scenario;
use vts_sim::{Label, Side, Simulator};

fn scenario(camera: &str, people: &str) -> Scenario {
    let text = format!(
        r#"
name = "pose"
seed = 1
duration_s = 0.2

[sensor]
profile = "kinect-v2"
model = "ideal"

[room]
camera_height_m = 1.3
wall_distance_m = 3.2
width_m = 5.0

[camera]
{camera}

[touch]
hover_m = 1.0
touch_m = 0.9
{people}
"#
    );
    Scenario::parse(&text, "pose.toml").expect("scenario")
}

/// The user at `z_m`, holding the right fingertip still at `at` (level frame).
fn holding(z_m: f32, at: [f32; 3]) -> String {
    format!(
        "[[people]]\nposition_m = [0.0, {z_m}]\nsway_m = 0.0\n[[people.gestures]]\nkind = \"hold\"\nhand = \"right\"\nat = {at:?}\nstart_s = 0.0\nduration_s = 1.0\n"
    )
}

/// Frame `i` and the truth of the user's right hand in it.
fn right_hand(s: &Scenario, i: u64) -> (vts_sim::Truth, vts_sim::HandTruth) {
    let mut sim = Simulator::new(s.sim_config(1).expect("cfg")).expect("sim");
    let (_, truth) = sim.render(i).expect("render");
    let hand = truth
        .hands
        .iter()
        .find(|h| h.side == Side::Right)
        .expect("right hand")
        .clone();
    (truth, hand)
}

/// The z depth at the image centre, m.
fn centre_depth(s: &Scenario) -> f32 {
    let mut sim = Simulator::new(s.sim_config(1).expect("cfg")).expect("sim");
    let (f, _) = sim.render(0).expect("render");
    // kinect-v2's principal point is the centre of pixel (255.5, 211.5): average the four.
    let px = [(255, 211), (256, 211), (255, 212), (256, 212)];
    px.iter()
        .map(|&(x, y)| f.metres(x, y).expect("depth"))
        .sum::<f32>()
        / 4.0
}

#[test]
fn a_camera_pitched_down_sees_the_floor_and_one_turned_right_the_side_wall() {
    let level = centre_depth(&scenario("", ""));
    assert!(
        (level - 3.2).abs() < 0.01,
        "level: the back wall, {level} m"
    );
    // 30° down from 1.3 m: the optical axis meets the floor 1.3 / sin 30° = 2.6 m away.
    let down = centre_depth(&scenario("pitch_deg = 30.0", ""));
    assert!(
        (down - 2.6).abs() < 0.01,
        "pitched down: the floor, {down} m"
    );
    // Turned 90° right: the side wall 2.5 m away.
    let right = centre_depth(&scenario("yaw_deg = 90.0", ""));
    assert!(
        (right - 2.5).abs() < 0.01,
        "turned right: the side wall, {right} m"
    );
    // Roll turns the image about the optical axis, not where the axis points.
    let rolled = centre_depth(&scenario("roll_deg = 25.0", ""));
    assert!((rolled - 3.2).abs() < 0.01, "rolled: {rolled} m");
}

#[test]
fn the_truth_of_a_turned_camera_is_in_its_own_frame() {
    let people = holding(1.6, [-0.15, 0.1, 1.2]);
    for camera in ["pitch_deg = 12.0", "yaw_deg = -8.0\nroll_deg = 15.0", ""] {
        let s = scenario(camera, &people);
        let (truth, hand) = right_hand(&s, 4);
        let [u, v] = hand
            .fingertip_px
            .expect("the fingertip is in front of the camera");
        let w = 512;
        // Within 3 px of the projected fingertip the rendered labels show the right hand.
        let near = (-3i32..=3)
            .flat_map(|dy| (-3i32..=3).map(move |dx| (dx, dy)))
            .any(|(dx, dy)| {
                let (x, y) = (u.round() as i32 + dx, v.round() as i32 + dy);
                (0..512).contains(&x)
                    && (0..424).contains(&y)
                    && truth.labels[(y * w + x) as usize] == Label::RightHand as u8
            });
        assert!(
            near,
            "[camera] {camera}: no right-hand pixel near the truth's fingertip {u},{v}"
        );
        assert!(hand.fingertip_visible, "[camera] {camera}");
    }
}

#[test]
fn a_turned_camera_with_multipath_is_refused_by_key() {
    let mut s = scenario("pitch_deg = 10.0", "");
    s.sensor.model = vts::scenario::ModelChoice::Physical;
    s.sensor.multipath = true;
    let err = Simulator::new(s.sim_config(1).expect("cfg"))
        .expect_err("refused")
        .to_string();
    assert!(err.contains("multipath"), "{err}");
}

#[test]
fn touch_planes_given_in_the_room_stay_upright_when_the_camera_tilts() {
    // The fingertip held 0.85 m from the camera along the floor, the planes 1.0 and 0.9 m
    // along the floor: 5 cm through the touch plane in the room, however the camera looks.
    let people = holding(1.45, [-0.1, 0.05, 0.85]);
    for camera in [
        "pitch_deg = 20.0",
        "pitch_deg = 12.0\nyaw_deg = -8.0\nroll_deg = 5.0",
    ] {
        let text = scenario(camera, &people);
        let mut room = text.clone();
        room.touch.frame = vts::scenario::PlaneFrame::Room;
        let planes = room.planes();
        let n = glam::Vec3::from(planes[1].normal);
        let axis = text
            .camera
            .level_to_camera()
            .transform_vector3(glam::Vec3::Z);
        assert!(
            n.distance(axis) < 1e-5,
            "{camera}: the plane turns with the floor's z: {n}"
        );
        let d = right_hand(&room, 3).1.plane_distance_m[1];
        assert!(
            (d + 0.05).abs() < 0.01,
            "{camera}: 5 cm through the room's touch plane: {d}"
        );
        if !camera.starts_with("pitch_deg = 20") {
            continue;
        }
        // Given in the camera's frame instead, the same planes are tilted in the room: 20°
        // down, the plane at 0.9 m along the axis lies 0.9 · cos 20° along the floor below.
        let hand = right_hand(&text, 3).1;
        assert!(
            (hand.plane_distance_m[1] + 0.05).abs() > 0.01,
            "{camera}: camera frame differs"
        );
    }
}
