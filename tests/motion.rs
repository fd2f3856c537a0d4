//! The library's people move as people can: no move between two scripted targets or from
//! and to rest (one gesture to the next, or within a gesture other than a flick) takes a
//! fingertip faster than [`MAX_FINGERTIP_SPEED_MPS`], with a margin for the arm's inverse
//! kinematics.
//!
//! Raising a hand from rest and lowering it are held to it too: the arm blends from (and to)
//! the resting pose itself.

use vts::scenario::Scenario;
use vts_sim::script::MAX_FINGERTIP_SPEED_MPS;
use vts_sim::{Scene, Side};

/// Samples per second: fine enough to see a one-frame jump at 30 fps as a speed.
const RATE_HZ: f32 = 240.0;

/// The eased key path bounds the target's speed; the IK that follows it can add a little
/// (the wrist turning as the reach direction changes).
const IK_MARGIN: f32 = 1.25;

fn fastest_fingertip(path: &std::path::Path) -> (f32, f32) {
    let sc = Scenario::load(path).expect("scenario");
    let cfg = sc.sim_config(1).expect("sim config");
    let mut scene = Scene::build(&cfg.scene, cfg.duration_s, cfg.seed).expect("scene");
    let mut out = Vec::new();
    let (mut fastest, mut at) = (0.0f32, 0.0f32);
    let mut last: Option<[glam::Vec3; 2]> = None;
    let steps = (cfg.duration_s * RATE_HZ) as usize;
    for i in 0..=steps {
        let t = i as f32 / RATE_HZ;
        scene.pose(t, &mut out);
        let Some(user) = scene.user() else {
            return (0.0, 0.0);
        };
        let tips = Side::BOTH.map(|s| user.model.index_tip_world(&user.world, s));
        if let Some(prev) = last {
            for k in 0..2 {
                let seg = user.tracks()[k].sample(t);
                let before = user.tracks()[k].sample(t - 1.0 / RATE_HZ);
                // Either sample moving: the step from rest into a raise counts too.
                let moving = [seg, before]
                    .iter()
                    .any(|s| s.from.is_some() || s.to.is_some());
                if !moving {
                    continue;
                }
                let v = tips[k].distance(prev[k]) * RATE_HZ;
                if v > fastest {
                    (fastest, at) = (v, t);
                }
            }
        }
        last = Some(tips);
    }
    (fastest, at)
}

#[test]
fn no_library_scenario_moves_a_fingertip_faster_than_a_person() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut checked = 0;
    let mut entries: Vec<_> = std::fs::read_dir(&dir)
        .expect("scenarios folder")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    entries.sort();
    let mut too_fast = Vec::new();
    for path in entries {
        let text = std::fs::read_to_string(&path).expect("read");
        // A flick is a deliberately sudden move (at least 2 m/s).
        if text.contains("\"flick\"") {
            continue;
        }
        let (v, t) = fastest_fingertip(&path);
        eprintln!(
            "{}: fastest fingertip {v:.2} m/s at {t:.2} s",
            path.display()
        );
        if v > MAX_FINGERTIP_SPEED_MPS * IK_MARGIN {
            too_fast.push(format!("{}: {v:.2} m/s at {t:.2} s", path.display()));
        }
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} scenarios checked");
    assert!(too_fast.is_empty(), "faster than a person: {too_fast:#?}");
}
