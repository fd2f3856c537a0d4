//! Point clouds of recorded frames: `vts cloud`.
//!
//! One frame of a recording back-projected with the recording's intrinsics (radial or z as
//! its sidecar says), all its valid samples or only the pixels the tracker segments as hands
//! (the hand mask of the same frame, with the settings `vts track` would use).

use std::path::Path;

use vts_camera::recording::Recording;
use vts_camera::{PlyFormat, PointCloud};
use vts_tracker::{Tracker, TrackerConfig};

use crate::HarnessError;

/// Frame `index` of the recording at `dir` as a point cloud; with `hands`, only the pixels
/// the tracker (with that configuration) finds to be hands.
pub fn cloud_of_frame(
    dir: &Path,
    index: usize,
    hands: Option<TrackerConfig>,
) -> Result<PointCloud, HarnessError> {
    let rec = Recording::open(dir)?;
    let m = rec.meta().clone();
    let frame = rec.frame(index)?;
    let mask = match hands {
        Some(cfg) => {
            let mut tracker = Tracker::new(cfg, m.intrinsics, m.width, m.height)?;
            tracker.process(&frame)?;
            Some(
                tracker
                    .scratch()
                    .mask
                    .data()
                    .iter()
                    .map(|&v| v != 0)
                    .collect::<Vec<bool>>(),
            )
        }
        None => None,
    };
    Ok(PointCloud::from_frame(
        &frame,
        &m.intrinsics,
        mask.as_deref(),
    )?)
}

/// [`cloud_of_frame`] written to `out` as PLY (whole or not at all); returns the number of
/// points.
pub fn write_cloud(
    dir: &Path,
    index: usize,
    hands: Option<TrackerConfig>,
    out: &Path,
    format: PlyFormat,
    replace: vts_camera::output::Replace,
) -> Result<usize, HarnessError> {
    vts_camera::output::check_file_target(out, replace, crate::output::is_vts_ply)?;
    let cloud = cloud_of_frame(dir, index, hands)?;
    vts_camera::output::write_output_file(out, replace, crate::output::is_vts_ply, |tmp| {
        cloud.write_ply(tmp, format)
    })?;
    Ok(cloud.len())
}
