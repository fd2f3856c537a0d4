//! The `vts` command line.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Parser, Subcommand};
use rayon::prelude::*;
use vts::evaluate::{self, ScenarioResult};
use vts::scenario::{Scenario, DEFAULT_NAME, DEFAULT_SCENARIO, INTERACT_NAME, INTERACT_SCENARIO};
use vts_tracker::TrackerConfig;

mod cmd;

#[derive(Parser)]
#[command(
    name = "vts",
    version,
    about = "Virtual TOF camera + spatial-touch tracker + harness"
)]
struct Cli {
    /// What to do; `run` on the built-in default scenario when omitted.
    #[command(subcommand)]
    command: Option<Command>,
}

/// What `vts import` reads.
#[derive(Subcommand)]
enum ImportFrom {
    /// A folder of 16-bit depth PNGs (ordered by the number in their names), with the
    /// camera's intrinsics and depth unit.
    Png {
        /// The folder of depth PNGs.
        dir: PathBuf,
        /// The recording to write.
        #[arg(long)]
        out: PathBuf,
        /// Replace `--out` even when vts did not write what is there.
        #[arg(long)]
        force: bool,
        /// Millimetres one count of the PNGs stands for (1 for mm, 0.125 for an SR305).
        #[arg(long)]
        unit_mm: f64,
        #[command(flatten)]
        intrinsics: IntrinsicsArgs,
        /// Frame rate, frames per second (frame i is stamped i / fps).
        #[arg(long, default_value_t = 30.0)]
        fps: f32,
        /// What a sample measures: `z` (most depth images) or `radial` (distance along the ray).
        #[arg(long, value_enum, default_value = "z")]
        kind: KindArg,
        /// A folder of amplitude (IR) PNGs named as the depth PNGs.
        #[arg(long)]
        amplitude: Option<PathBuf>,
        /// A name for the camera, recorded in the sidecar.
        #[arg(long, default_value = "imported")]
        profile: String,
    },
    /// A ROS 2 bag in MCAP: the depth topic's sensor_msgs/msg/Image (16UC1 mm or 32FC1 m)
    /// with the intrinsics of its sensor_msgs/msg/CameraInfo; without --topic, lists the
    /// bag's topics.
    Mcap {
        /// The bag (`.mcap`).
        bag: PathBuf,
        /// The depth image topic.
        #[arg(long, requires = "out")]
        topic: Option<String>,
        /// The CameraInfo topic (default: the depth topic's sibling `camera_info`, else the
        /// bag's only CameraInfo topic).
        #[arg(long)]
        info_topic: Option<String>,
        /// An IR / amplitude image topic (mono16, 16UC1, mono8), stamped as the depth.
        #[arg(long)]
        amplitude_topic: Option<String>,
        /// The recording to write.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Replace `--out` even when vts did not write what is there.
        #[arg(long)]
        force: bool,
        /// Intrinsics instead of the bag's CameraInfo.
        #[command(flatten)]
        intrinsics: IntrinsicsArgs,
        /// A name for the camera, recorded in the sidecar.
        #[arg(long, default_value = "ros2")]
        profile: String,
    },
}

/// The camera's intrinsics on the command line.
#[derive(clap::Args)]
struct IntrinsicsArgs {
    /// A JSON file with fx, fy, cx, cy (pixels) and optionally distortion {k1, k2, p1,
    /// p2, k3}, alone or under an "intrinsics" key; or give --fx --fy --cx --cy.
    #[arg(long, conflicts_with_all = ["fx", "fy", "cx", "cy"])]
    intrinsics: Option<PathBuf>,
    /// Focal length along x, pixels.
    #[arg(long, requires_all = ["fy", "cx", "cy"])]
    fx: Option<f32>,
    /// Focal length along y, pixels.
    #[arg(long, requires_all = ["fx", "cx", "cy"])]
    fy: Option<f32>,
    /// Principal point x, pixels.
    #[arg(long, requires_all = ["fx", "fy", "cy"])]
    cx: Option<f32>,
    /// Principal point y, pixels.
    #[arg(long, requires_all = ["fx", "fy", "cx"])]
    cy: Option<f32>,
}

impl IntrinsicsArgs {
    /// What was given, if anything.
    fn given(self) -> Option<vts::import::IntrinsicsFrom> {
        match (self.intrinsics, self.fx, self.fy, self.cx, self.cy) {
            (Some(file), ..) => Some(vts::import::IntrinsicsFrom::File(file)),
            (None, Some(fx), Some(fy), Some(cx), Some(cy)) => {
                Some(vts::import::IntrinsicsFrom::Given(vts_camera::Intrinsics {
                    fx,
                    fy,
                    cx,
                    cy,
                    distortion: Default::default(),
                }))
            }
            _ => None,
        }
    }
}

/// `vts live --output`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum OutputKind {
    /// One JSON line per frame on stdout.
    Jsonl,
    /// TUIO 1.1 cursors over UDP.
    Tuio,
    /// A Linux virtual pointer (feature `uinput`).
    Uinput,
}

impl OutputKind {
    fn name(self) -> &'static str {
        match self {
            OutputKind::Jsonl => "jsonl",
            OutputKind::Tuio => "tuio",
            OutputKind::Uinput => "uinput",
        }
    }
}

/// `--kind`.
#[derive(Clone, Copy, clap::ValueEnum)]
enum KindArg {
    /// The z coordinate.
    Z,
    /// The distance along the pixel's ray.
    Radial,
}

#[derive(Subcommand)]
enum Command {
    /// The main job: simulate a scenario, track it, score the tracker against the truth,
    /// and write everything into one folder.
    Run {
        /// Scenario file (TOML); the built-in default scenario when omitted.
        scenario: Option<PathBuf>,
        /// Output folder: appears only once complete; an existing one is replaced then, and only
        /// when vts wrote it (see --force).
        #[arg(long, default_value = "vts-run")]
        out: PathBuf,
        /// Replace `--out` even when vts did not write what is there.
        #[arg(long)]
        force: bool,
        /// Tracker settings laid over the scenario's: `default`, `paper` or a TOML file.
        #[arg(long, default_value = "default")]
        config: String,
        /// Worker threads for ray casting (0: all cores). Output is the same for any count.
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Simulate a scenario and write a recording with its ground truth.
    Generate {
        /// Scenario file (TOML); the built-in default scenario when omitted.
        scenario: Option<PathBuf>,
        /// Output folder: appears only once complete; an existing one is replaced then, and only
        /// when vts wrote it (see --force).
        #[arg(long, default_value = "vts-out")]
        out: PathBuf,
        /// Replace `--out` even when vts did not write what is there.
        #[arg(long)]
        force: bool,
        /// Worker threads for ray casting (0: all cores). Output is the same for any count.
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Make a recording from depth frames vts did not write (see docs/recording-format.md).
    Import {
        #[command(subcommand)]
        from: ImportFrom,
    },
    /// Run the tracker over a recording and write one JSON line per frame.
    Track {
        /// The recording folder (as `vts generate` writes it).
        recording: PathBuf,
        /// Output file (JSON Lines: hands and events per frame).
        #[arg(long, default_value = "tracks.jsonl")]
        out: PathBuf,
        /// Replace `--out` even when vts did not write what is there.
        #[arg(long)]
        force: bool,
        /// Tracker settings: `default` or `paper` (the base under the recording's planes and
        /// `[tracker]`), or a TOML file with any subset of the keys, laid over them.
        #[arg(long)]
        config: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// The paper's 3D mode: the tracked hands turn a phone on a hinge and push a box in a
    /// rapier3d world; scored against the same world driven by the true hands.
    Interact {
        /// The scenario (with an `[interaction]` section); the built-in sweep-and-push when
        /// omitted.
        scenario: Option<PathBuf>,
        /// The output folder.
        #[arg(long, default_value = "vts-interact")]
        out: PathBuf,
        /// Replace `--out` even when vts did not write what is there.
        #[arg(long)]
        force: bool,
        /// Tracker settings laid under the scenario's: `default`, `paper` or a TOML file.
        #[arg(long, default_value = "default")]
        config: String,
        /// No progress bars.
        #[arg(long)]
        quiet: bool,
    },
    /// Back-project one frame of a recording into a PLY point cloud (camera frame, metres).
    Cloud {
        /// The recording folder.
        recording: PathBuf,
        /// The frame's index in the recording (0 is the first).
        #[arg(long, default_value_t = 0)]
        frame: usize,
        /// The PLY file to write.
        #[arg(long, default_value = "cloud.ply")]
        out: PathBuf,
        /// Replace `--out` even when vts did not write what is there.
        #[arg(long)]
        force: bool,
        /// ASCII PLY instead of binary little-endian.
        #[arg(long)]
        ascii: bool,
        /// Only the pixels the tracker segments as hands.
        #[arg(long)]
        hands: bool,
        /// Tracker settings for `--hands` (TOML), as for `vts track`.
        #[arg(long)]
        config: Option<PathBuf>,
    },
    /// Score tracks against a recording's ground truth.
    Score {
        /// The recording folder (with `truth.jsonl` and `scenario.toml`).
        recording: PathBuf,
        /// The tracks (`vts track`'s output).
        #[arg(long, default_value = "tracks.jsonl")]
        tracks: PathBuf,
        /// Tracker settings the tracks were made with (for the planes and the screen).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Where to write the metrics (JSON); printed only when omitted.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Replace `--out` even when vts did not write what is there.
        #[arg(long)]
        force: bool,
    },
    /// Run the whole scenario library on several noise seeds and fail when a scenario misses
    /// a goal of its `[expect]` (by the mean over the seeds) or regresses from the baseline.
    Regress(cmd::regress::RegressArgs),
    /// Run a scenario over distributions of its parameters (users, setups, noise): N runs
    /// in parallel, or one shard of them; `vts sweep merge` joins the shards.
    #[command(args_conflicts_with_subcommands = true)]
    Sweep {
        #[command(subcommand)]
        merge: Option<cmd::sweep::SweepCommand>,
        #[command(flatten)]
        args: cmd::sweep::SweepArgs,
    },
    /// Run the tracker live on a camera, a recording or the simulator in real time, and
    /// send its hands and events out as JSON lines, TUIO cursors or a virtual pointer.
    Live {
        #[command(flatten)]
        source: SourceArgs,
        /// Where results go: `jsonl` (stdout), `tuio` (UDP, see --tuio), `uinput` (a
        /// virtual pointer; feature `uinput`). Repeat for several.
        #[arg(long = "output", value_enum, default_value = "jsonl")]
        outputs: Vec<OutputKind>,
        /// TUIO destination, HOST:PORT.
        #[arg(long, default_value = vts::live::tuio::DEFAULT_ADDR)]
        tuio: String,
        /// What hovering fingers become in TUIO: `off`, `25d` (/tuio/25Dcur with the
        /// distance to the touch plane) or `2d` (cursors, as if touching).
        #[arg(long, value_enum, default_value = "off")]
        tuio_hover: vts::live::tuio::HoverMode,
        /// Tracker settings laid under the source's: `default`, `paper` or a TOML file.
        #[arg(long, default_value = "default")]
        config: String,
        /// Stop after this many frames.
        #[arg(long)]
        frames: Option<u64>,
        /// Wait for a missing or unplugged camera and reopen it, instead of exiting.
        #[arg(long)]
        reconnect: bool,
    },
    /// Record a source into a TUM-style recording that `vts track` and
    /// `--source replay:DIR` read back.
    Record {
        #[command(flatten)]
        source: SourceArgs,
        /// The recording folder (appears only once complete).
        #[arg(long, default_value = "vts-record")]
        out: PathBuf,
        /// Replace `--out` even when vts did not write what is there.
        #[arg(long)]
        force: bool,
        /// Stop after this many frames (Ctrl-C stops too, keeping what was recorded).
        #[arg(long)]
        frames: Option<u64>,
        /// No progress line.
        #[arg(long)]
        quiet: bool,
    },
    /// Touch planes for a real setup from a capture of the empty surface (a wall, a display,
    /// a table top): a robust plane fit, the planes in front of it, as a settings file.
    Calibrate {
        #[command(flatten)]
        source: SourceArgs,
        /// Frames to capture (their per-pixel median is the surface).
        #[arg(long, default_value_t = vts::calibrate::CalibrateOptions::default().frames)]
        frames: usize,
        /// The settings file to write (for `--config` of `vts track` and `vts live`).
        #[arg(long, default_value = "planes.toml")]
        out: PathBuf,
        /// Replace `--out` even when vts did not write what is there.
        #[arg(long)]
        force: bool,
        /// The touch plane's distance in front of the surface, mm (a finger resting on it
        /// measures about 15 mm in front).
        #[arg(long, default_value_t = vts::calibrate::CalibrateOptions::default().touch_mm)]
        touch_mm: f32,
        /// The hover plane's distance in front of the surface, mm.
        #[arg(long, default_value_t = vts::calibrate::CalibrateOptions::default().hover_mm)]
        hover_mm: f32,
        /// Largest distance of a point from the surface to count as on it, mm.
        #[arg(long, default_value_t = vts::calibrate::CalibrateOptions::default().inlier_mm)]
        inlier_mm: f32,
        /// The part of the image the surface fills: `X,Y,WIDTH,HEIGHT` pixels (all of it
        /// when omitted).
        #[arg(long, value_parser = parse_roi)]
        roi: Option<[u32; 4]>,
    },
    /// Run the library under two tracker configurations and print them side by side.
    Compare {
        /// The library's folder.
        #[arg(long, default_value = "scenarios")]
        dir: PathBuf,
        /// The first configuration: `default`, `paper` or a TOML file.
        #[arg(long, default_value = "paper")]
        a: String,
        /// The second configuration.
        #[arg(long, default_value = "default")]
        b: String,
    },
}

/// Where frames come from, for `vts live` and `vts record`.
#[derive(clap::Args)]
struct SourceArgs {
    /// `orbbec`, `orbbec:SERIAL`, `v4l2:/dev/videoN` (cameras: feature `driver`),
    /// `replay:DIR`, `sim` (the built-in default scenario) or `sim:SCENARIO`.
    #[arg(long, default_value = "sim")]
    source: String,
    /// Replay and simulator: `real` (each frame at its timestamp) or `fast`.
    #[arg(long, value_enum, default_value = "real")]
    timing: vts::live::source::Timing,
    /// Camera mode: width, pixels (the device's default when omitted).
    #[arg(long)]
    width: Option<u32>,
    /// Camera mode: height, pixels.
    #[arg(long)]
    height: Option<u32>,
    /// Camera mode: frames per second.
    #[arg(long)]
    fps: Option<u32>,
    /// V4L2: millimetres per count.
    #[arg(long, default_value_t = 1.0)]
    unit_mm: f64,
    /// V4L2: exact intrinsics, a JSON file {"fx", "fy", "cx", "cy"} (pixels).
    #[arg(long)]
    intrinsics: Option<PathBuf>,
    /// V4L2: horizontal field of view for nominal intrinsics, degrees.
    #[arg(long, default_value_t = 87.0)]
    hfov_deg: f32,
    /// Cameras: how long to wait for a frame, ms.
    #[arg(long, default_value_t = 2000)]
    timeout_ms: u64,
}

impl SourceArgs {
    fn parse(
        &self,
    ) -> anyhow::Result<(
        vts::live::source::SourceSpec,
        vts::live::source::SourceOptions,
    )> {
        let spec = self.source.parse()?;
        for (flag, v, hi) in [
            ("--width", self.width, 16384),
            ("--height", self.height, 16384),
            ("--fps", self.fps, 1000),
        ] {
            if let Some(v) = v.filter(|v| !(1..=hi).contains(v)) {
                anyhow::bail!("{flag} {v}: expected 1 to {hi}");
            }
        }
        if !(self.unit_mm.is_finite() && self.unit_mm > 0.0) {
            anyhow::bail!(
                "--unit-mm {}: expected a positive number of mm per count",
                self.unit_mm
            );
        }
        if !(self.hfov_deg.is_finite() && self.hfov_deg > 1.0 && self.hfov_deg < 179.0) {
            anyhow::bail!("--hfov-deg {}: expected 1 to 179 degrees", self.hfov_deg);
        }
        let options = vts::live::source::SourceOptions {
            timing: self.timing,
            mode: vts_driver::ModeRequest {
                width: self.width,
                height: self.height,
                fps: self.fps,
            },
            v4l2_unit_m: self.unit_mm / 1000.0,
            v4l2_intrinsics: self.intrinsics.clone(),
            v4l2_hfov_deg: self.hfov_deg,
            timeout: std::time::Duration::from_millis(self.timeout_ms.max(1)),
            threads: 0,
        };
        Ok((spec, options))
    }
}

/// Set by Ctrl-C: live runs and recordings end at the next frame, keeping what they have.
static STOP: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn stop_on_ctrl_c() -> anyhow::Result<()> {
    ctrlc::set_handler(|| STOP.store(true, std::sync::atomic::Ordering::Relaxed))
        .context("installing the Ctrl-C handler")
}

fn live(
    source: &SourceArgs,
    outputs: &[OutputKind],
    tuio: &str,
    hover: vts::live::tuio::HoverMode,
    config: &str,
    frames: Option<u64>,
    reconnect: bool,
) -> anyhow::Result<()> {
    use vts::live::{self, Output};
    let (spec, options) = source.parse()?;
    let base = named_config(config)?;
    stop_on_ctrl_c()?;
    let mut log = |m: &str| eprintln!("{m}");
    let opened = live::open_or_wait(&spec, &options, &base, reconnect, &mut log)
        .with_context(|| format!("opening --source {spec}"))?;
    let cfg = opened.as_ref().map_or(base, |o| o.config);
    let defaults = TrackerConfig::default().touch;
    let from = if (cfg.touch.hover, cfg.touch.touch) == (defaults.hover, defaults.touch) {
        vts::track::PlanesFrom::Defaults
    } else {
        vts::track::PlanesFrom::Source(format!("--source {spec}, --config {config}"))
    };
    let planes = vts::track::describe_planes(&cfg, &from);
    match from {
        vts::track::PlanesFrom::Defaults => log(&format!("warning: {planes}")),
        _ => log(&planes),
    }
    let gap = cfg.touch.hover.offset_mm - cfg.touch.touch.offset_mm;
    let mut outs = Vec::new();
    for o in outputs {
        outs.push(match o {
            OutputKind::Jsonl => Output::JsonLines(Box::new(std::io::stdout())),
            OutputKind::Tuio => Output::Tuio(live::tuio::TuioSender::new(tuio, hover, gap.abs())?),
            #[cfg(feature = "uinput")]
            OutputKind::Uinput => Output::Pointer(live::uinput::VirtualPointer::open()?),
            #[cfg(not(feature = "uinput"))]
            OutputKind::Uinput => anyhow::bail!(
                "--output uinput: this vts was built without the virtual pointer; rebuild with \
                 `cargo build --release --features uinput`"
            ),
        });
    }
    if let Some(o) = &opened {
        let i = o.source.info();
        eprintln!(
            "{spec}: {} {}x{} at {} fps; outputs: {}{}",
            i.name,
            i.width,
            i.height,
            i.fps,
            outputs
                .iter()
                .map(|o| o.name())
                .collect::<Vec<_>>()
                .join(", "),
            if outputs.contains(&OutputKind::Tuio) {
                format!(" (TUIO to {tuio})")
            } else {
                String::new()
            }
        );
    }
    let live_options = live::LiveOptions {
        max_frames: frames,
        reconnect,
        ..Default::default()
    };
    let s = live::run(
        &spec,
        &options,
        opened.map(|o| o.source),
        cfg,
        &mut outs,
        &STOP,
        &live_options,
        &mut log,
    )
    .with_context(|| format!("live on --source {spec}"))?;
    eprintln!(
        "{}: {} frames over {:.1} s of stream in {:.1} s; {} touch downs, {} clicks, {} events; \
         tracker median {:.2} ms a frame; {} frames lost by the camera{}",
        s.ended,
        s.frames,
        s.span_s,
        s.wall_s,
        s.touch_downs,
        s.clicks,
        s.events,
        s.track_ms_median,
        s.frames_lost_by_source,
        if s.reconnects > 0 {
            format!("; {} reconnects", s.reconnects)
        } else {
            String::new()
        }
    );
    Ok(())
}

fn record(
    source: &SourceArgs,
    out: &Path,
    force: bool,
    frames: Option<u64>,
    quiet: bool,
) -> anyhow::Result<()> {
    let (spec, options) = source.parse()?;
    let replace = vts::output::Replace::forced(force);
    // Before a camera is opened: a refused --out should not wait for one.
    vts_camera::output::check_dir_target(out, replace)?;
    stop_on_ctrl_c()?;
    let opened = vts::live::source::open(&spec, &options, &TrackerConfig::default())
        .with_context(|| format!("opening --source {spec}"))?;
    let mut src = opened.source;
    let i = src.info().clone();
    if !quiet {
        eprintln!(
            "recording {spec}: {} {}x{} at {} fps into {} (Ctrl-C to stop)",
            i.name,
            i.width,
            i.height,
            i.fps,
            out.display()
        );
    }
    let text = opened.scenario.as_ref().map(|(_, t)| t.as_str());
    let mut last = std::time::Instant::now();
    let s = vts::live::record::record(
        src.as_mut(),
        out,
        text,
        &STOP,
        replace,
        frames,
        &mut |n, dropped| {
            if !quiet && last.elapsed().as_secs_f64() >= 1.0 {
                last = std::time::Instant::now();
                eprintln!("  {n} frames, {dropped} dropped");
            }
        },
    )
    .with_context(|| format!("recording --source {spec} into {}", out.display()))?;
    let out = s.out.as_deref().unwrap_or(out);
    println!(
        "recorded {} frames ({:.2} s of stream) into {}; {} dropped because the disk fell behind, \
         {} lost by the camera",
        s.frames_written,
        s.span_s,
        out.display(),
        s.frames_dropped,
        s.frames_lost_by_source
    );
    if let Some(e) = s.error {
        anyhow::bail!(
            "the source failed after {} frames (kept in {}): {e}",
            s.frames_read,
            out.display()
        );
    }
    Ok(())
}

pub(crate) fn progress_bar(quiet: bool, what: &str) -> anyhow::Result<indicatif::ProgressBar> {
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(0)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} ({per_sec}, eta {eta})",
        )
        .context("progress bar template")?
        .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    Ok(bar)
}

fn load_scenario(path: Option<&Path>) -> anyhow::Result<(Scenario, String, String)> {
    load_scenario_or(path, (DEFAULT_SCENARIO, DEFAULT_NAME))
}

fn load_scenario_or(
    path: Option<&Path>,
    (default_text, default_name): (&str, &str),
) -> anyhow::Result<(Scenario, String, String)> {
    let (text, origin) = match path {
        Some(path) => (
            std::fs::read_to_string(path)
                .with_context(|| format!("reading scenario {}", path.display()))?,
            path.display().to_string(),
        ),
        None => (default_text.to_string(), default_name.to_string()),
    };
    let sc = Scenario::parse(&text, &origin)?;
    Ok((sc, text, origin))
}

/// `default`, `paper`, or a settings file over the defaults.
pub(crate) fn named_config(name: &str) -> anyhow::Result<TrackerConfig> {
    Ok(match name {
        "default" => TrackerConfig::default(),
        "paper" => TrackerConfig::paper(),
        path => {
            let text = std::fs::read_to_string(path).with_context(|| {
                format!(
                    "reading tracker settings {path}; expected `default`, `paper` or a TOML file"
                )
            })?;
            vts::track::apply_settings(&TrackerConfig::default(), &text, path)?
        }
    })
}

fn fmt(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| format!("{v:.3}"))
}

fn print_metrics(m: &vts::score::Metrics) {
    println!("| metric | value |\n|---|---|");
    println!(
        "| truth hands scored / matched | {} / {} |",
        m.truth_hands, m.matched
    );
    println!(
        "| recall / MOTA / IDF1 | {} / {} / {} |",
        fmt(m.recall),
        fmt(m.mota),
        fmt(m.idf1)
    );
    println!("| id switches | {} |", m.id_switches);
    println!(
        "| fingertip error raw, mm (median / p95) | {:.1} / {:.1} |",
        m.tip_raw_mm.median, m.tip_raw_mm.p95
    );
    println!(
        "| pointer error filtered, px (median / p95) | {:.2} / {:.2} |",
        m.tip_filtered_px.median, m.tip_filtered_px.p95
    );
    println!(
        "| touch downs truth / tracker / matched | {} / {} / {} |",
        m.truth_touch_downs, m.touch_downs, m.touch_matched
    );
    println!(
        "| touch F1 / latency frames / position error mm | {} / {} / {} |",
        fmt(m.touch_f1),
        fmt(m.touch_latency_frames),
        fmt(m.touch_position_error_mm)
    );
    println!(
        "| false touches per minute | {:.2} |",
        m.false_touches_per_min
    );
    println!("| jitter while still, px | {} |", fmt(m.jitter_px));
    println!("| lag on fast motion, frames | {} |", fmt(m.lag_frames));
}

fn write_metrics(path: &Path, metrics: &vts::score::Metrics, force: bool) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(metrics)?;
    let replace = vts::output::Replace::forced(force);
    vts_camera::output::write_output_file(path, replace, vts::output::is_metrics, |tmp| {
        std::fs::write(tmp, &text).map_err(|source| vts_camera::CameraError::Io {
            path: tmp.to_path_buf(),
            source,
        })
    })?;
    Ok(())
}

/// Ctrl-C sets [`STOP`]; the output is abandoned whole.
pub(crate) fn writing(force: bool) -> anyhow::Result<vts::output::Writing<'static>> {
    stop_on_ctrl_c()?;
    Ok(vts::output::Writing {
        replace: vts::output::Replace::forced(force),
        stop: &STOP,
    })
}

fn run(
    (sc, text, origin): (Scenario, String, String),
    out: &Path,
    config: &str,
    threads: usize,
    force: bool,
    quiet: bool,
) -> anyhow::Result<()> {
    let base = named_config(config)?;
    let writing = writing(force)?;
    let bar = progress_bar(quiet, &format!("running {}", sc.name))?;
    let started = std::time::Instant::now();
    let r = vts::run::run(
        &sc,
        &text,
        out,
        &base,
        threads,
        writing,
        &mut |stage, d, t| {
            bar.set_message(format!("{stage} {}", sc.name));
            bar.set_length(t);
            bar.set_position(d);
        },
    )
    .with_context(|| format!("running {origin} into {}", out.display()))?;
    bar.finish_and_clear();
    println!(
        "`{}`: {} frames simulated, tracked and scored in {:.1} s\n",
        sc.name,
        r.frames,
        started.elapsed().as_secs_f64()
    );
    print_metrics(&r.metrics);
    if let Some(i) = &r.interaction {
        print_interaction(i);
    }
    if !r.checks.is_empty() {
        let ok = r.checks.iter().filter(|c| c.pass).count();
        println!("\n[expect]: {ok} of {} bounds met", r.checks.len());
        for c in r.checks.iter().filter(|c| !c.pass) {
            let (doc, unit) =
                vts::bounds::lookup(c.key).map_or(("", ""), |k| (k.of.doc, k.of.unit));
            let unit = if unit.is_empty() {
                String::new()
            } else {
                format!(" {unit}")
            };
            println!(
                "  missed {}: {doc} {} {}{unit}, measured {}",
                c.key,
                if c.minimum { "≥" } else { "≤" },
                c.bound,
                c.measured
                    .map_or("nothing (undefined in this run)".into(), |v| format!(
                        "{v:.3}"
                    )),
            );
        }
    }
    let names: Vec<String> = r
        .files
        .iter()
        .filter_map(|f| f.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    println!(
        "\nfiles in {}: recording/ (depth frames, truth), tracks.jsonl, metrics.json, {}",
        out.display(),
        names.join(", ")
    );
    if let Some(note) = r.note {
        println!("{note}");
    }
    let missed = r.checks.iter().filter(|c| !c.pass).count();
    if missed > 0 {
        // Everything is written; the exit status tells a script the scenario failed.
        anyhow::bail!(
            "`{}` missed {missed} of the {} bounds of its [expect] (listed above); its results \
             are in {}",
            sc.name,
            r.checks.len(),
            out.display()
        );
    }
    Ok(())
}

fn print_interaction(i: &vts::interact::InteractionScore) {
    println!("\n| interaction | driven by the truth | driven by the tracker |\n|---|---|---|");
    let yes = |b: bool| if b { "yes" } else { "no" };
    println!(
        "| phone turned | {:.0}° ({}) | {:.0}° ({}) |",
        i.truth.phone_turn_deg,
        yes(i.truth.phone_turned()),
        i.tracked.phone_turn_deg,
        yes(i.tracked.phone_turned())
    );
    println!(
        "| box dropped | {:.0} mm ({}) | {:.0} mm ({}) |",
        i.truth.box_drop_m * 1000.0,
        yes(i.truth.box_pushed_off()),
        i.tracked.box_drop_m * 1000.0,
        yes(i.tracked.box_pushed_off())
    );
    println!(
        "\nphone angle, tracked − truth: RMS {:.1}°, max {:.1}°; box position: RMS {:.0} mm, max {:.0} mm; outcomes {}",
        i.phone_angle_error_rms_deg,
        i.phone_angle_error_max_deg,
        i.box_position_error_rms_mm,
        i.box_position_error_max_mm,
        if i.outcomes_agree { "agree" } else { "differ" }
    );
}

/// Runs the real-frame cases of `dir`: (cases run, cases failed).
pub(crate) fn regress_real(
    dir: &Path,
    base: &vts_tracker::TrackerConfig,
    only: Option<&str>,
) -> anyhow::Result<(usize, usize)> {
    let cases = vts::real::library(dir)?;
    let cases: Vec<_> = cases
        .into_iter()
        .filter(|(_, c)| only.is_none_or(|o| c.name.contains(o)))
        .collect();
    if cases.is_empty() {
        return Ok((0, 0));
    }
    println!(
        "\n| real case | frame | hands | found | false | missed | |\n|---|---|---|---|---|---|---|"
    );
    let (mut run, mut failed) = (0, 0);
    for (path, case) in &cases {
        let Some(loaded) = vts::real::load(path, case)? else {
            println!(
                "| {} | SKIPPED: {} is absent | | | | | |",
                case.name,
                case.folder.display()
            );
            continue;
        };
        let cfg = case.tracker_config(base)?;
        let score = loaded
            .score(cfg)
            .with_context(|| format!("real case {}", path.display()))?;
        run += 1;
        failed += (!score.passed()) as usize;
        for f in &score.frames {
            let ok = f.found == f.annotated && f.false_hands == 0;
            println!(
                "| {} | {} | {} | {} | {} | {} | {} |",
                score.name,
                f.frame,
                f.annotated,
                f.found,
                f.false_hands,
                f.missed,
                if ok { "ok" } else { "MISSED" }
            );
        }
        if score.touch_downs > 0 {
            println!(
                "| {} | all | touch-downs: {} (expected 0) | | | | MISSED |",
                score.name, score.touch_downs
            );
        }
    }
    Ok((run, failed))
}

fn compare(dir: &Path, a: &str, b: &str) -> anyhow::Result<()> {
    let (ca, cb) = (named_config(a)?, named_config(b)?);
    let lib = evaluate::library(dir)?;
    let rows: Vec<anyhow::Result<(ScenarioResult, ScenarioResult)>> = lib
        .par_iter()
        .map(|(p, s)| {
            let sim = evaluate::simulate(s).with_context(|| format!("scenario {}", p.display()))?;
            let mut out = vec![];
            for base in [&ca, &cb] {
                let cfg = s.tracker_config(base)?;
                let o = evaluate::track_frames(&sim.frames, &sim.profile, cfg)?;
                out.push(evaluate::result_of(s, &sim, &o, &cfg));
            }
            let second = out.pop().context("two results")?;
            let first = out.pop().context("two results")?;
            Ok((first, second))
        })
        .collect();
    println!("values: {a} / {b}\n");
    println!("| scenario | recall | MOTA | tip median mm | touch F1 | jitter px | lag frames | id switches | [expect] met |");
    println!("|---|---|---|---|---|---|---|---|---|");
    let f = |v: Option<f64>| v.map_or("–".into(), |v| format!("{v:.2}"));
    let mut interactions = Vec::new();
    for r in rows {
        let (x, y) = r?;
        if let (Some(ix), Some(iy)) = (&x.interaction, &y.interaction) {
            interactions.push((x.name.clone(), ix.clone(), iy.clone()));
        }
        let met = |r: &ScenarioResult| {
            format!(
                "{}/{}",
                r.checks.iter().filter(|c| c.pass).count(),
                r.checks.len()
            )
        };
        let (mx, my) = (&x.metrics, &y.metrics);
        println!(
            "| {} | {} / {} | {} / {} | {:.1} / {:.1} | {} / {} | {} / {} | {} / {} | {} / {} | {} / {} |",
            x.name,
            f(mx.recall),
            f(my.recall),
            f(mx.mota),
            f(my.mota),
            mx.tip_raw_mm.median,
            my.tip_raw_mm.median,
            f(mx.touch_f1),
            f(my.touch_f1),
            f(mx.jitter_px),
            f(my.jitter_px),
            f(mx.lag_frames),
            f(my.lag_frames),
            mx.id_switches,
            my.id_switches,
            met(&x),
            met(&y)
        );
    }
    if !interactions.is_empty() {
        print_interaction_comparison(&interactions);
    }
    Ok(())
}

/// `vts compare`'s second table: the 3D interaction scenarios, driven by each configuration's
/// tracks (the truth-driven outcome beside them).
fn print_interaction_comparison(
    rows: &[(
        String,
        vts::interact::InteractionScore,
        vts::interact::InteractionScore,
    )],
) {
    println!(
        "\n| interaction scenario | phone turned (truth) | box dropped (truth) | phone angle RMS ° | \
         box position RMS mm | outcomes agree |\n|---|---|---|---|---|---|"
    );
    let yes = |b: bool| if b { "yes" } else { "no" };
    for (name, x, y) in rows {
        println!(
            "| {name} | {} / {} ({}) | {} / {} ({}) | {:.1} / {:.1} | {:.0} / {:.0} | {} / {} |",
            yes(x.tracked.phone_turned()),
            yes(y.tracked.phone_turned()),
            yes(x.truth.phone_turned()),
            yes(x.tracked.box_pushed_off()),
            yes(y.tracked.box_pushed_off()),
            yes(x.truth.box_pushed_off()),
            x.phone_angle_error_rms_deg,
            y.phone_angle_error_rms_deg,
            x.box_position_error_rms_mm,
            y.box_position_error_rms_mm,
            yes(x.outcomes_agree),
            yes(y.outcomes_agree),
        );
    }
}

fn main() -> anyhow::Result<()> {
    let command = Cli::parse().command.unwrap_or(Command::Run {
        scenario: None,
        out: PathBuf::from("vts-run"),
        force: false,
        config: "default".into(),
        threads: 0,
        quiet: false,
    });
    match command {
        Command::Run {
            scenario,
            out,
            force,
            config,
            threads,
            quiet,
        } => run(
            load_scenario(scenario.as_deref())?,
            &out,
            &config,
            threads,
            force,
            quiet,
        )?,
        Command::Interact {
            scenario,
            out,
            force,
            config,
            quiet,
        } => {
            let loaded = load_scenario_or(scenario.as_deref(), (INTERACT_SCENARIO, INTERACT_NAME))?;
            if loaded.0.interaction.is_none() {
                anyhow::bail!(
                    "{}: no [interaction] section; vts interact needs one (see scenarios/README.md)",
                    loaded.2
                );
            }
            run(loaded, &out, &config, 0, force, quiet)?
        }
        Command::Generate {
            scenario,
            out,
            force,
            threads,
            quiet,
        } => {
            let (sc, text, origin) = load_scenario(scenario.as_deref())?;
            let writing = writing(force)?;
            let bar = progress_bar(quiet, &format!("generating {}", sc.name))?;
            let started = std::time::Instant::now();
            let summary =
                vts::generate::generate(&sc, &text, &out, threads, writing, &mut |done, total| {
                    bar.set_length(total);
                    bar.set_position(done);
                })
                .with_context(|| format!("generating {origin} into {}", out.display()))?;
            bar.finish_and_clear();
            println!(
                "wrote {} frames of `{}` ({} triangles) to {} in {:.1} s",
                summary.frames,
                sc.name,
                summary.triangles,
                summary.out.display(),
                started.elapsed().as_secs_f64()
            );
        }
        Command::Import { from } => import(from)?,
        Command::Track {
            recording,
            out,
            force,
            config,
            quiet,
        } => {
            let (cfg, from) =
                vts::track::config_and_planes_for_recording(&recording, config.as_deref())?;
            say_planes(&recording, &cfg, &from);
            let writing = writing(force)?;
            let bar = progress_bar(quiet, &format!("tracking {}", recording.display()))?;
            let s =
                vts::track::track_recording(&recording, cfg, &out, writing, &mut |done, total| {
                    bar.set_length(total);
                    bar.set_position(done);
                })
                .with_context(|| format!("tracking {}", recording.display()))?;
            bar.finish_and_clear();
            if let Some(w) = &s.warning {
                eprintln!("warning: {}: {w}", recording.display());
            }
            println!(
                "tracked {} frames: {} events, {} touch downs; wrote {}",
                s.frames,
                s.events,
                s.touch_downs,
                s.out.display()
            );
        }
        Command::Cloud {
            recording,
            frame,
            out,
            force,
            ascii,
            hands,
            config,
        } => {
            let cfg = match hands {
                true => Some(vts::track::config_for_recording(
                    &recording,
                    config.as_deref(),
                )?),
                false => None,
            };
            let format = if ascii {
                vts_camera::PlyFormat::Ascii
            } else {
                vts_camera::PlyFormat::BinaryLittleEndian
            };
            let n = vts::cloud::write_cloud(
                &recording,
                frame,
                cfg,
                &out,
                format,
                vts::output::Replace::forced(force),
            )
            .with_context(|| format!("point cloud of frame {frame} of {}", recording.display()))?;
            println!("wrote {n} points to {}", out.display());
        }
        Command::Score {
            recording,
            tracks,
            config,
            out,
            force,
        } => {
            let (cfg, from) =
                vts::track::config_and_planes_for_recording(&recording, config.as_deref())?;
            say_planes(&recording, &cfg, &from);
            let rec = vts_camera::recording::Recording::open(&recording)?;
            let m = rec.meta();
            let (truth, outputs) = evaluate::load_paired(&recording, &tracks)?;
            let screen = evaluate::screen_for(&cfg, m.width, m.height, &m.intrinsics);
            let metrics =
                vts::score::score(&truth, &outputs, &cfg, &screen, m.fps, &Default::default());
            print_metrics(&metrics);
            if let Some(out) = out {
                write_metrics(&out, &metrics, force)?;
                println!("\nwrote {}", out.display());
            }
        }
        Command::Regress(args) => cmd::regress::regress(args)?,
        Command::Sweep { merge, args } => {
            let all_ran = match merge {
                Some(m) => cmd::sweep::merge(m)?,
                None => cmd::sweep::sweep(args)?,
            };
            if !all_ran {
                std::process::exit(1);
            }
        }
        Command::Compare { dir, a, b } => compare(&dir, &a, &b)?,
        Command::Live {
            source,
            outputs,
            tuio,
            tuio_hover,
            config,
            frames,
            reconnect,
        } => live(
            &source, &outputs, &tuio, tuio_hover, &config, frames, reconnect,
        )?,
        Command::Record {
            source,
            out,
            force,
            frames,
            quiet,
        } => record(&source, &out, force, frames, quiet)?,
        Command::Calibrate {
            source,
            frames,
            out,
            force,
            touch_mm,
            hover_mm,
            inlier_mm,
            roi,
        } => {
            let opts = vts::calibrate::CalibrateOptions {
                frames,
                touch_mm,
                hover_mm,
                inlier_mm,
                roi,
            };
            calibrate(&source, &opts, &out, force)?
        }
    }
    Ok(())
}

/// Says which touch planes a command tracks with: a line on stdout, or a warning on stderr
/// when they are the defaults.
fn say_planes(recording: &Path, cfg: &TrackerConfig, from: &vts::track::PlanesFrom) {
    let line = vts::track::describe_planes(cfg, from);
    match from {
        vts::track::PlanesFrom::Defaults => eprintln!("warning: {}: {line}", recording.display()),
        _ => println!("{line}"),
    }
}

/// `vts import mcap BAG` without `--topic`: the bag's topics, then an error asking for one.
fn list_bag_topics(bag: &Path) -> anyhow::Result<()> {
    let topics = vts::import::mcap::topics(bag)?;
    println!("| topic | type | encoding | messages | depth? |\n|---|---|---|---|---|");
    for t in &topics {
        println!(
            "| {} | {} | {} | {} | {} |",
            t.name,
            t.message_type,
            t.encoding,
            t.messages,
            if t.is_image() { "image" } else { "" }
        );
    }
    anyhow::bail!(
        "{}: no --topic given: choose the depth image topic above (--topic T --out REC)",
        bag.display()
    )
}

fn import(from: ImportFrom) -> anyhow::Result<()> {
    let (r, from, unit) = match from {
        ImportFrom::Png {
            dir,
            out,
            force,
            unit_mm,
            intrinsics,
            fps,
            kind,
            amplitude,
            profile,
        } => {
            let Some(intrinsics) = intrinsics.given() else {
                anyhow::bail!("give --intrinsics FILE or all of --fx --fy --cx --cy");
            };
            let folder = vts::import::PngFolder {
                depth_dir: dir.clone(),
                amplitude_dir: amplitude,
                intrinsics,
                unit_mm,
                fps,
                kind: match kind {
                    KindArg::Z => vts_camera::DepthKind::Z,
                    KindArg::Radial => vts_camera::DepthKind::Radial,
                },
                profile,
            };
            let r =
                vts::import::import_png_folder(&folder, &out, vts::output::Replace::forced(force))
                    .with_context(|| format!("importing {}", dir.display()))?;
            (r, dir, format!("--unit-mm {unit_mm}"))
        }
        ImportFrom::Mcap {
            bag,
            topic,
            info_topic,
            amplitude_topic,
            out,
            force,
            intrinsics,
            profile,
        } => {
            let (Some(topic), Some(out)) = (topic, out) else {
                return list_bag_topics(&bag);
            };
            let b = vts::import::mcap::McapBag {
                bag: bag.clone(),
                topic,
                info_topic,
                amplitude_topic,
                intrinsics: intrinsics.given(),
                profile,
            };
            let r = vts::import::mcap::import_mcap(&b, &out, vts::output::Replace::forced(force))
                .with_context(|| format!("importing {}", bag.display()))?;
            (r, bag, "mm (REP 118) for 16UC1".to_owned())
        }
    };
    println!(
        "imported {} frames from {} into {}",
        r.frames,
        from.display(),
        r.path.display()
    );
    match r.median_depth_m {
        Some(m) => println!(
            "the first frame's median depth is {m:.3} m with {unit}: if the scene was not about \
             that far from the camera, the unit is wrong"
        ),
        None => eprintln!("warning: the first frame has no valid sample"),
    }
    Ok(())
}

fn calibrate(
    source: &SourceArgs,
    opts: &vts::calibrate::CalibrateOptions,
    out: &Path,
    force: bool,
) -> anyhow::Result<()> {
    let (spec, options) = source.parse()?;
    let replace = vts::output::Replace::forced(force);
    // Before a camera is opened: a refused --out should not wait for one.
    vts_camera::output::check_file_target(out, replace, vts::calibrate::is_calibration)?;
    let opened = vts::live::source::open(&spec, &options, &TrackerConfig::default())
        .with_context(|| format!("opening --source {spec}"))?;
    let mut src = opened.source;
    let c = vts::calibrate::calibrate(src.as_mut(), opts)
        .with_context(|| format!("calibrating from --source {spec}"))?;
    vts::calibrate::write_settings(out, &c, &format!("--source {spec}"), replace)?;
    let [x, y, z] = c.surface.normal;
    println!(
        "surface: normal ({x:.3}, {y:.3}, {z:.3}) facing the camera, {:.1} mm from it along \
         the normal, tilted {:.1}°; {} of {} points on it, RMS {:.2} mm over {} frames",
        -c.surface.offset_mm, c.tilt_deg, c.inliers, c.points, c.rms_mm, c.frames
    );
    println!(
        "touch plane {:.1} mm and hover plane {:.1} mm in front of it, samples within {:.1} mm \
         of it ignored; wrote {} (use it as --config)",
        opts.touch_mm,
        opts.hover_mm,
        c.clearance_mm,
        out.display()
    );
    Ok(())
}

/// `--roi X,Y,WIDTH,HEIGHT`.
fn parse_roi(s: &str) -> Result<[u32; 4], String> {
    let v: Vec<u32> = s
        .split(',')
        .map(|p| p.trim().parse::<u32>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("{s:?}: {e}; expected X,Y,WIDTH,HEIGHT in pixels"))?;
    match v[..] {
        [x, y, w, h] if w > 0 && h > 0 => Ok([x, y, w, h]),
        _ => Err(format!(
            "{s:?}: expected X,Y,WIDTH,HEIGHT in pixels, width and height > 0"
        )),
    }
}
