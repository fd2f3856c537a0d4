//! Tracker settings in layers, the same for every command:
//!
//! 1. **the base**: `--config default` (the tracker's defaults) or `--config paper` (Ahn et
//!    al.'s pipeline); `default` when a command is given no `--config`;
//! 2. **what the input says about its setup**: a scenario's touch planes and `[tracker]`, a
//!    recording's `scenario.toml` (as `vts generate` wrote it), a real case's planes and
//!    `[tracker]`, a simulated or replayed live source's scenario;
//! 3. **a settings file** (`--config FILE`: TOML, any subset of [`TrackerConfig`]'s keys, as
//!    `vts calibrate` writes it), laid over everything: what the user asks for wins.
//!
//! [`Settings`] holds layers 1 and 3 (the file read and checked once); each command lays the
//! input's layer between them with [`Settings::for_scenario`], [`Settings::for_recording`] or
//! [`Settings::over`]. Errors in a file name its line and column.

use std::path::{Path, PathBuf};

use vts_tracker::{Plane, TrackerConfig};

pub mod overlay;

pub use overlay::{apply_settings, with_planes};

use crate::scenario::Scenario;
use crate::HarnessError;

/// The base layer a `--config` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Base {
    /// The tracker's defaults.
    #[default]
    Default,
    /// The paper's pipeline ([`TrackerConfig::paper`]).
    Paper,
}

impl Base {
    /// Its settings.
    pub fn config(self) -> TrackerConfig {
        match self {
            Base::Default => TrackerConfig::default(),
            Base::Paper => TrackerConfig::paper(),
        }
    }
}

/// A settings file: where it is and what it says.
#[derive(Debug, Clone, PartialEq)]
struct SettingsFile {
    path: PathBuf,
    text: String,
}

/// Layers 1 and 3 of a command's tracker settings (see the module's doc).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Settings {
    base: Base,
    file: Option<SettingsFile>,
}

impl Settings {
    /// The settings a `--config` value names: `default`, `paper`, or a settings file laid
    /// over the defaults (read and checked now; the error names the file, the line, the key
    /// and what was expected).
    pub fn from_arg(arg: &str) -> Result<Self, HarnessError> {
        let base = match arg {
            "default" => return Ok(Self::default()),
            "paper" => {
                return Ok(Self {
                    base: Base::Paper,
                    file: None,
                })
            }
            _ => Base::Default,
        };
        let path = PathBuf::from(arg);
        let text = std::fs::read_to_string(&path).map_err(|source| HarnessError::Settings {
            path: path.clone(),
            message: format!("{source}; expected `default`, `paper` or a TOML settings file"),
        })?;
        // Checked alone now, so a bad file fails before any work.
        apply_settings(&base.config(), &text, &path.display().to_string())?;
        Ok(Self {
            base,
            file: Some(SettingsFile { path, text }),
        })
    }

    /// `from_arg` of an optional `--config` (`default` when absent).
    pub fn from_opt(arg: Option<&Path>) -> Result<Self, HarnessError> {
        match arg {
            None => Ok(Self::default()),
            Some(p) => Self::from_arg(&p.to_string_lossy()),
        }
    }

    /// The base layer.
    pub fn base(&self) -> TrackerConfig {
        self.base.config()
    }

    /// Whether these are the plain defaults (no `paper`, no file): what the baseline of
    /// `vts regress` is measured with.
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// The settings file, if one is laid over the input.
    pub fn file(&self) -> Option<&Path> {
        self.file.as_ref().map(|f| f.path.as_path())
    }

    /// What `--config` said, for messages.
    pub fn label(&self) -> String {
        match (&self.file, self.base) {
            (Some(f), _) => f.path.display().to_string(),
            (None, Base::Default) => "default".into(),
            (None, Base::Paper) => "paper".into(),
        }
    }

    /// `setup` (the base with the input's layer) with the settings file laid over it.
    pub fn over(&self, setup: &TrackerConfig) -> Result<TrackerConfig, HarnessError> {
        match &self.file {
            None => Ok(*setup),
            Some(f) => apply_settings(setup, &f.text, &f.path.display().to_string()),
        }
    }

    /// The base and the file, for an input that says nothing about its setup (a camera).
    pub fn plain(&self) -> Result<TrackerConfig, HarnessError> {
        self.over(&self.base())
    }

    /// For a scenario: the base, its planes and `[tracker]`, then the file.
    pub fn for_scenario(&self, sc: &Scenario) -> Result<TrackerConfig, HarnessError> {
        self.over(&sc.tracker_config(&self.base())?)
    }

    /// For a recording: the base, its `scenario.toml` when it has one (planes and
    /// `[tracker]`, as `vts run` tracked it), then the file; and where the touch planes
    /// came from.
    pub fn for_recording(
        &self,
        recording: &Path,
    ) -> Result<(TrackerConfig, PlanesFrom), HarnessError> {
        let mut cfg = self.base();
        let mut from = PlanesFrom::Defaults;
        let scenario_path = recording.join("scenario.toml");
        if scenario_path.is_file() {
            cfg = Scenario::load(&scenario_path)?.tracker_config(&cfg)?;
            from = PlanesFrom::Scenario(scenario_path);
        }
        let planes = |c: &TrackerConfig| (c.touch.hover, c.touch.touch);
        let before = planes(&cfg);
        cfg = self.over(&cfg)?;
        if let Some(path) = self.file().filter(|_| planes(&cfg) != before) {
            from = PlanesFrom::Settings(path.into());
        }
        Ok((cfg, from))
    }
}

/// Where a tracking run's touch planes came from.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanesFrom {
    /// The settings file (`--config`) set them.
    Settings(PathBuf),
    /// The recording's `scenario.toml`.
    Scenario(PathBuf),
    /// What a live run reads (its `--source` or `--config`, named here).
    Source(String),
    /// Neither: the tracker's defaults, which say nothing about this setup.
    Defaults,
}

/// One line saying which touch planes `cfg` uses and where they came from; for the
/// defaults, what to do about it.
pub fn describe_planes(cfg: &TrackerConfig, from: &PlanesFrom) -> String {
    let plane = |p: &Plane| {
        let at = format!("{:.3} m", p.offset_mm.abs() / 1000.0);
        if p.normal == [0.0, 0.0, 1.0] {
            at
        } else {
            let [x, y, z] = p.normal;
            format!("{at} along ({x:.3}, {y:.3}, {z:.3})")
        }
    };
    let facing = if cfg.touch.touch.faces_camera() {
        " facing the camera (a touch surface: the hand comes from the camera's side)"
    } else {
        ""
    };
    let planes = format!(
        "touch planes{facing}: hover at {}, touch at {}",
        plane(&cfg.touch.hover),
        plane(&cfg.touch.touch)
    );
    match from {
        PlanesFrom::Settings(p) | PlanesFrom::Scenario(p) => {
            format!("{planes} (from {})", p.display())
        }
        PlanesFrom::Source(s) => format!("{planes} (from {s})"),
        PlanesFrom::Defaults => format!(
            "{planes}: the tracker's defaults (no scenario.toml and no settings file sets \
             [touch] hover / touch); a hand touches only where it crosses them, so set the \
             planes for this setup in a settings file (--config)"
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scenario whose `[tracker]` sets `min_area_px`.
    fn scenario_with_tracker() -> Scenario {
        let text = crate::scenario::DEFAULT_SCENARIO
            .replace("[sensor]", "[tracker]\nmin_area_px = 77\n\n[sensor]");
        Scenario::parse(&text, "with [tracker]").expect("scenario")
    }

    #[test]
    fn the_layers_are_base_then_the_input_then_the_file() {
        let sc = scenario_with_tracker();
        // Base, then the scenario's planes and [tracker].
        let cfg = Settings::default().for_scenario(&sc).expect("default");
        assert_eq!(cfg.min_area_px, 77);
        assert_eq!(cfg.touch.touch.offset_mm, 950.0);
        let paper = Settings::from_arg("paper").expect("paper");
        let cfg = paper.for_scenario(&sc).expect("paper");
        assert_eq!(cfg.min_area_px, 77, "the scenario's [tracker] over paper");
        assert_eq!(cfg.segmentation, TrackerConfig::paper().segmentation);
        // A file is laid over everything: what the user asks for wins.
        let dir = tempfile::tempdir().expect("tmp");
        let file = dir.path().join("mine.toml");
        std::fs::write(&file, "min_area_px = 50\n").expect("write");
        let mine = Settings::from_arg(&file.to_string_lossy()).expect("file");
        let cfg = mine.for_scenario(&sc).expect("file");
        assert_eq!(cfg.min_area_px, 50);
        assert_eq!(
            cfg.touch.touch.offset_mm, 950.0,
            "the scenario's planes stay"
        );
        assert!(!mine.is_default() && !paper.is_default() && Settings::default().is_default());
        assert_eq!(mine.label(), file.display().to_string());
        assert_eq!(mine.plain().expect("plain").min_area_px, 50);
    }

    #[test]
    fn a_bad_file_is_refused_when_named_with_its_line_and_key() {
        let dir = tempfile::tempdir().expect("tmp");
        let file = dir.path().join("bad.toml");
        std::fs::write(&file, "# mine\n[touch]\nhysteresis_mm = -3\n").expect("write");
        let e = Settings::from_arg(&file.to_string_lossy())
            .expect_err("refused")
            .to_string();
        assert!(
            e.contains("bad.toml:3:") && e.contains("hysteresis_mm") && e.contains("expected"),
            "{e}"
        );
        let e = Settings::from_arg("no-such-settings.toml")
            .expect_err("absent")
            .to_string();
        assert!(
            e.contains("no-such-settings.toml") && e.contains("`default`, `paper`"),
            "{e}"
        );
    }
}
