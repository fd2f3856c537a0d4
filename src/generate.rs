//! `vts generate`: simulate a scenario and write the recording plus its ground truth.
//!
//! The output folder holds the recording (see `vts_camera::recording`) and, beside it:
//!
//! ```text
//! truth.jsonl          one JSON object per frame: frame, time_s, hands (see vts_sim::HandTruth)
//! labels/<t>.png       8-bit label image per frame (0 background, 1 body, 2 left hand,
//!                      3 right hand, 4 prop)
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
/// `progress(done, total)` after each frame.
pub fn generate(
    scenario: &Scenario,
    scenario_text: &str,
    out: &Path,
    threads: usize,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<GenerateSummary, HarnessError> {
    let config = scenario.sim_config(threads)?;
    let p = config.profile.clone();
    let mut sim = Simulator::new(config)?;
    let meta = RecordingMeta::for_profile(&p);
    let mut writer = RecordingWriter::create(out, meta)?;
    let staging = writer.staging_dir().to_path_buf();
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| HarnessError::Io { path, source }
    };
    let labels_dir = staging.join("labels");
    std::fs::create_dir_all(&labels_dir).map_err(io(&labels_dir))?;
    let truth_path = staging.join("truth.jsonl");
    let truth_file = std::fs::File::create(&truth_path).map_err(io(&truth_path))?;
    let mut truth_out = std::io::BufWriter::new(truth_file);
    let scenario_path = staging.join("scenario.toml");
    std::fs::write(&scenario_path, scenario_text).map_err(io(&scenario_path))?;

    let total = sim.frame_count();
    let mut frame = sim.blank_frame()?;
    let mut truth = vts_sim::Truth::default();
    let mut labels = DepthSamples::Codes8(Vec::new());
    for i in 0..total {
        sim.render_into(i, &mut frame, &mut truth)?;
        writer.write(&frame)?;
        if let DepthSamples::Codes8(v) = &mut labels {
            v.clear();
            v.extend_from_slice(&truth.labels);
        }
        write_png_gray(
            &labels_dir.join(frame_file_name(frame.timestamp_s)),
            p.width,
            p.height,
            &labels,
        )?;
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
