//! `vts live` (the tracker on a camera, a recording or the simulator in real time, out as
//! JSON lines, TUIO or a virtual pointer) and `vts record` (a source into a recording).

use std::path::PathBuf;

use anyhow::Context;
use vts_tracker::TrackerConfig;

use super::{stop_on_ctrl_c, STOP};

/// `vts live`'s options.
#[derive(clap::Args)]
pub struct LiveArgs {
    #[command(flatten)]
    pub source: SourceArgs,
    /// Where results go: `jsonl` (stdout), `tuio` (UDP, see --tuio), `uinput` (a
    /// virtual pointer; feature `uinput`). Repeat for several.
    #[arg(long = "output", value_enum, default_value = "jsonl")]
    pub outputs: Vec<OutputKind>,
    /// TUIO destination, HOST:PORT.
    #[arg(long, default_value = vts::live::tuio::DEFAULT_ADDR)]
    pub tuio: String,
    /// What hovering fingers become in TUIO: `off`, `25d` (/tuio/25Dcur with the
    /// distance to the touch plane) or `2d` (cursors, as if touching).
    #[arg(long, value_enum, default_value = "off")]
    pub tuio_hover: vts::live::tuio::HoverMode,
    #[command(flatten)]
    pub config: super::ConfigArg,
    /// Stop after this many frames.
    #[arg(long)]
    pub frames: Option<u64>,
    /// Wait for a missing or unplugged camera and reopen it, instead of exiting.
    #[arg(long)]
    pub reconnect: bool,
}

/// `vts record`'s options.
#[derive(clap::Args)]
pub struct RecordArgs {
    #[command(flatten)]
    pub source: SourceArgs,
    /// The recording folder (appears only once complete).
    #[arg(long, default_value = "vts-record")]
    pub out: PathBuf,
    /// Replace `--out` even when vts did not write what is there.
    #[arg(long)]
    pub force: bool,
    /// Stop after this many frames (Ctrl-C stops too, keeping what was recorded).
    #[arg(long)]
    pub frames: Option<u64>,
    /// No progress line.
    #[arg(long)]
    pub quiet: bool,
}

/// `vts live --output`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OutputKind {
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

/// Where frames come from, for `vts live` and `vts record`.
#[derive(clap::Args)]
pub struct SourceArgs {
    /// `orbbec`, `orbbec:SERIAL`, `v4l2:/dev/videoN` (cameras: feature `driver`),
    /// `replay:DIR`, `sim` (the built-in default scenario) or `sim:SCENARIO`.
    #[arg(long, default_value = "sim")]
    pub source: String,
    /// Replay and simulator: `real` (each frame at its timestamp) or `fast`.
    #[arg(long, value_enum, default_value = "real")]
    pub timing: vts::live::source::Timing,
    /// Camera mode: width, pixels (the device's default when omitted).
    #[arg(long)]
    pub width: Option<u32>,
    /// Camera mode: height, pixels.
    #[arg(long)]
    pub height: Option<u32>,
    /// Camera mode: frames per second.
    #[arg(long)]
    pub fps: Option<u32>,
    /// V4L2: millimetres per count.
    #[arg(long, default_value_t = 1.0)]
    pub unit_mm: f64,
    /// V4L2: exact intrinsics, a JSON file {"fx", "fy", "cx", "cy"} (pixels).
    #[arg(long)]
    pub intrinsics: Option<PathBuf>,
    /// V4L2: horizontal field of view for nominal intrinsics, degrees.
    #[arg(long, default_value_t = 87.0)]
    pub hfov_deg: f32,
    /// Cameras: how long to wait for a frame, ms.
    #[arg(long, default_value_t = 2000)]
    pub timeout_ms: u64,
}

impl SourceArgs {
    /// The source and how to open it; the error names the flag, the value and what was
    /// expected.
    pub fn parse(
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

/// `vts live`.
pub fn live(a: LiveArgs) -> anyhow::Result<()> {
    use vts::live::{self, Output};
    let LiveArgs {
        source,
        outputs,
        tuio,
        tuio_hover: hover,
        config,
        frames,
        reconnect,
    } = a;
    let (spec, options) = source.parse()?;
    stop_on_ctrl_c()?;
    let mut log = |m: &str| eprintln!("{m}");
    let opened = live::open_or_wait(&spec, &options, &config, reconnect, &mut log)
        .with_context(|| format!("opening --source {spec}"))?;
    let cfg = match &opened {
        Some(o) => o.config,
        None => config.plain()?,
    };
    let defaults = TrackerConfig::default().touch;
    let from = if (cfg.touch.hover, cfg.touch.touch) == (defaults.hover, defaults.touch) {
        vts::settings::PlanesFrom::Defaults
    } else {
        vts::settings::PlanesFrom::Source(format!("--source {spec}, --config {}", config.label()))
    };
    let planes = vts::settings::describe_planes(&cfg, &from);
    match from {
        vts::settings::PlanesFrom::Defaults => log(&format!("warning: {planes}")),
        _ => log(&planes),
    }
    let gap = cfg.touch.hover.offset_mm - cfg.touch.touch.offset_mm;
    let mut outs = Vec::new();
    for o in &outputs {
        outs.push(match o {
            OutputKind::Jsonl => Output::JsonLines(Box::new(std::io::stdout())),
            OutputKind::Tuio => Output::Tuio(live::tuio::TuioSender::new(&tuio, hover, gap.abs())?),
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

/// `vts record`.
pub fn record(a: RecordArgs) -> anyhow::Result<()> {
    let RecordArgs {
        source,
        out,
        force,
        frames,
        quiet,
    } = a;
    let out = out.as_path();
    let (spec, options) = source.parse()?;
    let replace = vts::output::Replace::forced(force);
    // Before a camera is opened: a refused --out should not wait for one.
    vts_camera::output::check_dir_target(out, replace)?;
    stop_on_ctrl_c()?;
    let opened = vts::live::source::open(&spec, &options, &Default::default())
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
