//! The interaction world (rapier3d): a table, a phone-sized panel on a vertical hinge, a
//! free box, and one kinematic sphere per hand that follows where the hand is.
//!
//! World frame: metres, origin at the centre of the table top, x to the user's right, y up,
//! z toward the user (gravity −y). The hands move the objects only through rapier's
//! contacts: each hand is a kinematic body whose next position is set every physics step
//! (rapier gives it the velocity that implies), and the phone and box are dynamic bodies
//! whose poses are only read. The world steps at a fixed rate with a fixed order of
//! insertion, so the same inputs give the same trajectory.

use glam::{Quat, Vec3};
use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

/// The table, phone and box: sizes and where they stand (world frame, m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Layout {
    /// Table top half extents along x and z.
    #[serde(default = "table_half")]
    pub table_half_m: [f32; 2],
    /// Where the phone's hinge meets the table top (x, z); the hinge is vertical.
    #[serde(default = "phone_at")]
    pub phone_at_m: [f32; 2],
    /// The phone's half extents: thickness (x), height (y), width (z) when unturned, so it
    /// stands edge-on to the user.
    #[serde(default = "phone_half")]
    pub phone_half_m: [f32; 3],
    /// Where the box stands on the table (x, z).
    #[serde(default = "box_at")]
    pub box_at_m: [f32; 2],
    /// The box's half edge.
    #[serde(default = "box_half")]
    pub box_half_m: f32,
    /// Radius of each hand's sphere.
    #[serde(default = "hand_radius")]
    pub hand_radius_m: f32,
}

fn table_half() -> [f32; 2] {
    [0.45, 0.2]
}
fn phone_at() -> [f32; 2] {
    [-0.12, 0.0]
}
fn phone_half() -> [f32; 3] {
    [0.004, 0.075, 0.0375]
}
fn box_at() -> [f32; 2] {
    [0.15, -0.08]
}
fn box_half() -> f32 {
    0.04
}
fn hand_radius() -> f32 {
    0.03
}

impl Default for Layout {
    fn default() -> Self {
        Self {
            table_half_m: table_half(),
            phone_at_m: phone_at(),
            phone_half_m: phone_half(),
            box_at_m: box_at(),
            box_half_m: box_half(),
            hand_radius_m: hand_radius(),
        }
    }
}

impl Layout {
    /// Checks sizes and that the phone and the box stand on the table, apart.
    pub fn validate(&self) -> Result<(), String> {
        let positive = |v: f32, lo: f32, hi: f32| v.is_finite() && v >= lo && v <= hi;
        let [tx, tz] = self.table_half_m;
        if !(positive(tx, 0.05, 2.0) && positive(tz, 0.05, 2.0)) {
            return Err(format!(
                "table_half_m {:?}; expected 0.05 to 2 m each",
                self.table_half_m
            ));
        }
        if !self.phone_half_m.iter().all(|&h| positive(h, 0.002, 0.3)) {
            return Err(format!(
                "phone_half_m {:?}; expected 2 mm to 0.3 m each",
                self.phone_half_m
            ));
        }
        if !positive(self.box_half_m, 0.01, 0.3) || !positive(self.hand_radius_m, 0.01, 0.1) {
            return Err(format!(
                "box_half_m {} / hand_radius_m {}; expected 1 to 30 cm / 1 to 10 cm",
                self.box_half_m, self.hand_radius_m
            ));
        }
        let on_table = |[x, z]: [f32; 2], r: f32| x.abs() + r <= tx && z.abs() + r <= tz;
        let phone_r = self.phone_half_m[0].max(self.phone_half_m[2]);
        if !on_table(self.phone_at_m, phone_r) {
            return Err(format!(
                "phone_at_m {:?} is not on the table",
                self.phone_at_m
            ));
        }
        if !on_table(self.box_at_m, self.box_half_m) {
            return Err(format!("box_at_m {:?} is not on the table", self.box_at_m));
        }
        let gap = Vec3::new(
            self.phone_at_m[0] - self.box_at_m[0],
            0.0,
            self.phone_at_m[1] - self.box_at_m[1],
        )
        .length();
        if gap < phone_r + self.box_half_m * 1.5 + 0.01 {
            return Err(format!(
                "phone_at_m {:?} and box_at_m {:?} overlap",
                self.phone_at_m, self.box_at_m
            ));
        }
        Ok(())
    }
}

/// Poses of the moving objects after a step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WorldState {
    /// The phone's turn about its hinge, degrees, unwrapped (counted past ±180°).
    pub phone_deg: f32,
    /// The box's centre, world frame, m.
    pub box_m: [f32; 3],
    /// The box's orientation (x, y, z, w).
    pub box_rot: [f32; 4],
    /// Each hand's sphere centre (left, right), world frame, m.
    pub hands_m: [[f32; 3]; 2],
}

/// Physics steps per camera frame.
pub const SUBSTEPS: usize = 8;

/// The rapier world.
pub struct World {
    physics: PhysicsWorld,
    phone: RigidBodyHandle,
    boxed: RigidBodyHandle,
    hands: [RigidBodyHandle; 2],
    hand_at: [Vec3; 2],
    /// The phone's turn so far, unwrapped, and its last wrapped angle.
    phone_turn: f32,
    phone_last: f32,
    layout: Layout,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("layout", &self.layout)
            .field("state", &self.state())
            .finish_non_exhaustive()
    }
}

/// Where a hand waits before it is first seen: below the table, behind its user edge.
pub fn parked(layout: &Layout, side: usize) -> Vec3 {
    Vec3::new(
        if side == 0 { -0.3 } else { 0.3 },
        -0.5,
        layout.table_half_m[1] + 0.5,
    )
}

impl World {
    /// A world with the objects at rest where `layout` puts them, stepping at `fps` ×
    /// [`SUBSTEPS`] Hz.
    pub fn new(layout: &Layout, fps: f32) -> Self {
        let mut w = PhysicsWorld::new();
        w.gravity = Vector::new(0.0, -9.81, 0.0);
        w.integration_parameters.dt = 1.0 / (fps.max(1.0) * SUBSTEPS as f32);
        let [tx, tz] = layout.table_half_m;
        // Table (fixed), 4 cm thick, top at y = 0; a floor 0.75 m below.
        w.insert(
            RigidBodyBuilder::fixed().translation(Vector::new(0.0, -0.02, 0.0)),
            ColliderBuilder::cuboid(tx, 0.02, tz).friction(0.6),
        );
        w.insert(
            RigidBodyBuilder::fixed().translation(Vector::new(0.0, -0.8, 0.0)),
            ColliderBuilder::cuboid(5.0, 0.05, 5.0).friction(0.6),
        );
        // Phone: a thin panel turning about a vertical hinge through its centre, clear of
        // the table top by 2 mm so only the hands touch it.
        let [px, pz] = layout.phone_at_m;
        let ph = layout.phone_half_m;
        let centre = Vector::new(px, ph[1] + 0.002, pz);
        let anchor = w.insert_body(RigidBodyBuilder::fixed().translation(centre));
        let (phone, _) = w.insert(
            RigidBodyBuilder::dynamic()
                .translation(centre)
                .angular_damping(3.0)
                // A hand may come after a long rest: a sleeping body would ignore it.
                .can_sleep(false)
                .ccd_enabled(true),
            ColliderBuilder::cuboid(ph[0], ph[1], ph[2])
                .density(600.0)
                .friction(0.4),
        );
        w.insert_impulse_joint(anchor, phone, RevoluteJointBuilder::new(Vector::Y));
        // Box: free on the table.
        let [bx, bz] = layout.box_at_m;
        let b = layout.box_half_m;
        let (boxed, _) = w.insert(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(bx, b, bz))
                .can_sleep(false)
                .ccd_enabled(true),
            ColliderBuilder::cuboid(b, b, b)
                .density(300.0)
                .friction(0.5),
        );
        let hands = [0, 1].map(|side| {
            let at = parked(layout, side);
            w.insert(
                RigidBodyBuilder::kinematic_position_based()
                    .translation(Vector::new(at.x, at.y, at.z)),
                ColliderBuilder::ball(layout.hand_radius_m).friction(0.7),
            )
            .0
        });
        Self {
            physics: w,
            phone,
            boxed,
            hands,
            hand_at: [parked(layout, 0), parked(layout, 1)],
            phone_turn: 0.0,
            phone_last: 0.0,
            layout: *layout,
        }
    }

    /// The layout it was built from.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// One camera frame: each hand moves in a straight line from where it was to `hands`
    /// (`None`: stays) over [`SUBSTEPS`] physics steps.
    pub fn step_frame(&mut self, hands: [Option<Vec3>; 2]) -> WorldState {
        let from = self.hand_at;
        let to = [0, 1].map(|s| hands[s].unwrap_or(from[s]));
        for k in 1..=SUBSTEPS {
            let f = k as f32 / SUBSTEPS as f32;
            for s in 0..2 {
                let p = from[s].lerp(to[s], f);
                if let Some(b) = self.physics.bodies.get_mut(self.hands[s]) {
                    b.set_next_kinematic_translation(Vector::new(p.x, p.y, p.z));
                }
            }
            self.physics.step();
            self.track_phone();
        }
        self.hand_at = to;
        self.state()
    }

    fn track_phone(&mut self) {
        let Some(b) = self.physics.bodies.get(self.phone) else {
            return;
        };
        let q = b.rotation();
        let q = Quat::from_xyzw(q.x, q.y, q.z, q.w);
        // The hinge keeps the rotation about y: its angle, then unwrapped step by step.
        let (axis, angle) = q.to_axis_angle();
        let a = angle * axis.y.signum();
        let mut d = a - self.phone_last;
        while d > std::f32::consts::PI {
            d -= std::f32::consts::TAU;
        }
        while d < -std::f32::consts::PI {
            d += std::f32::consts::TAU;
        }
        self.phone_turn += d;
        self.phone_last = a;
    }

    /// The current poses.
    pub fn state(&self) -> WorldState {
        let (box_m, box_rot) =
            self.physics
                .bodies
                .get(self.boxed)
                .map_or(([0.0; 3], [0.0, 0.0, 0.0, 1.0]), |b| {
                    let p = b.translation();
                    let q = b.rotation();
                    ([p.x, p.y, p.z], [q.x, q.y, q.z, q.w])
                });
        WorldState {
            phone_deg: self.phone_turn.to_degrees(),
            box_m,
            box_rot,
            hands_m: self.hand_at.map(|p| p.to_array()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `frames` frames with the right hand on `path(frame)`, the left parked.
    fn run(frames: usize, path: impl Fn(usize) -> Vec3) -> Vec<WorldState> {
        let mut w = World::new(&Layout::default(), 30.0);
        (0..frames)
            .map(|i| w.step_frame([None, Some(path(i))]))
            .collect()
    }

    #[test]
    fn objects_rest_where_they_stand_when_nothing_touches_them() {
        let states = run(60, |_| Vec3::new(0.3, -0.5, 0.7));
        let last = states[59];
        assert!(last.phone_deg.abs() < 0.5, "{}", last.phone_deg);
        let l = Layout::default();
        assert!(
            (last.box_m[1] - l.box_half_m).abs() < 0.003,
            "{:?}",
            last.box_m
        );
        assert!((last.box_m[0] - l.box_at_m[0]).abs() < 0.003);
    }

    #[test]
    fn a_sweep_through_the_phones_near_half_turns_it_past_90_degrees() {
        let l = Layout::default();
        let (x0, z) = (l.phone_at_m[0] - 0.2, l.phone_at_m[1] + 0.02);
        // 0.4 m in 15 frames (0.8 m/s) at mid-height, then away above.
        let states = run(75, |i| {
            let f = (i as f32 / 15.0).min(1.0);
            Vec3::new(x0 + 0.4 * f, l.phone_half_m[1], z)
                + Vec3::new(0.0, 0.2 * ((i as f32 - 15.0).max(0.0) / 10.0).min(1.0), 0.0)
        });
        let turn = states.iter().map(|s| s.phone_deg.abs()).fold(0.0, f32::max);
        assert!(turn > 90.0, "turned {turn} deg");
        // It stays on its hinge.
        assert!(states.iter().all(|s| s.box_m[1] > 0.0));
    }

    /// After a long rest (no sleeping body ignores the hand) a sweep turns the phone, which
    /// then slows to a stop on its damped hinge.
    #[test]
    fn after_a_rest_a_sweep_turns_the_phone_which_then_settles() {
        let l = Layout::default();
        let states = run(120, |i| {
            let x = (l.phone_at_m[0] - 0.2 + 0.4 * (i.saturating_sub(36) as f32 / 15.0))
                .min(l.phone_at_m[0] + 0.2);
            Vec3::new(x, l.phone_half_m[1], l.phone_at_m[1] + 0.02)
        });
        let turn = states[119].phone_deg.abs();
        assert!(states[36].phone_deg.abs() < 0.5);
        assert!(turn > 90.0 && turn < 720.0, "turned {turn} deg");
        assert!(
            (states[119].phone_deg - states[109].phone_deg).abs() < 1.0,
            "still turning"
        );
    }

    #[test]
    fn a_push_toward_the_far_edge_drops_the_box_off_the_table() {
        let l = Layout::default();
        let (x, z0) = (
            l.box_at_m[0],
            l.box_at_m[1] + l.box_half_m + l.hand_radius_m + 0.03,
        );
        let states = run(90, |i| {
            let f = (i as f32 / 30.0).min(1.0);
            Vec3::new(x, l.box_half_m, z0 - 0.35 * f)
        });
        let end = states[89].box_m;
        assert!(end[1] < -0.3, "box at {end:?}");
        assert!(end[2] < -l.table_half_m[1], "box at {end:?}");
    }

    #[test]
    fn the_same_hand_path_gives_the_same_trajectory() {
        let path = |i: usize| Vec3::new(-0.3 + 0.01 * i as f32, 0.07, 0.02 - 0.002 * i as f32);
        assert_eq!(run(60, path), run(60, path));
    }

    #[test]
    fn layouts_are_checked() {
        assert!(Layout::default().validate().is_ok());
        let off = Layout {
            box_at_m: [2.0, 0.0],
            ..Layout::default()
        };
        assert!(off
            .validate()
            .expect_err("off the table")
            .contains("box_at_m"));
        let overlapping = Layout {
            phone_at_m: Layout::default().box_at_m,
            ..Layout::default()
        };
        assert!(overlapping
            .validate()
            .expect_err("overlap")
            .contains("overlap"));
    }
}
