//! Scenario files: what to simulate, in TOML (documented key by key in `scenarios/README.md`).
//!
//! Every table rejects unknown keys. Errors name the file, the line and the column, and say
//! what was expected; impossible values (a negative duration, a touch plane behind the
//! camera or nearer than the hover plane, a person behind the camera) are reported at the
//! key that holds them.

use std::path::Path;

use serde::{Deserialize, Serialize};
use vts_camera::SensorProfile;
use vts_sim::actor::ActorSpec;
use vts_sim::pose::CameraPose;
use vts_sim::props::PropSpec;
use vts_sim::room::RoomSpec;
use vts_sim::sensor::{PresetPhysics, Radiometry, SensorModel};
use vts_sim::{SceneSpec, SimConfig, TouchPlane};

use crate::located::{check_finite, find_key, line_col, toml_error};
use crate::HarnessError;

/// The built-in default scenario's text.
pub const DEFAULT_SCENARIO: &str = include_str!("../scenarios/default.toml");
/// How the built-in default is named in messages.
pub const DEFAULT_NAME: &str = "<built-in default scenario>";

/// The built-in interaction scenario, `vts interact`'s default (`scenarios/interact-sweep-push.toml`).
pub const INTERACT_SCENARIO: &str = include_str!("../scenarios/interact-sweep-push.toml");

/// How errors name the built-in interaction scenario.
pub const INTERACT_NAME: &str = "<built-in interaction scenario>";

/// The sensor section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSection {
    /// Preset name (`vts_camera::Preset::names`: `zcam`, `cw20`, `kinect-v2`,
    /// `azure-kinect-nfov`, `adtf3175`, `blaze-101`).
    pub profile: String,
    /// Frame rate override, frames per second.
    #[serde(default)]
    pub fps: Option<f32>,
    /// Rays per pixel along each axis (1 to 4).
    #[serde(default = "one")]
    pub rays_per_pixel_axis: u32,
    /// `physical` (the profile's measuring principle with noise) or `ideal` (exact
    /// distances, quantised).
    #[serde(default)]
    pub model: ModelChoice,
    /// Radiometric parameters replacing the profile's preset (all keys then required).
    #[serde(default)]
    pub radiometry: Option<Radiometry>,
    /// Continuous-wave sensors: milliseconds between the four phase images (fast motion
    /// smears); absent: all four at once.
    #[serde(default)]
    pub phase_interval_ms: Option<f32>,
    /// Continuous-wave sensors: one-bounce multipath from the back wall (8 × 6 patches;
    /// slow).
    #[serde(default)]
    pub multipath: bool,
}

/// Which sensor model a scenario uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelChoice {
    /// Noise, saturation, wrapping, flying pixels, as the profile's principle gives them.
    #[default]
    Physical,
    /// Exact distances, quantised.
    Ideal,
}

fn one() -> u32 {
    1
}

/// Touch planes: two planes perpendicular to the optical axis, or explicit planes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TouchSection {
    /// Distance of the hover plane from the camera, m (the first plane the hand meets).
    #[serde(default)]
    pub hover_m: Option<f32>,
    /// Distance of the touch plane, m (nearer the camera than the hover plane).
    #[serde(default)]
    pub touch_m: Option<f32>,
    /// Explicit planes (hover first, then touch), instead of the two distances.
    #[serde(default)]
    pub planes: Vec<TouchPlane>,
    /// The frame the planes are given in: the camera's (what it reports, the default) or
    /// the room's level frame (`[camera]` turns them with the camera, so a plane stays
    /// upright in the room however the camera is tilted).
    #[serde(default)]
    pub frame: PlaneFrame,
}

/// The frame touch planes are given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlaneFrame {
    /// The camera's own frame: `hover_m` and `touch_m` along its optical axis.
    #[default]
    Camera,
    /// The room's level frame (the optical centre at the origin, y down, z forward along
    /// the floor): `hover_m` and `touch_m` are distances along the floor.
    Room,
}

/// A whole scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name.
    pub name: String,
    /// Seed of every random process.
    #[serde(default)]
    pub seed: u64,
    /// Length, seconds.
    pub duration_s: f32,
    /// The sensor.
    pub sensor: SensorSection,
    /// The room.
    #[serde(default)]
    pub room: RoomSpec,
    /// The camera's orientation in the room (`[camera]`: `pitch_deg`, `yaw_deg`,
    /// `roll_deg`; level when absent). Its height is `room.camera_height_m`.
    #[serde(default)]
    pub camera: CameraPose,
    /// The touch planes.
    pub touch: TouchSection,
    /// The people; the first is the user.
    #[serde(default)]
    pub people: Vec<ActorSpec>,
    /// Moving props.
    #[serde(default)]
    pub props: Vec<PropSpec>,
    /// Body mesh detail (1.0: about 22 000 triangles a person).
    #[serde(default = "detail")]
    pub detail: f32,
    /// Tracker settings for this scenario (any subset of the tracker's keys; the touch
    /// planes come from `[touch]`). Checked at parse time.
    #[serde(default)]
    pub tracker: Option<toml::Table>,
    /// The 3D-interaction world the tracked hands drive (`crate::interact`), if any.
    #[serde(default)]
    pub interaction: Option<crate::interact::InteractionSpec>,
    /// The metrics this scenario must meet.
    #[serde(default)]
    pub expect: crate::bounds::Expect,
    /// The sensor noise's seed when it is not `seed` (the scene stays as `seed` places it):
    /// `vts run --noise-seed J` sets `vts regress`'s seed `J`. Not read from the file.
    #[serde(skip)]
    pub noise_seed: Option<u64>,
}

/// Only the `[tracker]` table, typed: parsed from the whole scenario text so that its errors
/// carry the scenario's own lines and columns.
#[derive(Deserialize)]
struct TrackerOnly {
    #[serde(default)]
    tracker: Option<vts_tracker::TrackerConfig>,
}

fn detail() -> f32 {
    1.0
}

/// An error at the `n`-th (0-based) line that starts with `header` (a table array entry).
fn nth_err<T>(
    text: &str,
    origin: &str,
    header: &str,
    n: usize,
    message: String,
) -> Result<T, HarnessError> {
    let mut offset = 0;
    let mut seen = 0;
    for line in text.split_inclusive('\n') {
        if line.trim_start().starts_with(header) {
            if seen == n {
                let (line, column) = line_col(text, offset);
                return Err(HarnessError::Scenario {
                    path: origin.into(),
                    line,
                    column,
                    message,
                });
            }
            seen += 1;
        }
        offset += line.len();
    }
    Err(HarnessError::Scenario {
        path: origin.into(),
        line: 1,
        column: 1,
        message,
    })
}

/// Why a gesture's fingertip target lies beyond the arm's reach: the shoulder at 0.818 H
/// above the floor and half the shoulder width aside, where the person stands and faces
/// when the gesture starts (a walk moves and turns them), the reach (upper arm, forearm and
/// hand) 0.44 H, with 5 % to spare.
fn out_of_reach(
    person: &ActorSpec,
    g: &vts_sim::script::Gesture,
    camera_height_m: f32,
) -> Option<String> {
    use vts_sim::script::Gesture as G;
    let h = person.body.height_m;
    let side = g.hand();
    let ([x, z], yaw) = person.floor_pose_at(g.start_s());
    // Body x turns to (cos yaw, 0, sin yaw) in the camera frame (see `vts_sim::actor`).
    let (sin, cos) = yaw.sin_cos();
    let half = side.sign() * person.body.shoulder_width_m / 2.0;
    let shoulder = [x + half * cos, camera_height_m - 0.818 * h, z + half * sin];
    let reach = 0.44 * h * 1.05;
    let targets: Vec<[f32; 3]> = match g {
        G::Circle {
            center, radius_m, ..
        } => vec![
            [center[0] - radius_m, center[1], center[2]],
            [center[0] + radius_m, center[1], center[2]],
            [center[0], center[1] - radius_m, center[2]],
            [center[0], center[1] + radius_m, center[2]],
        ],
        _ => g.points(),
    };
    targets.into_iter().find_map(|t| {
        let d = ((t[0] - shoulder[0]).powi(2) + (t[1] - shoulder[1]).powi(2) + (t[2] - shoulder[2]).powi(2)).sqrt();
        let name = match side {
            vts_sim::Side::Left => "left",
            vts_sim::Side::Right => "right",
        };
        (d > reach).then(|| {
            format!("the {name} hand's target {t:?} is {d:.2} m from its shoulder; expected within the arm's reach of {reach:.2} m")
        })
    })
}

/// The scenario `text` cut to its first `seconds`: `duration_s` set, and the gestures, walks
/// and props that would start at or after the new end dropped (a gesture after the end is
/// an error in a scenario). Comments are not kept.
pub fn cut_to(text: &str, seconds: f32, origin: &str) -> Result<String, HarnessError> {
    let mut table: toml::Table =
        toml::from_str(text).map_err(|e| toml_error(text, origin, "", &e))?;
    let starts_before = |v: &toml::Value, key: &str| {
        v.get(key)
            .and_then(|t| t.as_float().or_else(|| t.as_integer().map(|i| i as f64)))
            .is_none_or(|t| t < seconds as f64)
    };
    table.insert("duration_s".into(), toml::Value::Float(seconds as f64));
    if let Some(toml::Value::Array(people)) = table.get_mut("people") {
        for person in people.iter_mut().filter_map(toml::Value::as_table_mut) {
            if let Some(toml::Value::Array(g)) = person.get_mut("gestures") {
                g.retain(|g| starts_before(g, "start_s"));
            }
            if person
                .get("walk")
                .is_some_and(|w| !starts_before(w, "start_s"))
            {
                person.remove("walk");
            }
        }
    }
    if let Some(toml::Value::Array(props)) = table.get_mut("props") {
        props.retain(|p| starts_before(p, "start_s"));
    }
    toml::to_string(&table).map_err(|e| HarnessError::Scenario {
        path: origin.into(),
        line: 1,
        column: 1,
        message: format!("the cut scenario does not serialise: {e}"),
    })
}

/// Why a person's floor position (or walk's end) is not inside the room: between the side
/// walls and in front of the back wall (the camera stands at the room's front).
fn outside_room(person: &ActorSpec, room: &RoomSpec) -> Option<String> {
    let half = room.width_m / 2.0;
    let inside = |[x, z]: [f32; 2]| x.abs() < half && z < room.wall_distance_m;
    let at = |p: [f32; 2], what: &str| {
        (!inside(p)).then(|| {
            format!(
                "{what} {p:?} is outside the room; expected |x| < {half} m (half the room's \
                 width_m) and z < {} m (its wall_distance_m)",
                room.wall_distance_m
            )
        })
    };
    at(person.position_m, "position_m")
        .or_else(|| person.walk.as_ref().and_then(|w| at(w.to_m, "walk to_m")))
}

impl Scenario {
    /// Parses scenario text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Self, HarnessError> {
        check_finite(text, origin)?;
        let scenario: Scenario =
            toml::from_str(text).map_err(|e| toml_error(text, origin, "", &e))?;
        scenario.validate(text, origin)?;
        Ok(scenario)
    }

    /// Reads and parses a scenario file.
    pub fn load(path: &Path) -> Result<Self, HarnessError> {
        let text = std::fs::read_to_string(path).map_err(|source| HarnessError::Io {
            path: path.into(),
            source,
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// The built-in default scenario.
    pub fn default_scenario() -> Result<Self, HarnessError> {
        Self::parse(DEFAULT_SCENARIO, DEFAULT_NAME)
    }

    fn validate(&self, text: &str, origin: &str) -> Result<(), HarnessError> {
        let err = |key: &str, message: String| {
            let (line, column) = find_key(text, key);
            Err(HarnessError::Scenario {
                path: origin.into(),
                line,
                column,
                message,
            })
        };
        // The simulator's own checks; its error names the key, found here in the file.
        let sim_err = |e: vts_sim::SimError, fallback: &str| {
            err(e.leaf_key().unwrap_or(fallback), e.to_string())
        };
        if let Err(e) = vts_sim::simulator::check_duration(self.duration_s) {
            return sim_err(e, "duration_s");
        }
        if let Err(e) = SensorProfile::preset(&self.sensor.profile) {
            return err("profile", e.to_string());
        }
        if let Some(fps) = self.sensor.fps {
            if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
                return err(
                    "fps",
                    format!("fps = {fps}; expected more than 0 and at most 1000"),
                );
            }
        }
        if let Err(e) =
            vts_sim::simulator::check_rays_per_pixel_axis(self.sensor.rays_per_pixel_axis)
        {
            return sim_err(e, "rays_per_pixel_axis");
        }
        let t = &self.touch;
        match (t.hover_m, t.touch_m, t.planes.is_empty()) {
            (Some(h), Some(c), true) => {
                if !(c > 0.0 && h.is_finite() && c.is_finite()) {
                    return err(
                        "touch_m",
                        format!("touch_m = {c}; expected a distance in front of the camera (> 0)"),
                    );
                }
                if c >= h {
                    return err("touch_m", format!("touch_m = {c} is not nearer the camera than hover_m = {h}; expected touch_m < hover_m"));
                }
            }
            (None, None, false) => {
                if t.planes.len() != 2 {
                    return err(
                        "planes",
                        format!(
                            "{} touch planes; expected two (hover, then touch)",
                            t.planes.len()
                        ),
                    );
                }
                for p in &t.planes {
                    if let Err(e) = p.validate() {
                        return sim_err(e, "normal");
                    }
                }
            }
            _ => {
                return err(
                    "hover_m",
                    "expected either hover_m and touch_m, or two [[touch.planes]]".into(),
                )
            }
        }
        // Planes given in the room must still face away from the camera once turned.
        if t.frame == PlaneFrame::Room {
            for p in self.planes() {
                if let Err(e) = p.validate() {
                    return err(
                        "frame",
                        format!("frame = \"room\" with the [camera] pose: {e}"),
                    );
                }
            }
        }
        if let Some(ms) = self.sensor.phase_interval_ms {
            let frame_ms = 1000.0
                / self
                    .sensor
                    .fps
                    .unwrap_or(self.profile().map(|p| p.fps).unwrap_or(30.0));
            if let Err(e) = vts_sim::simulator::check_phase_interval(ms / 1000.0, frame_ms / 1000.0)
            {
                return sim_err(e, "phase_interval_ms");
            }
        }
        if let Some(r) = &self.sensor.radiometry {
            if let Err(e) = r.validate() {
                return sim_err(e, "[sensor.radiometry]");
            }
        }
        if let Err(e) = vts_sim::body::check_detail(self.detail) {
            return sim_err(e, "detail");
        }
        if let Err(e) = self.room.validate() {
            return sim_err(e, "[room]");
        }
        if let Err(e) = self.camera.validate() {
            return sim_err(e, "[camera]");
        }
        for (i, p) in self.props.iter().enumerate() {
            if let Err(e) = p.validate() {
                return nth_err(text, origin, "[[props]]", i, format!("prop {}: {e}", i + 1));
            }
        }
        if let Some(spec) = &self.interaction {
            if let Err(e) = spec.validate() {
                return err("[interaction]", format!("[interaction]: {e}"));
            }
        } else if let Some((k, _)) = self
            .expect
            .bounds()
            .into_iter()
            .find(|(k, _)| k.of.interaction)
        {
            return err(
                k.key,
                format!(
                    "{} bounds the interaction run; expected an [interaction] section",
                    k.key
                ),
            );
        }
        let mut gesture_index = 0;
        for (i, person) in self.people.iter().enumerate() {
            let who = format!("person {}", i + 1);
            if let Some(msg) = outside_room(person, &self.room) {
                return nth_err(text, origin, "[[people]]", i, format!("{who}: {msg}"));
            }
            for g in &person.gestures {
                if g.start_s() >= self.duration_s {
                    return nth_err(
                        text,
                        origin,
                        "[[people.gestures]]",
                        gesture_index,
                        format!(
                            "{who}: a gesture starts at {} s, at or after the scenario's end \
                             (duration_s = {}); expected start_s < duration_s",
                            g.start_s(),
                            self.duration_s
                        ),
                    );
                }
                if let Err(e) = g.validate() {
                    return nth_err(
                        text,
                        origin,
                        "[[people.gestures]]",
                        gesture_index,
                        format!("{who}: {e}"),
                    );
                }
                if let Some(msg) = out_of_reach(person, g, self.room.camera_height_m) {
                    return nth_err(
                        text,
                        origin,
                        "[[people.gestures]]",
                        gesture_index,
                        format!("{who}: {msg}"),
                    );
                }
                gesture_index += 1;
            }
            if let Err(e) =
                vts_sim::actor::Actor::new(person.clone(), 0.1, self.room.camera_height_m)
            {
                return nth_err(text, origin, "[[people]]", i, format!("{who}: {e}"));
            }
        }
        let typed: TrackerOnly =
            toml::from_str(text).map_err(|e| toml_error(text, origin, "[tracker]: ", &e))?;
        if let Some(t) = typed.tracker {
            let cfg = crate::settings::overlay::with_planes(&t, &self.planes());
            if let Err(e) = cfg.validate() {
                let key = match &e {
                    vts_tracker::TrackerError::Config { key, .. } => {
                        key.rsplit('.').next().unwrap_or(key)
                    }
                    _ => "[tracker]",
                };
                // The key as written, else the table that should hold it, else [tracker].
                let at = [key, "near_mm", "[tracker"]
                    .into_iter()
                    .find(|k| {
                        text.lines().any(|l| {
                            let l = l.trim_start();
                            l.starts_with(k)
                                && (k.starts_with('[')
                                    || l[k.len()..].trim_start().starts_with('='))
                        })
                    })
                    .unwrap_or("[tracker");
                if at.starts_with('[') {
                    return nth_err(text, origin, at, 0, format!("[tracker]: {e}"));
                }
                return err(at, format!("[tracker]: {e}"));
            }
        }
        if let Some((key, nearest)) = self.expect.unknown_key() {
            return err(
                key,
                format!(
                    "[expect] has no key `{key}` (did you mean `{nearest}`?); expected one of {}",
                    crate::bounds::KEYS
                        .iter()
                        .map(|k| k.key)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            );
        }
        for (k, v) in self.expect.bounds() {
            let key = k.key;
            if !(v.is_finite() && v >= 0.0) {
                return err(key, format!("{key} = {v}; expected a finite bound >= 0"));
            }
            if k.range() == crate::bounds::Range::Fraction && v > 1.0 {
                return err(key, format!("{key} = {v}; expected a fraction from 0 to 1"));
            }
        }
        Ok(())
    }

    /// The tracker settings this scenario asks for, laid over `base`, with the scenario's
    /// touch planes.
    pub fn tracker_config(
        &self,
        base: &vts_tracker::TrackerConfig,
    ) -> Result<vts_tracker::TrackerConfig, HarnessError> {
        let mut cfg = *base;
        if let Some(t) = &self.tracker {
            let text = toml::to_string(t).map_err(|e| HarnessError::Scenario {
                path: self.name.clone(),
                line: 1,
                column: 1,
                message: format!("[tracker] does not serialise: {e}"),
            })?;
            // Laid over the scenario's planes, so the settings are checked with them.
            let planed = crate::settings::overlay::with_planes(base, &self.planes());
            cfg = crate::settings::overlay::apply_settings(
                &planed,
                &text,
                &format!("{} [tracker]", self.name),
            )?;
        }
        Ok(crate::settings::overlay::with_planes(&cfg, &self.planes()))
    }

    /// The two touch planes (hover, touch), in the camera's frame.
    pub fn planes(&self) -> Vec<TouchPlane> {
        let given = match (self.touch.hover_m, self.touch.touch_m) {
            (Some(h), Some(c)) => vec![TouchPlane::at_z(h), TouchPlane::at_z(c)],
            _ => self.touch.planes.clone(),
        };
        match self.touch.frame {
            PlaneFrame::Camera => given,
            PlaneFrame::Room => {
                // A rotation about the optical centre: n·p = d in the room is (R n)·p' = d.
                let to_camera = self.camera.level_to_camera();
                given
                    .into_iter()
                    .map(|p| TouchPlane {
                        normal: to_camera
                            .transform_vector3(glam::Vec3::from(p.normal))
                            .to_array(),
                        offset_m: p.offset_m,
                    })
                    .collect()
            }
        }
    }

    /// The sensor profile with the scenario's overrides.
    pub fn profile(&self) -> Result<SensorProfile, HarnessError> {
        let mut p = SensorProfile::preset(&self.sensor.profile)?;
        if let Some(fps) = self.sensor.fps {
            p.fps = fps;
        }
        Ok(p)
    }

    /// The seed of the sensor's noise: [`Scenario::noise_seed`], else [`Scenario::seed`].
    pub fn noise(&self) -> u64 {
        self.noise_seed.unwrap_or(self.seed)
    }

    /// The simulator configuration for `threads` worker threads (0: all cores).
    pub fn sim_config(&self, threads: usize) -> Result<SimConfig, HarnessError> {
        let profile = self.profile()?;
        let physics = PresetPhysics::for_profile(&profile)?;
        let sensor = match self.sensor.model {
            ModelChoice::Ideal => SensorModel::Ideal,
            ModelChoice::Physical => {
                SensorModel::Physical(self.sensor.radiometry.unwrap_or(physics.radiometry))
            }
        };
        Ok(SimConfig {
            profile,
            sensor,
            rays_per_pixel_axis: self.sensor.rays_per_pixel_axis,
            scene: SceneSpec {
                room: self.room.clone(),
                people: self.people.clone(),
                props: self.props.clone(),
                detail: self.detail,
                camera: self.camera,
            },
            planes: self.planes(),
            duration_s: self.duration_s,
            seed: self.seed,
            threads,
            phase_interval_s: self.sensor.phase_interval_ms.map(|ms| ms / 1000.0),
            multipath_patches: self.sensor.multipath.then_some((8, 6)),
            edge_filter: physics.edge_filter,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_scenario_parses() {
        let s = Scenario::default_scenario().expect("default");
        assert_eq!(s.name, "default");
        assert_eq!(s.planes().len(), 2);
        s.sim_config(1).expect("config");
    }

    fn error_of(text: &str) -> String {
        Scenario::parse(text, "bad.toml")
            .expect_err("must fail")
            .to_string()
    }

    const BASE: &str = "name = \"x\"\nduration_s = 1.0\n[sensor]\nprofile = \"zcam\"\n[touch]\nhover_m = 1.0\ntouch_m = 0.9\n";

    #[test]
    fn bad_scenarios_name_the_file_line_column_and_expectation() {
        let cases: &[(&str, &[&str])] = &[
            (&BASE.replace("duration_s = 1.0", "duration_s = -2.0"), &["bad.toml:2:1", "duration_s = -2", "more than 0"]),
            (&BASE.replace("\"zcam\"", "\"zcom\""), &["bad.toml:4:", "zcom", "kinect-v2"]),
            (&BASE.replace("touch_m = 0.9", "touch_m = 1.2"), &["bad.toml:7:1", "touch_m < hover_m"]),
            (&BASE.replace("touch_m = 0.9", "touch_m = -0.5"), &["bad.toml:7:1", "in front of the camera"]),
            (&format!("{BASE}colour = 3\n"), &["bad.toml:8:1", "colour"]),
            (&BASE.replace("duration_s = 1.0", "duration_s = \"long\""), &["bad.toml:2:", "expected f32"]),
            (&format!("{BASE}[[people]]\nposition_m = [0.0, 1.2]\nheight = 2\n"), &["bad.toml:10:1", "height", "position_m"]),
            (&format!("{BASE}[[people]]\nposition_m = [0.0, 1.2]\n[[people.gestures]]\nkind = \"salute\"\nhand = \"left\"\n"), &["bad.toml:", "salute", "tap"]),
            (&BASE.replace("[sensor]\n", "[sensor]\nrays_per_pixel_axis = 9\n"), &["bad.toml:4:1", "1 to 4"]),
            (&BASE.replace("name = \"x\"\n", ""), &["bad.toml:", "name"]),
            (&BASE.replace("[sensor]\n", "[sensor]\nmodel = \"exact\"\n"), &["bad.toml:4:", "exact", "physical", "ideal"]),
            (&BASE.replace("[sensor]\n", "[sensor]\nfps = 0.0\n"), &["bad.toml:4:1", "fps = 0", "more than 0"]),
            (&format!("detail = 9.0\n{BASE}"), &["bad.toml:1:1", "detail = 9", "0.1 to 4"]),
            (&format!("{BASE}[expect]\nrecal_min = 0.5\n"), &["bad.toml:9:1", "recal_min", "recall_min"]),
            (&format!("{BASE}[expect]\nrecall_min = 1.5\n"), &["bad.toml:9:1", "recall_min = 1.5", "fraction"]),
            (&format!("{BASE}[expect]\njitter_px_max = -1.0\n"), &["bad.toml:9:1", "jitter_px_max", ">= 0"]),
            (&format!("{BASE}[expect]\nmota_min = \"high\"\n"), &["bad.toml:9:12", "expected f64"]),
            (&format!("{BASE}[tracker]\nmax_hand = 2\n"), &["bad.toml:9:1", "[tracker]", "max_hand"]),
            (&format!("{BASE}[tracker]\nmax_hands = 0\n"), &["bad.toml:9:1", "max_hands", "1 to 8"]),
            (&format!("{BASE}[tracker.touch]\nhysteresis_mm = \"wide\"\n"), &["bad.toml:9:", "[tracker]", "expected f32"]),
            (&format!("{BASE}[[people]]\nposition_m = [0.0, 0.1]\n"), &["bad.toml:8:1", "person 1", "z > 0.2"]),
            (&format!("{BASE}[[people]]\nposition_m = [0.0, 1.4]\n[[people.gestures]]\nkind = \"tap\"\nhand = \"right\"\nat = [0.0, 0.0, 0.9]\nstart_s = -1.0\n"), &["bad.toml:10:1", "start_s", ">= 0"]),
            (&format!("{BASE}[[people]]\nposition_m = [0.0, 1.4]\n[[people.gestures]]\nkind = \"tap\"\nhand = \"right\"\nat = [0.9, 0.0, 0.6]\nstart_s = 0.5\n"), &["bad.toml:10:1", "right hand's target", "reach"]),
            (&format!("{BASE}[[people]]\nposition_m = [0.0, 1.4]\n[[people.gestures]]\nkind = \"tap\"\nhand = \"right\"\nat = [0.0, 0.0, 0.9]\nstart_s = 0.5\n[[people.gestures]]\nkind = \"swipe\"\nhand = \"right\"\nfrom = [0.0, 0.0, 1.0]\nto = [0.1, 0.0, 1.0]\nstart_s = 0.9\nduration_s = 0.5\n"), &["bad.toml:", "start_s = 0.9", "a swipe of the right hand", "at least 1.300 s", "tap starting at 0.5 s", "may not overlap"]),
            (&format!("{BASE}[room]\ncamera_height_m = 7.0\n"), &["bad.toml:", "camera_height_m"]),
            (&format!("{BASE}[tracker.key]\nnear_mm = 5000.0\n"), &["bad.toml:9:1", "near 5000 mm", "near_mm < far_mm"]),
            (&BASE.replace("hover_m = 1.0\ntouch_m = 0.9\n", "[[touch.planes]]\nnormal = [0.0, 0.0, 1.0]\noffset_m = 1.0\n"), &["bad.toml:", "1 touch planes", "two"]),
        ];
        assert!(cases.len() >= 20, "{} kinds of bad scenario", cases.len());
        for (text, needles) in cases {
            let msg = error_of(text);
            for n in *needles {
                assert!(msg.contains(n), "`{msg}` lacks `{n}`");
            }
        }
    }
}
