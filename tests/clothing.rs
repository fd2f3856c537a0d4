//! What a person wears shows in the frame as it does on a real time-of-flight camera: a dark
//! shirt and dark hair return too little light at a distance and drop out, while the same
//! person in the default clothes is measured; the hair lies on the crown, above the face.

use vts::scenario::Scenario;
use vts_sim::{Label, Simulator};

fn scenario_text(clothing: &str) -> String {
    format!(
        r#"
name = "clothing"
seed = 3
duration_s = 0.2

[sensor]
profile = "kinect-v2"

[room]
wall_distance_m = 4.4

[touch]
hover_m = 2.0
touch_m = 1.9

[[people]]
position_m = [0.0, 3.6]
sway_m = 0.0

[people.clothing]
{clothing}
"#
    )
}

fn scenario(clothing: &str) -> Scenario {
    Scenario::parse(&scenario_text(clothing), "clothing.toml").expect("scenario")
}

/// Of the pixels the truth labels as the body: how many, how many have no depth, and the
/// topmost row that has any.
fn body_dropout(s: &Scenario) -> (usize, usize, usize) {
    let mut sim = Simulator::new(s.sim_config(1).expect("cfg")).expect("sim");
    let (frame, truth) = sim.render(0).expect("render");
    let w = frame.width() as usize;
    let (mut body, mut dropped, mut top) = (0, 0, usize::MAX);
    for (i, &l) in truth.labels.iter().enumerate() {
        if l != Label::Body as u8 {
            continue;
        }
        body += 1;
        top = top.min(i / w);
        if frame.metres((i % w) as u32, (i / w) as u32).is_none() {
            dropped += 1;
        }
    }
    (body, dropped, top)
}

#[test]
fn a_dark_shirt_and_dark_hair_drop_out_at_a_distance() {
    let plain = body_dropout(&scenario(""));
    let dark = body_dropout(&scenario(
        "shirt_albedo = 0.04\nsleeves = \"long\"\nhair_albedo = 0.04",
    ));
    eprintln!("default clothes: {plain:?}; dark: {dark:?} (body px, no depth, top row)");
    let frac = |(n, d, _): (usize, usize, usize)| d as f64 / n as f64;
    assert!(
        frac(plain) < 0.05,
        "the default clothes are measured at 3.6 m: {plain:?}"
    );
    assert!(
        frac(dark) > 0.3,
        "a black shirt, sleeves and hair drop out at 3.6 m: {dark:?}"
    );
    // The hair adds to the head: it sits on the crown, so the body starts higher.
    assert!(
        dark.2 < plain.2,
        "hair on the crown: top row {} vs {}",
        dark.2,
        plain.2
    );
}

#[test]
fn bad_clothing_is_refused_by_key() {
    for (clothing, key, value) in [
        ("sleeves = \"elbow\"", "people.clothing.sleeves", "elbow"),
        ("shirt_albedo = 2.0", "people.clothing.shirt_albedo", "2"),
        ("hair = 0.1", "hair", "unknown field"),
    ] {
        let e = Scenario::parse(&scenario_text(clothing), "c.toml").expect_err(clothing);
        let e = format!("{e:#}");
        assert!(
            e.contains("c.toml") && e.contains(key) && e.contains(value),
            "{clothing}: {e}"
        );
    }
}
