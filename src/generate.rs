//! `vts generate`: simulate a scenario and write the recording plus its ground truth.
//!
//! The output folder holds the recording (see `vts_camera::recording`) and, beside it:
//!
//! ```text
//! truth.jsonl          one JSON object per frame: frame, time_s, hands (see vts_sim::HandTruth)
//! labels/<t>.png       8-bit label image per frame (0 background, 1 body, 2 left hand,
//!                      3 right hand, 4 prop)
//! flags/<t>.png        8-bit sensor flags per pixel (1 saturated, 2 wrapped, 4 invalid,
//!                      8 mixed, 16 outside the range; see vts_sim::sensor::flags)
//! sigma/<t>.png        16-bit predicted depth σ per pixel in 0.1 mm (physical model only)
//! amplitude/<t>.png    16-bit amplitude in units of 16 electrons (physical model only)
//! scenario.toml        the scenario that made it
//! ```
//!
//! Everything is written into a hidden staging folder and renamed into place at the end, so
//! an interrupted run leaves no folder that looks complete.

use std::io::Write;
use std::path::{Path, PathBuf};

use vts_camera::recording::{frame_file_name, write_png_gray, RecordingMeta, RecordingWriter};
use vts_camera::DepthSamples;
use vts_sim::Simulator;

use crate::output::Writing;
use crate::scenario::Scenario;
use crate::HarnessError;

/// What a generation run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct GenerateSummary {
    /// The output folder.
    pub out: PathBuf,
    /// Frames written.
    pub frames: u64,
    /// Triangles in the scene.
    pub triangles: usize,
}

/// Simulates `scenario` (its text `scenario_text` is stored alongside) into `out`, calling
/// `progress(done, total)` after each frame; `writing` says what an existing `out` may be
/// and stops the run (leaving nothing) when its flag is set.
pub fn generate(
    scenario: &Scenario,
    scenario_text: &str,
    out: &Path,
    threads: usize,
    writing: Writing,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<GenerateSummary, HarnessError> {
    vts_camera::output::check_dir_target(out, writing.replace)?;
    let config = scenario.sim_config(threads)?;
    let p = config.profile.clone();
    let mut sim = Simulator::new(config)?;
    sim.set_noise_seed(scenario.noise());
    let meta = RecordingMeta::for_profile(&p);
    let mut writer = RecordingWriter::create(out, meta, writing.replace)?;
    let staging = writer.staging_dir().to_path_buf();
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| HarnessError::Io { path, source }
    };
    let physical = matches!(
        sim.config().sensor,
        vts_sim::sensor::SensorModel::Physical(_)
    );
    let dirs: Vec<&str> = if physical {
        vec!["labels", "flags", "sigma", "amplitude"]
    } else {
        vec!["labels", "flags"]
    };
    for d in &dirs {
        let dir = staging.join(d);
        std::fs::create_dir_all(&dir).map_err(io(&dir))?;
    }
    let truth_path = staging.join("truth.jsonl");
    let truth_file = std::fs::File::create(&truth_path).map_err(io(&truth_path))?;
    let mut truth_out = std::io::BufWriter::new(truth_file);
    let scenario_path = staging.join("scenario.toml");
    std::fs::write(&scenario_path, scenario_text).map_err(io(&scenario_path))?;

    let total = sim.frame_count();
    let mut frame = sim.blank_frame()?;
    let mut truth = vts_sim::Truth::default();
    let mut bytes = DepthSamples::Codes8(Vec::new());
    let mut words = DepthSamples::Unit16(Vec::new());
    for i in 0..total {
        writing.check_stop()?;
        sim.render_into(i, &mut frame, &mut truth)?;
        writer.write(&frame)?;
        let name = frame_file_name(frame.timestamp_s);
        for (dir, src) in [("labels", &truth.labels), ("flags", &truth.flags)] {
            if let DepthSamples::Codes8(v) = &mut bytes {
                v.clear();
                v.extend_from_slice(src);
            }
            write_png_gray(&staging.join(dir).join(&name), p.width, p.height, &bytes)?;
        }
        if physical {
            if let DepthSamples::Unit16(v) = &mut words {
                v.clear();
                v.extend(
                    truth
                        .sigma_m
                        .iter()
                        .map(|s| (s * 1e4).round().clamp(0.0, 65535.0) as u16),
                );
            }
            write_png_gray(
                &staging.join("sigma").join(&name),
                p.width,
                p.height,
                &words,
            )?;
            if let (Some(a), DepthSamples::Unit16(v)) = (frame.amplitude(), &mut words) {
                v.clear();
                v.extend_from_slice(a);
            }
            write_png_gray(
                &staging.join("amplitude").join(&name),
                p.width,
                p.height,
                &words,
            )?;
        }
        let line = serde_json::to_string(&truth).map_err(|e| HarnessError::Io {
            path: truth_path.clone(),
            source: std::io::Error::other(e),
        })?;
        writeln!(truth_out, "{line}").map_err(io(&truth_path))?;
        progress(i + 1, total);
    }
    truth_out.flush().map_err(io(&truth_path))?;
    drop(truth_out);
    let triangles = sim.scene().triangle_count();
    let out = writer.finish()?;
    Ok(GenerateSummary {
        out,
        frames: total,
        triangles,
    })
}
