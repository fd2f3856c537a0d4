//! The handlers of the `vts` commands, one file each, over typed arguments (`main.rs`
//! only dispatches), and what several of them share: loading a scenario, the `--config`
//! value, progress bars, Ctrl-C and the metrics table.

pub mod calibrate;
pub mod compare;
pub mod generate;
pub mod import;
pub mod live;
pub mod realism;
pub mod regress;
pub mod run;
pub mod score;
pub mod sweep;
pub mod track;

use std::path::Path;

use anyhow::Context;
use vts::scenario::{Scenario, DEFAULT_NAME, DEFAULT_SCENARIO};
use vts::settings::Settings;

/// `--config`, the same for every command that tracks (compare's `--a` and `--b` are two
/// of them); it dereferences to the [`Settings`] it names.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ConfigArg {
    /// Tracker settings: `default` or `paper` (the base under the input's own touch planes
    /// and `[tracker]`), or a TOML settings file laid over them (see `vts::settings`).
    #[arg(long, default_value = "default", value_parser = parse_settings)]
    pub config: Settings,
}

impl std::ops::Deref for ConfigArg {
    type Target = Settings;
    fn deref(&self) -> &Settings {
        &self.config
    }
}

/// `--config`: `default`, `paper` or a settings file, read and checked when the arguments
/// are parsed (the error names the file, the line, the key and what was expected).
pub fn parse_settings(arg: &str) -> Result<Settings, String> {
    Settings::from_arg(arg).map_err(|e| e.to_string())
}

/// Set by Ctrl-C: live runs and recordings end at the next frame, keeping what they have.
pub static STOP: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Installs the Ctrl-C handler that sets [`STOP`].
pub fn stop_on_ctrl_c() -> anyhow::Result<()> {
    ctrlc::set_handler(|| STOP.store(true, std::sync::atomic::Ordering::Relaxed))
        .context("installing the Ctrl-C handler")
}

/// A progress bar (hidden when `quiet`) with an ETA.
pub fn progress_bar(quiet: bool, what: &str) -> anyhow::Result<indicatif::ProgressBar> {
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

/// The scenario at `path` (the built-in default when `None`), its text and where it came
/// from.
pub fn load_scenario(path: Option<&Path>) -> anyhow::Result<(Scenario, String, String)> {
    load_scenario_or(path, (DEFAULT_SCENARIO, DEFAULT_NAME))
}

/// [`load_scenario`] with another built-in scenario.
pub fn load_scenario_or(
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

/// Ctrl-C sets [`STOP`]; the output is abandoned whole.
pub fn writing(force: bool) -> anyhow::Result<vts::output::Writing<'static>> {
    stop_on_ctrl_c()?;
    Ok(vts::output::Writing {
        replace: vts::output::Replace::forced(force),
        stop: &STOP,
    })
}

/// A value of the metrics table, or `–` where it is undefined.
pub fn fmt(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| format!("{v:.3}"))
}

/// Every metric of a run (the table of `vts::metric`, less the interaction's), one row each.
pub fn print_metrics(m: &vts::score::Metrics) {
    println!("| metric | what it is | value |\n|---|---|---|");
    for x in vts::metric::METRICS.iter().filter(|x| !x.interaction) {
        let v = x.read(m, None);
        let unit = if v.is_some() && !x.unit.is_empty() {
            format!(" {}", x.unit)
        } else {
            String::new()
        };
        println!("| {} | {} | {}{unit} |", x.name, x.doc, x.show(v));
    }
}
