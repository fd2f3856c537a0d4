//! `--source SOURCE`: which frames `vts live` and `vts record` read.
//!
//! | SOURCE | frames from |
//! |---|---|
//! | `orbbec` or `orbbec:SERIAL` | an Orbbec camera through the SDK v2 (feature `driver`) |
//! | `v4l2:/dev/videoN` | a V4L2 device delivering Z16 or Y16 (feature `driver`) |
//! | `replay:DIR` | a recording (`vts generate` or `vts record` output) |
//! | `sim` or `sim:SCENARIO` | the simulator on a scenario file (the built-in default with `sim`) |
//!
//! Replay and the simulator run at their frames' timestamps ([`Timing::Real`]) unless
//! asked to run as fast as possible ([`Timing::Fast`]); cameras are real time by nature.
//! With each source comes the tracker configuration it implies: a scenario's or a
//! recording's touch planes, the defaults for a camera.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use vts_camera::recording::Recording;
use vts_camera::{DepthSource, Intrinsics, Paced};
use vts_driver::ModeRequest;
use vts_tracker::TrackerConfig;

use crate::scenario::{Scenario, DEFAULT_NAME, DEFAULT_SCENARIO};
use crate::HarnessError;

/// A parsed `--source` value.
#[derive(Debug, Clone, PartialEq)]
pub enum SourceSpec {
    /// An Orbbec camera, the first found or the one with this serial number.
    Orbbec {
        /// Serial number.
        serial: Option<String>,
    },
    /// A V4L2 device node.
    V4l2 {
        /// E.g. `/dev/video2`.
        path: String,
    },
    /// A recording folder.
    Replay {
        /// The folder.
        dir: PathBuf,
    },
    /// The simulator.
    Sim {
        /// A scenario file; the built-in default when `None`.
        scenario: Option<PathBuf>,
    },
}

const FORMS: &str =
    "expected orbbec, orbbec:SERIAL, v4l2:/dev/videoN, replay:DIR, sim or sim:SCENARIO";

impl FromStr for SourceSpec {
    type Err = HarnessError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = |message: String| HarnessError::Usage {
            what: "--source",
            value: s.into(),
            message,
        };
        let (kind, rest) = match s.split_once(':') {
            Some((k, r)) => (k, Some(r)),
            None => (s, None),
        };
        let need = |what: &str| match rest {
            Some(r) if !r.is_empty() => Ok(r.to_string()),
            _ => Err(bad(format!("{kind} needs {what} after the colon; {FORMS}"))),
        };
        match kind {
            "orbbec" => Ok(SourceSpec::Orbbec {
                serial: rest.filter(|r| !r.is_empty()).map(str::to_string),
            }),
            "v4l2" => Ok(SourceSpec::V4l2 {
                path: need("a device node")?,
            }),
            "replay" => Ok(SourceSpec::Replay {
                dir: need("a recording folder")?.into(),
            }),
            "sim" => Ok(SourceSpec::Sim {
                scenario: rest.filter(|r| !r.is_empty()).map(PathBuf::from),
            }),
            _ => Err(bad(FORMS.into())),
        }
    }
}

impl std::fmt::Display for SourceSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SourceSpec::Orbbec { serial: None } => write!(f, "orbbec"),
            SourceSpec::Orbbec { serial: Some(s) } => write!(f, "orbbec:{s}"),
            SourceSpec::V4l2 { path } => write!(f, "v4l2:{path}"),
            SourceSpec::Replay { dir } => write!(f, "replay:{}", dir.display()),
            SourceSpec::Sim { scenario: None } => write!(f, "sim"),
            SourceSpec::Sim { scenario: Some(p) } => write!(f, "sim:{}", p.display()),
        }
    }
}

impl SourceSpec {
    /// True for the hardware sources, which can vanish and come back.
    pub fn is_camera(&self) -> bool {
        matches!(self, SourceSpec::Orbbec { .. } | SourceSpec::V4l2 { .. })
    }
}

/// Whether replay and the simulator keep their frames' time (`--timing real | fast`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Timing {
    /// Each frame at its timestamp, as a camera would deliver it.
    #[default]
    #[value(alias = "recorded")]
    Real,
    /// As fast as frames can be made or read.
    Fast,
}

impl FromStr for Timing {
    type Err = HarnessError;

    /// The names `--timing` takes (one list: the `clap::ValueEnum` derive).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        value_enum(s, "--timing")
    }
}

/// Parses `s` as one of `T`'s command-line names; the error lists them.
pub(crate) fn value_enum<T: clap::ValueEnum>(
    s: &str,
    what: &'static str,
) -> Result<T, HarnessError> {
    T::from_str(s, false).map_err(|_| HarnessError::Usage {
        what,
        value: s.into(),
        message: format!(
            "expected one of {}",
            T::value_variants()
                .iter()
                .filter_map(|v| v.to_possible_value().map(|p| p.get_name().to_string()))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    })
}

/// Settings for opening a source.
#[derive(Debug, Clone)]
pub struct SourceOptions {
    /// Real time or as fast as possible (replay and simulator only).
    pub timing: Timing,
    /// Camera mode.
    pub mode: ModeRequest,
    /// V4L2: metres per count.
    pub v4l2_unit_m: f64,
    /// V4L2: exact intrinsics (JSON file of [`Intrinsics`]); a pinhole of `v4l2_hfov_deg`
    /// otherwise.
    pub v4l2_intrinsics: Option<PathBuf>,
    /// V4L2: horizontal field of view for nominal intrinsics, degrees.
    pub v4l2_hfov_deg: f32,
    /// How long a camera may take to deliver a frame.
    pub timeout: std::time::Duration,
    /// Simulator worker threads (0: all cores).
    pub threads: usize,
}

impl Default for SourceOptions {
    fn default() -> Self {
        Self {
            timing: Timing::Real,
            mode: ModeRequest::default(),
            v4l2_unit_m: 0.001,
            v4l2_intrinsics: None,
            v4l2_hfov_deg: 87.0,
            timeout: vts_driver::DEFAULT_FRAME_TIMEOUT,
            threads: 0,
        }
    }
}

/// A source, ready to read.
pub type BoxedSource = Box<dyn DepthSource + Send>;

/// An opened source and the tracker settings it implies.
pub struct OpenedSource {
    /// The frames.
    pub source: BoxedSource,
    /// `base` with the scenario's or recording's touch planes and tracker settings.
    pub config: TrackerConfig,
    /// The scenario and its text: the simulator's, or a recording's `scenario.toml`.
    pub scenario: Option<(Scenario, String)>,
}

impl std::fmt::Debug for OpenedSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OpenedSource")
            .field("info", self.source.info())
            .field("config", &self.config)
            .finish_non_exhaustive()
    }
}

fn paced<S: DepthSource + Send + 'static>(s: S, timing: Timing) -> BoxedSource {
    match timing {
        Timing::Real => Box::new(Paced::new(s)),
        Timing::Fast => Box::new(s),
    }
}

/// Loads `path`, or the built-in default scenario.
pub fn load_scenario(path: Option<&Path>) -> Result<(Scenario, String), HarnessError> {
    match path {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|source| HarnessError::Io {
                path: p.into(),
                source,
            })?;
            Ok((Scenario::parse(&text, &p.display().to_string())?, text))
        }
        None => Ok((
            Scenario::parse(DEFAULT_SCENARIO, DEFAULT_NAME)?,
            DEFAULT_SCENARIO.to_string(),
        )),
    }
}

/// Opens `spec`, with `settings` laid round what the source implies (a simulated or
/// replayed scenario's planes and `[tracker]`).
pub fn open(
    spec: &SourceSpec,
    options: &SourceOptions,
    settings: &crate::settings::Settings,
) -> Result<OpenedSource, HarnessError> {
    match spec {
        SourceSpec::Sim { scenario } => {
            let (sc, text) = load_scenario(scenario.as_deref())?;
            let sim = vts_sim::Simulator::new(sc.sim_config(options.threads)?)?;
            let config = settings.for_scenario(&sc)?;
            Ok(OpenedSource {
                source: paced(sim.into_source(), options.timing),
                config,
                scenario: Some((sc, text)),
            })
        }
        SourceSpec::Replay { dir } => {
            let rec = Recording::open(dir)?;
            let (config, _) = settings.for_recording(dir)?;
            let scenario_path = dir.join("scenario.toml");
            let scenario = match scenario_path.is_file() {
                true => Some(load_scenario(Some(&scenario_path))?),
                false => None,
            };
            Ok(OpenedSource {
                source: paced(rec.source(), options.timing),
                config,
                scenario,
            })
        }
        SourceSpec::Orbbec { serial } => Ok(OpenedSource {
            source: open_orbbec(serial.clone(), options)?,
            config: settings.plain()?,
            scenario: None,
        }),
        SourceSpec::V4l2 { path } => Ok(OpenedSource {
            source: open_v4l2(path, options)?,
            config: settings.plain()?,
            scenario: None,
        }),
    }
}

/// Reopens a camera after it went away (same settings), for `--reconnect`.
pub fn reopen_camera(
    spec: &SourceSpec,
    options: &SourceOptions,
) -> Result<BoxedSource, HarnessError> {
    match spec {
        SourceSpec::Orbbec { serial } => open_orbbec(serial.clone(), options),
        SourceSpec::V4l2 { path } => open_v4l2(path, options),
        other => Err(HarnessError::Usage {
            what: "--source",
            value: other.to_string(),
            message: "only cameras reconnect".into(),
        }),
    }
}

#[cfg(not(feature = "driver"))]
fn without_driver(spec: &str) -> HarnessError {
    HarnessError::Usage {
        what: "--source",
        value: spec.into(),
        message: "this vts was built without camera support; rebuild with \
                  `cargo build --release --features driver` (needs cmake and libclang-dev)"
            .into(),
    }
}

#[cfg(feature = "driver")]
fn open_orbbec(
    serial: Option<String>,
    options: &SourceOptions,
) -> Result<BoxedSource, HarnessError> {
    let o = vts_driver::orbbec::OrbbecOptions {
        serial,
        mode: options.mode,
        timeout: options.timeout,
    };
    Ok(Box::new(vts_driver::orbbec::OrbbecSource::open(&o)?))
}

#[cfg(not(feature = "driver"))]
fn open_orbbec(serial: Option<String>, _: &SourceOptions) -> Result<BoxedSource, HarnessError> {
    Err(without_driver(&SourceSpec::Orbbec { serial }.to_string()))
}

fn read_intrinsics(path: &Path) -> Result<Intrinsics, HarnessError> {
    let text = std::fs::read_to_string(path).map_err(|source| HarnessError::Io {
        path: path.into(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| HarnessError::Scenario {
        path: path.display().to_string(),
        line: e.line(),
        column: e.column(),
        message: format!("{e}; expected {{\"fx\", \"fy\", \"cx\", \"cy\"}} in pixels"),
    })
}

#[cfg(feature = "driver")]
fn open_v4l2(path: &str, options: &SourceOptions) -> Result<BoxedSource, HarnessError> {
    let mut o = vts_driver::v4l2::V4l2Options::new(path);
    o.mode = options.mode;
    o.unit_m = options.v4l2_unit_m;
    o.hfov_deg = options.v4l2_hfov_deg;
    o.timeout = options.timeout;
    o.intrinsics = options
        .v4l2_intrinsics
        .as_deref()
        .map(read_intrinsics)
        .transpose()?;
    Ok(Box::new(vts_driver::v4l2::V4l2Source::open(&o)?))
}

#[cfg(not(feature = "driver"))]
fn open_v4l2(path: &str, options: &SourceOptions) -> Result<BoxedSource, HarnessError> {
    // Check what can be checked without the driver, so a bad file is reported first.
    if let Some(p) = &options.v4l2_intrinsics {
        read_intrinsics(p)?;
    }
    Err(without_driver(&format!("v4l2:{path}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_form_parses_and_prints_back() {
        for s in [
            "orbbec",
            "orbbec:CL8F1234",
            "v4l2:/dev/video2",
            "replay:vts-out",
            "sim",
            "sim:scenarios/tap.toml",
        ] {
            let spec: SourceSpec = s.parse().expect(s);
            assert_eq!(spec.to_string(), s);
        }
        assert!("orbbec".parse::<SourceSpec>().expect("orbbec").is_camera());
        assert!(!"sim".parse::<SourceSpec>().expect("sim").is_camera());
    }

    #[test]
    fn malformed_sources_name_the_value_and_the_forms() {
        for s in ["kinect", "v4l2", "v4l2:", "replay:", ""] {
            let e = s.parse::<SourceSpec>().expect_err(s).to_string();
            assert!(
                e.contains(&format!("{s:?}")) && e.contains("expected"),
                "{e}"
            );
        }
        let e = "fastest".parse::<Timing>().expect_err("timing").to_string();
        assert!(e.contains("\"fastest\"") && e.contains("real, fast"), "{e}");
        assert_eq!(
            "recorded".parse::<Timing>().expect("an alias"),
            Timing::Real
        );
    }

    #[test]
    fn a_missing_recording_names_its_path() {
        let spec: SourceSpec = "replay:/nonexistent/vts-rec".parse().expect("spec");
        let e = open(&spec, &SourceOptions::default(), &Default::default())
            .expect_err("missing")
            .to_string();
        assert!(e.contains("/nonexistent/vts-rec"), "{e}");
    }

    #[cfg(not(feature = "driver"))]
    #[test]
    fn cameras_without_the_driver_say_how_to_get_it() {
        for s in ["orbbec", "v4l2:/dev/video0"] {
            let spec: SourceSpec = s.parse().expect(s);
            let e = open(&spec, &SourceOptions::default(), &Default::default())
                .expect_err(s)
                .to_string();
            assert!(e.contains("--features driver"), "{e}");
        }
    }
}
