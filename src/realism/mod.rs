//! The realism report: a real depth frame and a simulated frame of a comparable scene,
//! measured alike ([`stats`]) and set side by side, with the goals the simulator is held
//! to (`vts realism`, and the mirror scenarios' test).
//!
//! The goals (issue 16): the simulated frame's invalid fraction within ±25 % (relative) of
//! the real one's, its edge fray width within ±1 px, its noise slope (mm per m of depth)
//! within ±20 %.

pub mod picture;
pub mod stats;

use std::path::Path;

use vts_camera::recording::Recording;
use vts_camera::DepthFrame;
use vts_sim::Simulator;

use crate::real::{self, RealCase};
use crate::scenario::Scenario;
use crate::HarnessError;
pub use stats::{frame_stats, FrameStats};

/// Relative tolerance of the invalid fraction.
pub const INVALID_TOLERANCE: f64 = 0.25;
/// Tolerance of the fray width, px.
pub const FRAY_TOLERANCE_PX: f64 = 1.0;
/// Relative tolerance of the noise slope.
pub const SLOPE_TOLERANCE: f64 = 0.20;

/// Frame `index` of a real recording: a real-frame case file (`scenarios/real/*.toml`,
/// with its annotations' intrinsics and unit) or a recording folder vts wrote or imported.
/// `Ok(None)`: the case's data folder is absent (a skip off CI, see [`real::locate`]).
pub fn real_frame(path: &Path, index: usize) -> Result<Option<DepthFrame>, HarnessError> {
    if path.is_dir() {
        let rec = Recording::open(path)?;
        return Ok(Some(rec.frame(index)?));
    }
    let case = RealCase::load(path)?;
    let Some(loaded) = real::load(path, &case)? else {
        return Ok(None);
    };
    let mut frames = loaded.read_frames()?;
    let n = frames.len();
    if index >= n {
        return Err(HarnessError::Usage {
            what: "--frame",
            value: index.to_string(),
            message: format!("expected a frame of {} (it has {n})", path.display()),
        });
    }
    Ok(Some(frames.swap_remove(index)))
}

/// Frame `index` of a scenario, simulated on `threads` threads (0: all cores).
pub fn simulated_frame(
    scenario: &Scenario,
    index: u64,
    threads: usize,
) -> Result<DepthFrame, HarnessError> {
    let mut sim = Simulator::new(scenario.sim_config(threads)?)?;
    Ok(sim.render(index)?.0)
}

/// One line of the report: a statistic of both frames and, where it has a goal, whether
/// the simulated one meets it.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// What is measured, with its unit.
    pub name: String,
    /// On the real frame (`None`: nothing to measure).
    pub real: Option<f64>,
    /// On the simulated frame.
    pub sim: Option<f64>,
    /// The goal, and whether it is met.
    pub goal: Option<(String, bool)>,
}

/// The report's rows for a real and a simulated frame's statistics.
pub fn rows(real: &FrameStats, sim: &FrameStats) -> Vec<Row> {
    let pct = |v: f64| Some(100.0 * v);
    let mut rows = vec![
        goal_row(
            "invalid pixels, %",
            pct(real.invalid_fraction),
            pct(sim.invalid_fraction),
            Tolerance::Relative(INVALID_TOLERANCE),
        ),
        row(
            "scattered invalid pixels, % of frame",
            pct(real.scattered_invalid_fraction),
            pct(sim.scattered_invalid_fraction),
        ),
        row(
            "depth steps > 100 mm (rows + columns)",
            Some(real.edges.steps as f64),
            Some(sim.edges.steps as f64),
        ),
        goal_row(
            "edge fray width, px",
            Some(real.edges.fray_width_px),
            Some(sim.edges.fray_width_px),
            Tolerance::Absolute(FRAY_TOLERANCE_PX),
        ),
        row(
            "within 3 px of a step: invalid, %",
            pct(real.edges.invalid_fraction),
            pct(sim.edges.invalid_fraction),
        ),
        row(
            "within 3 px of a step: intermediate depth, %",
            pct(real.edges.intermediate_fraction),
            pct(sim.edges.intermediate_fraction),
        ),
        goal_row(
            "noise slope, mm per m",
            real.noise_slope_mm_per_m,
            sim.noise_slope_mm_per_m,
            Tolerance::Relative(SLOPE_TOLERANCE),
        ),
    ];
    let band = |k: usize| match k {
        k if k == stats::DEPTH_BANDS => "no depth near".to_string(),
        k if k == stats::DEPTH_BANDS - 1 => format!("≥ {:.1} m", k as f32 * stats::BAND_M),
        k => format!(
            "{:.1}–{:.1} m",
            k as f32 * stats::BAND_M,
            (k + 1) as f32 * stats::BAND_M
        ),
    };
    for k in 0..=stats::DEPTH_BANDS {
        let (r, s) = (
            real.invalid_by_depth[k].fraction(),
            sim.invalid_by_depth[k].fraction(),
        );
        if r.is_some() || s.is_some() {
            rows.push(row(
                &format!("invalid at {}, %", band(k)),
                r.map(|v| 100.0 * v),
                s.map(|v| 100.0 * v),
            ));
        }
    }
    for (k, e) in stats::AMPLITUDE_EDGES.iter().enumerate() {
        let get = |f: &FrameStats| f.invalid_by_amplitude.get(k).and_then(|s| s.fraction());
        let (r, s) = (get(real), get(sim));
        if r.is_some() || s.is_some() {
            let hi = stats::AMPLITUDE_EDGES
                .get(k + 1)
                .map_or("".into(), |h| format!("–{h}"));
            rows.push(row(
                &format!("invalid at amplitude {e}{hi} × median, %"),
                r.map(|v| 100.0 * v),
                s.map(|v| 100.0 * v),
            ));
        }
    }
    for k in 0..stats::DEPTH_BANDS {
        let (r, s) = (&real.noise_by_depth[k], &sim.noise_by_depth[k]);
        let m =
            |b: &stats::NoiseBand| (b.patches >= stats::MIN_BAND_PATCHES).then_some(b.median_mm);
        if m(r).is_some() || m(s).is_some() {
            rows.push(row(&format!("noise at {}, mm", band(k)), m(r), m(s)));
        }
    }
    rows
}

enum Tolerance {
    Relative(f64),
    Absolute(f64),
}

fn row(name: &str, real: Option<f64>, sim: Option<f64>) -> Row {
    Row {
        name: name.into(),
        real,
        sim,
        goal: None,
    }
}

fn goal_row(name: &str, real: Option<f64>, sim: Option<f64>, tol: Tolerance) -> Row {
    let (text, met) = match tol {
        Tolerance::Relative(t) => (
            format!("±{:.0} %", 100.0 * t),
            real.zip(sim)
                .is_some_and(|(r, s)| (s - r).abs() <= t * r.abs()),
        ),
        Tolerance::Absolute(t) => (
            format!("±{t}"),
            real.zip(sim).is_some_and(|(r, s)| (s - r).abs() <= t),
        ),
    };
    Row {
        goal: Some((text, met)),
        ..row(name, real, sim)
    }
}

/// The rows as a text table.
pub fn table(rows: &[Row]) -> String {
    let mut out = format!(
        "{:<46} {:>9} {:>9}  goal\n",
        "statistic", "real", "simulated"
    );
    let cell = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2}"));
    for r in rows {
        let goal = match &r.goal {
            Some((g, true)) => format!("{g}: met"),
            Some((g, false)) => format!("{g}: SHORT"),
            None => String::new(),
        };
        out += &format!(
            "{:<46} {:>9} {:>9}  {goal}\n",
            r.name,
            cell(r.real),
            cell(r.sim)
        );
    }
    out
}
