//! The virtual camera: poses the scene at each frame's time, casts the sensor's rays,
//! measures, and reports the frame with its ground truth.
//!
//! Frame `i` is taken at `t = i / fps`. Rendering is a pure function of the configuration
//! and the frame number, so frames can be rendered in any order and on any number of
//! threads with byte-identical results.

use glam::Vec3;
use rayon::prelude::*;
use vts_camera::{DepthFrame, DepthSource, SensorProfile, SourceError, StreamInfo};

use crate::body::Part;
use crate::objects::Label;
use crate::raycast::{BlasMesh, Caster, Hit, Instance, RayGrid, TileCache, TileRow};
use crate::scene::{Scene, SceneSpec};
use crate::sensor::{MeasureBand, SensorInputs, SensorModel, SensorOutputs, BAND_ROWS};
use crate::truth::{HandTruth, TouchPlane, Truth, CLEARANCE_MAX_M};
use crate::{Side, SimError};

/// Most worker threads a simulator takes: beyond this a pool only costs memory (a machine
/// with more cores runs its frames in parallel instead).
pub const MAX_THREADS: usize = 256;

/// How far from the fingertip (along its ray) a hit on its own hand still shows the tip,
/// and a hit on anything else no longer hides it, m.
const TIP_VISIBLE_M: f32 = 0.015;

/// Everything the simulator needs.
#[derive(Debug, Clone)]
pub struct SimConfig {
    /// The sensor.
    pub profile: SensorProfile,
    /// The measurement model.
    pub sensor: SensorModel,
    /// Rays per pixel along each axis (1: one ray through each pixel centre).
    pub rays_per_pixel_axis: u32,
    /// The scene.
    pub scene: SceneSpec,
    /// Touch planes the ground truth measures the fingertips against.
    pub planes: Vec<TouchPlane>,
    /// Length of the scenario, s.
    pub duration_s: f32,
    /// Seed of every random process.
    pub seed: u64,
    /// Worker threads for ray casting (0: rayon's default).
    pub threads: usize,
    /// Continuous-wave sensors only: take the four phase images `Δ` apart (seconds), each
    /// from its own ray cast, so fast motion smears as on a real sensor. `None`: all four
    /// at the frame's time.
    pub phase_interval_s: Option<f32>,
    /// Continuous-wave sensors only: add one-bounce multipath from the back wall, split into
    /// this many patches across and down (slow: two visibility rays per patch and pixel).
    pub multipath_patches: Option<(u32, u32)>,
    /// The depth engine's flying-pixel filter (physical model only), as the preset's
    /// [`crate::sensor::PresetPhysics`] gives it.
    pub edge_filter: Option<crate::sensor::EdgeFilter>,
}

/// The simulator.
#[derive(Debug)]
pub struct Simulator {
    config: SimConfig,
    scene: Scene,
    caster: Caster,
    instances: Vec<Instance>,
    hits: Vec<Option<Hit>>,
    /// The later phase images' hits, when staggered.
    phase_hits: Vec<Vec<Option<Hit>>>,
    /// What each hit buffer still holds of the static hits: `hits`, then `phase_hits`.
    tile_caches: [TileCache; 4],
    /// The bouncing wall, when multipath is on.
    multipath: Option<crate::sensor::multipath::MultipathWall>,
    albedo: Vec<f32>,
    /// Per object: whether it counts against a hand's clearance ([`is_obstacle`]).
    obstacle: Vec<bool>,
    outputs: SensorOutputs,
    pool: rayon::ThreadPool,
    /// Seeds the sensor's noise: the config's seed unless [`Simulator::set_noise_seed`].
    noise_seed: u64,
}

/// A run's length must be more than 0 and at most 3600 s.
pub fn check_duration(duration_s: f32) -> Result<(), SimError> {
    if duration_s.is_finite() && duration_s > 0.0 && duration_s <= 3600.0 {
        Ok(())
    } else {
        Err(SimError::invalid(
            "duration_s",
            duration_s,
            "more than 0 and at most 3600 seconds",
        ))
    }
}

/// Rays per pixel along each axis: 1 to 4.
pub fn check_rays_per_pixel_axis(n: u32) -> Result<(), SimError> {
    if (1..=4).contains(&n) {
        Ok(())
    } else {
        Err(SimError::invalid("sensor.rays_per_pixel_axis", n, "1 to 4"))
    }
}

/// The time between a continuous-wave sensor's phase images, `dt_s`, must be more than 0
/// and under a third of the frame time `frame_s` (all four fit in a frame).
pub fn check_phase_interval(dt_s: f32, frame_s: f32) -> Result<(), SimError> {
    if dt_s > 0.0 && 3.0 * dt_s < frame_s {
        Ok(())
    } else {
        Err(SimError::invalid(
            "sensor.phase_interval_ms",
            format!("{} ms", dt_s * 1000.0),
            format!(
                "more than 0 and under a third of the frame time ({:.1} ms)",
                frame_s * 1000.0
            ),
        ))
    }
}

impl Simulator {
    /// Builds the scene, the BVHs and the ray grid.
    pub fn new(config: SimConfig) -> Result<Self, SimError> {
        config.profile.validate()?;
        check_duration(config.duration_s)?;
        check_rays_per_pixel_axis(config.rays_per_pixel_axis)?;
        for p in &config.planes {
            p.validate()?;
        }
        let scene = Scene::build(&config.scene, config.duration_s, config.seed)?;
        let meshes = scene.meshes().iter().map(BlasMesh::new).collect();
        let p = &config.profile;
        let grid = RayGrid::new(&p.intrinsics, p.width, p.height, config.rays_per_pixel_axis);
        let hits = vec![None; grid.len()];
        let mut caster = Caster::new(meshes, grid);
        if config.threads > MAX_THREADS {
            return Err(SimError::invalid(
                "threads",
                config.threads,
                format!("0 (all cores) to {MAX_THREADS}"),
            ));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(config.threads)
            .build()
            .map_err(|e| {
                SimError::invalid("threads", config.threads, format!("a thread pool ({e})"))
            })?;
        pool.install(|| caster.set_static(scene.static_instances()));
        if let SensorModel::Physical(r) = &config.sensor {
            r.validate()?;
        }
        let albedo = scene.objects().iter().map(|o| o.albedo).collect();
        let obstacle = scene
            .objects()
            .iter()
            .map(|o| is_obstacle(o.person))
            .collect();
        let staggered = match config.phase_interval_s {
            None => false,
            Some(dt) => {
                let frame_s = 1.0 / config.profile.fps;
                check_phase_interval(dt, frame_s)?;
                let cw = matches!(
                    config.profile.principle,
                    vts_camera::MeasurementPrinciple::ContinuousWave { .. }
                );
                cw && matches!(config.sensor, SensorModel::Physical(_))
            }
        };
        let phase_hits = if staggered {
            vec![hits.clone(); 3]
        } else {
            Vec::new()
        };
        if config.multipath_patches.is_some() && !config.scene.camera.is_level() {
            return Err(SimError::invalid(
                "sensor.multipath",
                "true",
                "false with a turned camera ([camera] angles): the bouncing wall is laid out \
                 for a level camera",
            ));
        }
        if config.phase_interval_s.is_some() && config.sensor.blurred(&config.profile).is_some() {
            return Err(SimError::invalid(
                "sensor.phase_interval_ms",
                format!("{:?} s", config.phase_interval_s),
                "absent with a point-spread function (radiometry psf_sigma_px > 0): the \
                 staggered phase images are not spread between pixels yet",
            ));
        }
        let multipath = match config.multipath_patches {
            Some((nx, ny)) if !(1..=64).contains(&nx) || !(1..=64).contains(&ny) => {
                return Err(SimError::invalid(
                    "sensor.multipath_patches",
                    format!("{nx}x{ny}"),
                    "1 to 64 each",
                ));
            }
            Some((nx, ny)) => Some(crate::sensor::multipath::MultipathWall::back_wall(
                &config.scene.room,
                nx,
                ny,
            )),
            None => None,
        };
        Ok(Self {
            noise_seed: config.seed,
            config,
            scene,
            caster,
            instances: Vec::new(),
            hits,
            phase_hits,
            tile_caches: Default::default(),
            multipath,
            albedo,
            obstacle,
            outputs: SensorOutputs::default(),
            pool,
        })
    }

    /// Draws the sensor's noise from `seed` instead of the config's seed, from the next
    /// frame on; the scene (clutter placement) keeps the config's. Frame `i`'s noise is a
    /// function of (noise seed, `i`, row), so the frames are those of a simulator that
    /// had been given this noise seed from the start.
    pub fn set_noise_seed(&mut self, seed: u64) {
        self.noise_seed = seed;
    }

    /// Measures frame `i` again with the noise seed `noise_seed`, from the rays the last
    /// [`Simulator::render_into`] of frame `i` cast: another realisation of the sensor's
    /// noise over the same scene, without a second ray cast. `frame` gets the bytes (and the
    /// amplitude) [`Simulator::render_into`] would give after
    /// [`Simulator::set_noise_seed`]`(noise_seed)`; the truth is the same as frame `i`'s
    /// but for the sensor's per-pixel flags and σ, which are not returned.
    pub fn remeasure_into(
        &mut self,
        i: u64,
        noise_seed: u64,
        frame: &mut DepthFrame,
    ) -> Result<(), SimError> {
        self.measure_whole(i, noise_seed, frame)?;
        if matches!(self.config.sensor, SensorModel::Physical(_)) {
            frame.fill_amplitude(&self.outputs.amplitude)?;
        }
        frame.sequence = i;
        frame.timestamp_s = self.frame_time(i);
        Ok(())
    }

    /// Measures frame `i` from the hits of the last cast, the whole frame at once (the
    /// sensor's filters included), into `frame`'s samples and the sensor's outputs.
    fn measure_whole(
        &mut self,
        i: u64,
        noise_seed: u64,
        frame: &mut DepthFrame,
    ) -> Result<(), SimError> {
        let phase_hits = match self.phase_hits.as_slice() {
            [a, b, c] => Some([a.as_slice(), b.as_slice(), c.as_slice()]),
            _ => None,
        };
        let inputs = SensorInputs {
            profile: &self.config.profile,
            grid: self.caster.grid(),
            hits: &self.hits,
            albedo: &self.albedo,
            seed: noise_seed,
            frame: i,
            phase_hits,
            multipath: self.multipath.as_ref().map(|w| (w, &self.caster)),
            edge_filter: self.config.edge_filter,
        };
        let (sensor, outputs) = (&self.config.sensor, &mut self.outputs);
        self.pool
            .install(|| sensor.measure(&inputs, frame, outputs))
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Number of frames in the scenario.
    pub fn frame_count(&self) -> u64 {
        (self.config.duration_s * self.config.profile.fps).floor() as u64
    }

    /// Time of frame `i`, s.
    pub fn frame_time(&self, i: u64) -> f64 {
        i as f64 / self.config.profile.fps as f64
    }

    /// A frame of the profile's size and encoding, for [`Simulator::render_into`].
    pub fn blank_frame(&self) -> Result<DepthFrame, SimError> {
        let p = &self.config.profile;
        Ok(DepthFrame::new_invalid(
            p.width, p.height, p.encoding, p.kind,
        )?)
    }

    /// Renders frame `i`.
    pub fn render(&mut self, i: u64) -> Result<(DepthFrame, Truth), SimError> {
        let mut frame = self.blank_frame()?;
        let mut truth = Truth::default();
        self.render_into(i, &mut frame, &mut truth)?;
        Ok((frame, truth))
    }

    /// Poses the scene for frame `i` and prepares the caster (the per-frame set-up cost).
    pub fn prepare(&mut self, i: u64) {
        let t = self.frame_time(i) as f32;
        self.prepare_at(t);
    }

    fn prepare_at(&mut self, t: f32) {
        self.scene.pose(t, &mut self.instances);
        self.caster.prepare(&self.instances);
    }

    /// Renders frame `i` into existing buffers (no allocation once warm, except the truth's
    /// per-hand plane distances).
    pub fn render_into(
        &mut self,
        i: u64,
        frame: &mut DepthFrame,
        truth: &mut Truth,
    ) -> Result<(), SimError> {
        // Later phase images first, so the scene ends posed at the frame's own time.
        if let Some(dt) = self
            .config
            .phase_interval_s
            .filter(|_| !self.phase_hits.is_empty())
        {
            for k in 0..3 {
                self.prepare_at(self.frame_time(i) as f32 + (k + 1) as f32 * dt);
                let (caster, hits) = (&self.caster, &mut self.phase_hits[k]);
                let cache = &mut self.tile_caches[k + 1];
                self.pool.install(|| caster.cast_all(hits, cache));
            }
        }
        self.prepare(i);
        self.cast_measure_label(i, frame, truth)?;
        if self.config.sensor.blurred(&self.config.profile).is_some() {
            // The cast has left the whole frame's hits in `hits`.
            self.measure_whole(i, self.noise_seed, frame)?;
        } else {
            if let (Some(filter), SensorModel::Physical(_)) =
                (self.config.edge_filter, self.config.sensor)
            {
                let width = self.caster.grid().width() as usize;
                self.outputs
                    .invalidate_flying_pixels(&filter, &self.config.profile, width);
            }
            self.outputs.write_samples(frame);
        }
        if matches!(self.config.sensor, SensorModel::Physical(_)) {
            frame.fill_amplitude(&self.outputs.amplitude)?;
        }
        frame.sequence = i;
        frame.timestamp_s = self.frame_time(i);
        self.fill_truth(i, truth);
        // The sensor rewrites every pixel of its buffers each frame, so the truth can take
        // them and hand its old ones back instead of copying.
        std::mem::swap(&mut truth.flags, &mut self.outputs.flags);
        std::mem::swap(&mut truth.sigma_m, &mut self.outputs.sigma_m);
        Ok(())
    }

    /// Casts frame `i`'s rays (the scene posed), measures them and writes the truth's
    /// labels, one tile row at a time: each row is measured and labelled right after it is
    /// cast, while its hits are still in cache. Leaves the samples in the sensor outputs.
    fn cast_measure_label(
        &mut self,
        i: u64,
        frame: &DepthFrame,
        truth: &mut Truth,
    ) -> Result<(), SimError> {
        let phase_hits = match self.phase_hits.as_slice() {
            [a, b, c] => Some([a.as_slice(), b.as_slice(), c.as_slice()]),
            _ => None,
        };
        let inputs = SensorInputs {
            profile: &self.config.profile,
            grid: self.caster.grid(),
            hits: &[],
            albedo: &self.albedo,
            seed: self.noise_seed,
            frame: i,
            phase_hits,
            multipath: self.multipath.as_ref().map(|w| (w, &self.caster)),
            edge_filter: self.config.edge_filter,
        };
        let (ctx, bands) = self
            .config
            .sensor
            .measure_bands(&inputs, frame, &mut self.outputs)?;
        let grid = self.caster.grid();
        let (w, spp) = (grid.width() as usize, grid.samples_per_pixel());
        truth.labels.resize(w * grid.height() as usize, 0);
        let objects = self.scene.objects();
        // Light spread between pixels needs the whole frame's hits: such a frame is
        // measured once the cast is done ([`Self::measure_whole`]), not row by row here.
        let per_row = self.config.sensor.blurred(&self.config.profile).is_none();
        let (caster, hits, cache) = (&self.caster, &mut self.hits, &mut self.tile_caches[0]);
        let job = |((row, mut band), labels): ((TileRow, MeasureBand), &mut [u8])| {
            let hits = row.cast();
            if per_row {
                ctx.measure(&mut band, hits);
            }
            for (l, px) in labels.iter_mut().zip(hits.chunks_exact(spp)) {
                *l = match px[spp / 2] {
                    Some(h) => objects[h.object as usize].label as u8,
                    None => Label::Background as u8,
                };
            }
        };
        // The tile rows go to whichever thread asks next, so a row that is slow (the
        // person's) does not hold up a fixed share. Rows are independent, so the bytes are
        // the same on any number of threads.
        let rows = caster
            .tile_rows(hits, cache)
            .into_serial_iter()
            .zip(bands.into_serial_iter())
            .zip(truth.labels.chunks_mut(w * BAND_ROWS));
        let queue = std::sync::Mutex::new(rows);
        let drain = || loop {
            // A poisoned lock means another thread's row panicked; the scope re-raises it.
            let next = queue.lock().unwrap_or_else(|e| e.into_inner()).next();
            match next {
                Some(row) => job(row),
                None => break,
            }
        };
        let helpers = self.pool.current_num_threads().saturating_sub(1);
        if helpers == 0 {
            // One thread: on the calling thread, as handing a frame to a pool and back
            // costs two thread wake-ups.
            drain();
        } else {
            // On the pool's threads, the caller waiting: a caller that worked too would
            // keep its core, and the woken helper often found none free until the frame
            // was done (a quarter of frames went unhelped on this 2-core machine).
            // One drain per thread, split by `join` (no job on the heap).
            self.pool.install(|| {
                (0..helpers + 1)
                    .into_par_iter()
                    .with_max_len(1)
                    .for_each(|_| drain())
            });
        }
        Ok(())
    }

    /// Fills the truth of frame `i` besides the labels (already written) and the sensor's
    /// images.
    fn fill_truth(&self, i: u64, truth: &mut Truth) {
        let grid = self.caster.grid();
        truth.frame = i;
        truth.time_s = self.frame_time(i);
        let objects = self.scene.objects();
        truth.hands.clear();
        let Some(user) = self.scene.user() else {
            return;
        };
        let k = &self.config.profile.intrinsics;
        for side in Side::BOTH {
            let to_camera = self.scene.to_camera();
            let palm = to_camera.transform_point3(user.model.palm_world(&user.world, side));
            let tip = to_camera.transform_point3(user.model.index_tip_world(&user.world, side));
            let label = match side {
                Side::Left => Label::LeftHand,
                Side::Right => Label::RightHand,
            };
            let tip_px = k.project(tip.to_array());
            let in_image = tip_px.is_some_and(|[u, v]| {
                u >= -0.5
                    && v >= -0.5
                    && u < grid.width() as f32 - 0.5
                    && v < grid.height() as f32 - 0.5
            });
            // Visible when nothing is in front of the fingertip: the ray toward it first meets
            // this hand near the tip, or nothing before it. The tip is on the finger's
            // outline, so a ray aimed at it can graze past the finger seen side on (an open
            // palm facing the camera) and meet the wall: that tip is in plain view.
            let fingertip_visible = in_image
                && tip.length() > 1e-3
                && self
                    .caster
                    .cast_ray(Vec3::ZERO, tip.normalize())
                    .is_none_or(|h| {
                        let own = objects[h.object as usize].label == label;
                        h.distance > tip.length() + TIP_VISIBLE_M
                            || own && h.distance > tip.length() - TIP_VISIBLE_M
                    });
            truth.hands.push(HandTruth {
                side,
                palm_m: palm.to_array(),
                fingertip_m: tip.to_array(),
                palm_px: k.project(palm.to_array()),
                fingertip_px: tip_px,
                // A comparison per pixel (vectorised), not a histogram: every increment
                // of a histogram's background count waits for the one before.
                visible_pixels: count_equal(&truth.labels, label as u8),
                fingertip_visible,
                plane_distance_m: self
                    .config
                    .planes
                    .iter()
                    .map(|p| p.signed_distance(tip))
                    .collect(),
                reached: user.reached[side.index()],
                at_rest: user.at_rest[side.index()],
                body_clearance_m: self.body_clearance(&truth.labels, tip, tip_px),
            });
        }
    }

    /// The distance from the fingertip `tip` (camera frame, m; at pixel `tip_px`) to the
    /// nearest point this frame's rays hit on a body other than the user's own arms and
    /// hands, m, up to [`CLEARANCE_MAX_M`] (each pixel's middle sample, where `labels` says
    /// a body). A pinhole's rays of one pixel row lie in a plane through the camera, and so
    /// do those of one column: rows and columns whose plane is farther from the fingertip
    /// than the nearest point found so far are not visited.
    fn body_clearance(&self, labels: &[u8], tip: Vec3, tip_px: Option<[f32; 2]>) -> f32 {
        let grid = self.caster.grid();
        let k = &self.config.profile.intrinsics;
        let (w, h) = (grid.width() as usize, grid.height() as usize);
        let spp = grid.samples_per_pixel();
        let Some([_, v]) = tip_px.filter(|_| tip.z > 1e-3) else {
            return CLEARANCE_MAX_M;
        };
        let at = |x: usize, y: usize| (y * w + x) * spp + spp / 2;
        // The rays' slopes x/z and y/z at column / row 0; each pixel adds 1/fx or 1/fy.
        let d0 = grid.dir(at(0, 0));
        let (tx0, ty0) = (d0.x / d0.z, d0.y / d0.z);
        // The pixels (first, last) of one axis whose plane lies nearer than `r`.
        let span = |a: f32, t0: f32, f: f32, len: usize, r: f32| {
            let (lo, hi) = slopes_within(a, tip.z, r);
            let first = ((lo - t0) * f).floor() - 1.0;
            let last = ((hi - t0) * f).ceil() + 1.0;
            (
                first.clamp(0.0, len as f32 - 1.0) as usize,
                last.clamp(0.0, len as f32 - 1.0) as usize,
            )
        };
        let v = (v.round().max(0.0) as usize).min(h - 1);
        let body = Label::Body as u8;
        // Squared while searching.
        let mut nearest = CLEARANCE_MAX_M * CLEARANCE_MAX_M;
        let visit_row = |y: usize, nearest: &mut f32| {
            let (x0, x1) = span(tip.x, tx0, k.fx, w, nearest.sqrt());
            for x in x0..=x1 {
                // The label image first: one byte a pixel, and most pixels are no body.
                if labels[y * w + x] != body {
                    continue;
                }
                let i = at(x, y);
                let Some(hit) = self.hits[i] else { continue };
                if self.obstacle[hit.object as usize] {
                    *nearest = nearest.min((grid.dir(i) * hit.distance - tip).length_squared());
                }
            }
        };
        // Outward from the fingertip's row, so that near points narrow the search early.
        for y in v..h {
            if y > span(tip.y, ty0, k.fy, h, nearest.sqrt()).1 {
                break;
            }
            visit_row(y, &mut nearest);
        }
        for y in (0..v).rev() {
            if y < span(tip.y, ty0, k.fy, h, nearest.sqrt()).0 {
                break;
            }
            visit_row(y, &mut nearest);
        }
        nearest.sqrt()
    }

    /// A [`DepthSource`] over the scenario's frames (ground truth dropped).
    pub fn into_source(self) -> SimSource {
        let p = &self.config.profile;
        let info = StreamInfo {
            name: p.name.clone(),
            width: p.width,
            height: p.height,
            fps: p.fps,
            intrinsics: p.intrinsics,
            kind: p.kind,
            encoding: p.encoding,
            live: false,
        };
        SimSource {
            sim: self,
            info,
            next: 0,
        }
    }
}

/// The slopes `t` (a ray's x/z, or y/z) whose plane of rays through the camera lies
/// nearer than `r` to a point of lateral coordinate `a` and depth `z`:
/// `|a − t z| / √(1 + t²) < r`, an interval (every slope when `z ≤ r`).
fn slopes_within(a: f32, z: f32, r: f32) -> (f32, f32) {
    let zz = z * z - r * r;
    if zz <= 0.0 {
        return (f32::NEG_INFINITY, f32::INFINITY);
    }
    let root = r * (a * a + zz).sqrt();
    ((a * z - root) / zz, (a * z + root) / zz)
}

/// Whether a hit on an object of `person` (the person and part, when it is one) counts
/// against a hand's clearance: the user's torso, head and legs, and anyone else, not the
/// user's own arms and hands nor the room.
fn is_obstacle(person: Option<(usize, Part)>) -> bool {
    match person {
        Some((0, part)) => part == Part::Body,
        Some(_) => true,
        None => false,
    }
}

/// How many of `values` equal `v`.
fn count_equal(values: &[u8], v: u8) -> u32 {
    // Per-lane byte sums over blocks short enough not to overflow, so the comparison
    // vectorises (a plain count is a scalar loop).
    values
        .chunks(255)
        .map(|block| block.iter().map(|&x| (x == v) as u8).sum::<u8>() as u32)
        .sum()
}

/// The simulator as a frame source.
#[derive(Debug)]
pub struct SimSource {
    sim: Simulator,
    info: StreamInfo,
    next: u64,
}

impl SimSource {
    /// Frames in the scenario.
    pub fn frame_count(&self) -> u64 {
        self.sim.frame_count()
    }
}

impl DepthSource for SimSource {
    fn info(&self) -> &StreamInfo {
        &self.info
    }

    fn next_frame(&mut self) -> Result<Option<DepthFrame>, SourceError> {
        if self.next >= self.sim.frame_count() {
            return Ok(None);
        }
        let (frame, _) = self
            .sim
            .render(self.next)
            .map_err(|e| SourceError::Backend {
                source_name: "sim".into(),
                message: e.to_string(),
            })?;
        self.next += 1;
        Ok(Some(frame))
    }
}

/// The reference scene of the benchmarks and tests: one person (1.75 m, mesh detail 1.2:
/// about 31 000 triangles) 1.4 m from a Zcam, tapping with the right hand while the left hand holds
/// still, in a room whose back wall is 2.8 m away.
pub fn reference_config() -> SimConfig {
    use crate::actor::ActorSpec;
    use crate::script::Gesture;
    SimConfig {
        profile: SensorProfile::zcam(),
        sensor: SensorModel::Ideal,
        rays_per_pixel_axis: 1,
        scene: SceneSpec {
            people: vec![ActorSpec {
                body: crate::BodyParams::default(),
                position_m: [0.0, 1.4],
                yaw_deg: 0.0,
                sway_m: 0.01,
                walk: None,
                skin_albedo: None,
                clothing: Default::default(),
                gestures: vec![
                    Gesture::Tap {
                        hand: Side::Right,
                        at: [-0.1, 0.0, 0.95],
                        start_s: 0.5,
                        duration_s: 0.8,
                        hover_m: 0.06,
                        push_m: 0.025,
                    },
                    Gesture::Hold {
                        hand: Side::Left,
                        at: [0.15, 0.05, 1.05],
                        start_s: 0.5,
                        duration_s: 1.0,
                    },
                ],
            }],
            room: crate::room::RoomSpec {
                wall_distance_m: 2.8,
                ..Default::default()
            },
            detail: 1.2,
            ..SceneSpec::default()
        },
        planes: vec![TouchPlane::at_z(1.0), TouchPlane::at_z(0.95)],
        duration_s: 2.0,
        seed: 1,
        threads: 1,
        phase_interval_s: None,
        multipath_patches: None,
        edge_filter: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensor::Radiometry;
    use proptest::prelude::*;

    /// The fused path (each tile row cast, then measured and labelled) gives the bytes of
    /// the plain one: the whole frame cast tile row by tile row on one thread with nothing
    /// cached, then measured by each model's per-pixel definition, then labelled.
    #[test]
    fn fused_frames_equal_cast_then_per_pixel_measure() {
        for (profile, sub, threads) in [
            (SensorProfile::zcam(), 1, 1),
            (SensorProfile::zcam(), 2, 2),
            (SensorProfile::kinect_v2(), 1, 2),
        ] {
            let mut cfg = reference_config();
            cfg.sensor = SensorModel::Physical(Radiometry::for_profile(&profile).expect("preset"));
            cfg.profile = profile;
            cfg.rays_per_pixel_axis = sub;
            cfg.threads = threads;
            let mut sim = Simulator::new(cfg).expect("simulator");
            let mut fused = sim.blank_frame().expect("frame");
            let mut truth = Truth::default();
            for i in [0, 17, 18, 31] {
                sim.render_into(i, &mut fused, &mut truth).expect("render");
                let mut hits = vec![None; sim.caster.grid().len()];
                sim.caster.cast_all_serial(&mut hits);
                let inputs = SensorInputs {
                    profile: &sim.config.profile,
                    grid: sim.caster.grid(),
                    hits: &hits,
                    albedo: &sim.albedo,
                    seed: sim.config.seed,
                    frame: i,
                    phase_hits: None,
                    multipath: None,
                    edge_filter: None,
                };
                let (mut plain, mut out) =
                    (sim.blank_frame().expect("frame"), SensorOutputs::default());
                sim.config
                    .sensor
                    .measure_reference(&inputs, &mut plain, &mut out)
                    .expect("measure");
                plain.fill_amplitude(&out.amplitude).expect("amplitude");
                assert_eq!(
                    fused.samples(),
                    plain.samples(),
                    "frame {i}, {sub}x{sub} rays"
                );
                assert_eq!(fused.amplitude(), plain.amplitude(), "frame {i}");
                assert_eq!(truth.flags, out.flags, "frame {i}");
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&truth.sigma_m), bits(&out.sigma_m), "frame {i}");
                let spp = sim.caster.grid().samples_per_pixel();
                let objects = sim.scene.objects();
                let labels: Vec<u8> = hits
                    .chunks_exact(spp)
                    .map(|px| {
                        px[spp / 2].map_or(Label::Background as u8, |h| {
                            objects[h.object as usize].label as u8
                        })
                    })
                    .collect();
                assert_eq!(truth.labels, labels, "frame {i}");
                // The comparison covers the person, not just the room.
                assert!(truth.labels.contains(&(Label::Body as u8)));
            }
        }
    }

    /// The body clearance, a pruned search around the fingertip, is the nearest of all the
    /// frame's hits on the torso, head and legs (a whole-image search). Hands hanging
    /// by the thighs (the person 2.4 m away, frame 0) are a few cm from them; held out to
    /// 0.95 and 1.05 m before a person at 1.4 m (frames 30 and 40, one ray a pixel and
    /// 2×2), 0.2 m or more.
    #[test]
    fn the_body_clearance_is_the_nearest_torso_head_or_leg_point() {
        let mut far = reference_config();
        far.scene.people[0].position_m = [0.0, 2.4];
        let mut sub2 = reference_config();
        sub2.rays_per_pixel_axis = 2;
        for (cfg, frames, hanging) in [
            (far, [0, 1], true),
            (reference_config(), [30, 40], false),
            (sub2, [31, 41], false),
        ] {
            let mut sim = Simulator::new(cfg).expect("simulator");
            let mut frame = sim.blank_frame().expect("frame");
            let mut truth = Truth::default();
            for i in frames {
                sim.render_into(i, &mut frame, &mut truth).expect("render");
                let grid = sim.caster.grid();
                let spp = grid.samples_per_pixel();
                let objects = sim.scene.objects();
                for h in truth.hands.iter().filter(|h| h.fingertip_visible) {
                    let tip = Vec3::from(h.fingertip_m);
                    let brute = (0..grid.len() / spp)
                        .filter_map(|p| {
                            let i = p * spp + spp / 2;
                            let hit = sim.hits[i]?;
                            is_obstacle(objects[hit.object as usize].person)
                                .then(|| (grid.dir(i) * hit.distance - tip).length())
                        })
                        .fold(CLEARANCE_MAX_M, f32::min);
                    assert_eq!(h.body_clearance_m, brute, "frame {i} {:?}", h.side);
                    let c = h.body_clearance_m;
                    if hanging {
                        assert!(c < 0.1, "frame {i} {:?}: {c}", h.side);
                    } else {
                        assert!(c >= 0.2, "frame {i} {:?}: {c}", h.side);
                    }
                }
                assert!(truth.hands.iter().any(|h| h.fingertip_visible), "frame {i}");
            }
        }
    }

    proptest! {
        /// The blocked, vectorised count equals a plain count, across block edges.
        #[test]
        fn count_equal_counts(values in prop::collection::vec(0u8..5, 0..2000), v in 0u8..5) {
            let plain = values.iter().filter(|&&x| x == v).count() as u32;
            prop_assert_eq!(super::count_equal(&values, v), plain);
        }
    }
}
