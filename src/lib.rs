//! # vts: the harness
//!
//! Joins the virtual camera ([`vts_sim`]) and the tracker ([`vts_tracker`]) through the
//! frame contract ([`vts_camera`]): [scenarios](scenario) in TOML, [generation](generate)
//! of recordings with their ground truth, [tracking](track) of recordings,
//! [scoring](score) against the truth, [evaluation](evaluate) of the scenario library
//! against its expected metrics, [reports](report) (plots, overlay GIF), [live]
//! operation on cameras, recordings and the simulator in real time, and the main job,
//! [`run`](run::run). The `vts` binary is the command line over these.
#![deny(missing_docs)]

pub mod bounds;
pub mod calibrate;
pub mod cloud;
pub mod evaluate;
pub mod gate;
pub mod generate;
pub mod import;
pub mod interact;
pub mod live;
pub mod located;
pub mod metric;
pub mod output;
pub mod real;
pub mod realism;
pub mod report;
pub mod run;
pub mod scenario;
pub mod score;
pub mod settings;
pub mod sweep;
pub mod track;

use std::path::PathBuf;

/// The worker threads a command runs on: `requested`, or one a core for 0.
pub fn workers(requested: usize) -> usize {
    match requested {
        0 => std::thread::available_parallelism().map_or(1, |t| t.get()),
        t => t,
    }
}

/// What can go wrong in the harness.
#[derive(Debug, thiserror::Error)]
pub enum HarnessError {
    /// A scenario file does not parse or holds an impossible value.
    #[error("{path}:{line}:{column}: {message}")]
    Scenario {
        /// The scenario file (or `<built-in default>`).
        path: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A tracker settings file (`--config FILE`) cannot be read.
    #[error("tracker settings {path}: {message}")]
    Settings {
        /// The file.
        path: PathBuf,
        /// What went wrong and what was expected.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The simulator rejected the configuration.
    #[error(transparent)]
    Sim(#[from] vts_sim::SimError),
    /// The camera contract rejected a frame or a recording.
    #[error(transparent)]
    Camera(#[from] vts_camera::CameraError),
    /// The tracker rejected its settings or a frame.
    #[error(transparent)]
    Tracker(#[from] vts_tracker::TrackerError),
    /// A frame source (camera, recording, simulator) failed.
    #[error(transparent)]
    Source(#[from] vts_camera::SourceError),
    /// A command-line value is malformed or names something this build lacks.
    #[error("{what} {value:?}: {message}")]
    Usage {
        /// Which option.
        what: &'static str,
        /// The value given.
        value: String,
        /// What was expected.
        message: String,
    },
    /// Tracks and truth do not describe the same frames.
    #[error("{tracks} against {truth}: {message}")]
    Pairing {
        /// The tracks file.
        tracks: PathBuf,
        /// The truth file.
        truth: PathBuf,
        /// What does not pair.
        message: String,
    },
    /// A data set the command needs is absent.
    #[error("{path}: {message}")]
    MissingData {
        /// The folder that is absent.
        path: PathBuf,
        /// Why it is needed and how to provide it.
        message: String,
    },
    /// A ROS 2 bag holds something an import cannot take; nothing was written.
    #[error("{path}: {at}: {message}")]
    Bag {
        /// The bag.
        path: PathBuf,
        /// Where in it (`message 12 on /camera/depth/image_raw`, `--topic T`).
        at: String,
        /// The field, its value and what was expected.
        message: String,
    },
    /// A sweep file, a run it draws or a shard's part is not what a sweep needs.
    #[error("{path}: {at}: {message}")]
    Sweep {
        /// The sweep file or the part.
        path: PathBuf,
        /// Where (`runs`, `[[param]] 2 (key = …)`, `run 17 (…)`, `merge`).
        at: String,
        /// The value and what was expected.
        message: String,
    },
    /// A calibration found no surface that fits well enough; nothing was written.
    #[error("calibration refused: {message}")]
    Calibration {
        /// What was found and what was expected.
        message: String,
    },
    /// The command was stopped (Ctrl-C) before its output was whole; nothing was written.
    #[error("interrupted: the output was abandoned and nothing was written")]
    Interrupted,
    /// An output (TUIO socket, virtual pointer) could not be opened or written.
    #[error("{output}: {message}")]
    Output {
        /// Which output (`tuio 127.0.0.1:3333`, `uinput`, `stdout`).
        output: String,
        /// What went wrong, and what would fix it.
        message: String,
    },
}
