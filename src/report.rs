//! Reports a person opens: plots of a run.

use std::path::Path;

use vts_sim::Truth;
use vts_tracker::Output;

use crate::scenario::Scenario;
use crate::HarnessError;

/// The files [`write_plots`] writes.
pub const FILES: [&str; 0] = [];

/// Writes the run's plots into `dir`.
pub fn write_plots(
    _dir: &Path,
    _truth: &[Truth],
    _outputs: &[Output],
    _sc: &Scenario,
) -> Result<(), HarnessError> {
    Ok(())
}
