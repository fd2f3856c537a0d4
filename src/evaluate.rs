//! Scenario → simulation → tracker → score, in memory, and the checks of a scenario's
//! `[expect]` bounds; plus reading the truth and the tracks back from files.

use std::path::{Path, PathBuf};

use serde::Serialize;
use vts_camera::DepthFrame;
use vts_sim::{Simulator, Truth};
use vts_tracker::touch::ScreenMap;
use vts_tracker::{Output, Tracker, TrackerConfig};

use crate::bounds::Side;
use crate::interact::InteractionScore;
use crate::scenario::Scenario;
use crate::score::{score, Metrics, ScoreConfig};
use crate::settings::Settings;
use crate::HarnessError;

/// One `[expect]` bound against its measured value.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// The bound's key (`recall_min`, …).
    pub key: &'static str,
    /// The bound.
    pub bound: f64,
    /// Whether it is a minimum (else a maximum).
    pub minimum: bool,
    /// The measured value; `None` when the metric is undefined (no touches, say).
    pub measured: Option<f64>,
    /// Whether the bound holds (an undefined value fails).
    pub pass: bool,
}

/// Checks `metrics` (and the interaction score, when the scenario has one) against the
/// scenario's `[expect]` bounds.
pub fn check(
    sc: &Scenario,
    metrics: &Metrics,
    interaction: Option<&InteractionScore>,
) -> Vec<Check> {
    sc.expect
        .bounds()
        .into_iter()
        .map(|(k, bound)| {
            let measured = k.measured(metrics, interaction);
            Check {
                key: k.key,
                bound,
                minimum: k.side == Side::Min,
                measured,
                pass: measured.is_some_and(|v| k.holds(bound, v)),
            }
        })
        .collect()
}

/// A simulated scenario: its frames and truth.
#[derive(Debug, Clone)]
pub struct Simulated {
    /// Depth frames.
    pub frames: Vec<DepthFrame>,
    /// Ground truth per frame.
    pub truth: Vec<Truth>,
    /// The camera.
    pub profile: vts_camera::SensorProfile,
}

/// Simulates `sc` on one thread (scenarios run in parallel instead).
pub fn simulate(sc: &Scenario) -> Result<Simulated, HarnessError> {
    let mut sim = Simulator::new(sc.sim_config(1)?)?;
    let profile = sim.config().profile.clone();
    let n = sim.frame_count();
    let (mut frames, mut truth) = (
        Vec::with_capacity(n as usize),
        Vec::with_capacity(n as usize),
    );
    for i in 0..n {
        let (f, t) = sim.render(i)?;
        frames.push(f);
        truth.push(t);
    }
    Ok(Simulated {
        frames,
        truth,
        profile,
    })
}

/// The tracker's outputs for `frames` under `cfg`.
pub fn track_frames(
    frames: &[DepthFrame],
    profile: &vts_camera::SensorProfile,
    cfg: TrackerConfig,
) -> Result<Vec<Output>, HarnessError> {
    let mut t = Tracker::new(cfg, profile.intrinsics, profile.width, profile.height)?;
    frames.iter().map(|f| Ok(t.process(f)?.clone())).collect()
}

/// The screen map the tracker uses for `cfg` on `profile`.
pub fn screen_for(
    cfg: &TrackerConfig,
    width: u32,
    height: u32,
    k: &vts_camera::Intrinsics,
) -> ScreenMap {
    ScreenMap::new(&cfg.touch, [width as f32 / k.fx, height as f32 / k.fy])
}

/// One scenario's result.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioResult {
    /// The scenario's name.
    pub name: String,
    /// Its metrics.
    pub metrics: Metrics,
    /// Its `[expect]` checks.
    pub checks: Vec<Check>,
    /// The interaction runs, when the scenario has an `[interaction]` section.
    pub interaction: Option<InteractionScore>,
}

impl ScenarioResult {
    /// Whether every check passed.
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.pass)
    }
}

/// Scores `outputs` against `truth` (a run of `sc` on `profile` under `cfg`): the metrics,
/// the interaction runs when the scenario has an `[interaction]` section, and its bounds.
pub fn score_run(
    sc: &Scenario,
    truth: &[Truth],
    outputs: &[Output],
    cfg: &TrackerConfig,
    profile: &vts_camera::SensorProfile,
) -> ScenarioResult {
    let p = profile;
    let screen = screen_for(cfg, p.width, p.height, &p.intrinsics);
    let metrics = score(truth, outputs, cfg, &screen, p.fps, &ScoreConfig::default());
    let interaction = sc
        .interaction
        .as_ref()
        .map(|spec| crate::interact::score(spec, truth, outputs, p.fps));
    ScenarioResult {
        name: sc.name.clone(),
        checks: check(sc, &metrics, interaction.as_ref()),
        metrics,
        interaction,
    }
}

/// Scores `outputs` of `sim` under `cfg` and checks the scenario's bounds.
pub fn result_of(
    sc: &Scenario,
    sim: &Simulated,
    outputs: &[Output],
    cfg: &TrackerConfig,
) -> ScenarioResult {
    score_run(sc, &sim.truth, outputs, cfg, &sim.profile)
}

/// Simulates, tracks (with `settings` laid round the scenario's own) and scores one
/// scenario.
///
/// Frame by frame, in one frame's memory: each frame is tracked as soon as it is rendered
/// and only the truth's hands are kept (scoring reads nothing else), so a run allocates
/// no per-frame images; [`simulate`] then [`track_frames`] gives the same result.
pub fn evaluate(sc: &Scenario, settings: &Settings) -> Result<ScenarioResult, HarnessError> {
    let mut one = evaluate_noise_seeds(sc, settings, &[sc.noise()])?;
    one.pop().ok_or(HarnessError::Interrupted)
}

/// [`evaluate`] under several realisations of the sensor's noise (`noise_seeds`; the
/// scene, clutter included, stays as the scenario's `seed` places it), one result each.
///
/// The rays of each frame are cast once and measured once per seed
/// ([`Simulator::remeasure_into`]), each seed's frame tracked by its own tracker: result
/// `k` is what [`evaluate`] gives with the noise seeded by `noise_seeds[k]`, at a fraction
/// of the cost of separate runs.
pub fn evaluate_noise_seeds(
    sc: &Scenario,
    settings: &Settings,
    noise_seeds: &[u64],
) -> Result<Vec<ScenarioResult>, HarnessError> {
    let cfg = settings.for_scenario(sc)?;
    let mut sim = Simulator::new(sc.sim_config(1)?)?;
    let Some((&first, others)) = noise_seeds.split_first() else {
        return Ok(Vec::new());
    };
    sim.set_noise_seed(first);
    let profile = sim.config().profile.clone();
    let n = sim.frame_count() as usize;
    let mut trackers = noise_seeds
        .iter()
        .map(|_| Tracker::new(cfg, profile.intrinsics, profile.width, profile.height))
        .collect::<Result<Vec<_>, _>>()?;
    let mut outputs: Vec<Vec<Output>> = noise_seeds.iter().map(|_| Vec::with_capacity(n)).collect();
    let mut truth = Vec::with_capacity(n);
    let (mut frame, mut t) = (sim.blank_frame()?, Truth::default());
    for i in 0..n as u64 {
        sim.render_into(i, &mut frame, &mut t)?;
        outputs[0].push(trackers[0].process(&frame)?.clone());
        for (k, &seed) in others.iter().enumerate() {
            sim.remeasure_into(i, seed, &mut frame)?;
            outputs[k + 1].push(trackers[k + 1].process(&frame)?.clone());
        }
        // The hands' truth is the scene's: the same under every noise seed.
        truth.push(Truth {
            frame: t.frame,
            time_s: t.time_s,
            hands: t.hands.clone(),
            ..Truth::default()
        });
    }
    Ok(outputs
        .iter()
        .map(|o| score_run(sc, &truth, o, &cfg, &profile))
        .collect())
}

/// The `*.toml` files of `dir`, sorted by path.
pub fn toml_files(dir: &Path) -> Result<Vec<PathBuf>, HarnessError> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|source| HarnessError::Io {
            path: dir.into(),
            source,
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    Ok(paths)
}

/// The scenario files of `dir` (`*.toml`, sorted), parsed.
pub fn library(dir: &Path) -> Result<Vec<(PathBuf, Scenario)>, HarnessError> {
    toml_files(dir)?
        .into_iter()
        .map(|p| Scenario::load(&p).map(|s| (p, s)))
        .collect()
}

fn lines_of<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Vec<T>, HarnessError> {
    let text = std::fs::read_to_string(path).map_err(|source| HarnessError::Io {
        path: path.into(),
        source,
    })?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            serde_json::from_str(l).map_err(|e| HarnessError::Scenario {
                path: path.display().to_string(),
                line: i + 1,
                column: e.column(),
                message: e.to_string(),
            })
        })
        .collect()
}

/// The truth of a recording made by `vts generate` (`truth.jsonl`).
pub fn load_truth(recording: &Path) -> Result<Vec<Truth>, HarnessError> {
    lines_of(&recording.join("truth.jsonl"))
}

/// Tracker outputs as `vts track` writes them.
pub fn load_tracks(path: &Path) -> Result<Vec<Output>, HarnessError> {
    lines_of(path)
}

/// The truth of `recording` and the tracks at `tracks`, checked to pair frame by frame:
/// as many tracks as truth frames, line `i` of each for the same frame number. Tracks of
/// another recording, cut short, too long or reordered are refused (scoring them would
/// report on frames that were never tracked).
pub fn load_paired(
    recording: &Path,
    tracks: &Path,
) -> Result<(Vec<Truth>, Vec<Output>), HarnessError> {
    let truth = load_truth(recording)?;
    let outputs = load_tracks(tracks)?;
    let bad = |message: String| {
        Err(HarnessError::Pairing {
            tracks: tracks.to_path_buf(),
            truth: recording.join("truth.jsonl"),
            message,
        })
    };
    if outputs.len() != truth.len() {
        return bad(format!(
            "{} frames of tracks for {} frames of truth; expected one line per frame",
            outputs.len(),
            truth.len()
        ));
    }
    if let Some((i, (t, o))) = truth
        .iter()
        .zip(&outputs)
        .enumerate()
        .find(|(_, (t, o))| t.frame != o.frame)
    {
        return bad(format!(
            "line {} is frame {}, the truth's line {} frame {}; expected the same frames in \
             the same order",
            i + 1,
            o.frame,
            i + 1,
            t.frame
        ));
    }
    Ok((truth, outputs))
}
