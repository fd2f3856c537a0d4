//! `vts run` and `vts interact`: simulate a scenario, track it, score it against the truth
//! and write everything into one folder; exit 1 when it misses a bound of its `[expect]`.

use std::path::{Path, PathBuf};

use anyhow::Context;
use vts::scenario::{Scenario, INTERACT_NAME, INTERACT_SCENARIO};
use vts::settings::Settings;

use super::{load_scenario, load_scenario_or, print_metrics, progress_bar, writing};

/// `vts run`'s options.
#[derive(clap::Args)]
pub struct RunArgs {
    /// Scenario file (TOML); the built-in default scenario when omitted.
    pub scenario: Option<PathBuf>,
    /// Output folder: appears only once complete; an existing one is replaced then, and only
    /// when vts wrote it (see --force).
    #[arg(long, default_value = "vts-run")]
    pub out: PathBuf,
    /// Replace `--out` even when vts did not write what is there.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub config: super::ConfigArg,
    /// Worker threads for ray casting (0: all cores). Output is the same for any count.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// The sensor's noise as on `vts regress`'s noise seed J (0: the scenario's own seed;
    /// the scene stays the same), to look into the seed a goal missed on.
    #[arg(long, value_name = "J")]
    pub noise_seed: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

impl Default for RunArgs {
    /// What `vts` with no command runs: the built-in default scenario into `vts-run`.
    fn default() -> Self {
        Self {
            scenario: None,
            out: PathBuf::from("vts-run"),
            force: false,
            config: Default::default(),
            threads: 0,
            noise_seed: None,
            quiet: false,
        }
    }
}

/// `vts interact`'s options.
#[derive(clap::Args)]
pub struct InteractArgs {
    /// The scenario (with an `[interaction]` section); the built-in sweep-and-push when
    /// omitted.
    pub scenario: Option<PathBuf>,
    /// The output folder.
    #[arg(long, default_value = "vts-interact")]
    pub out: PathBuf,
    /// Replace `--out` even when vts did not write what is there.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub config: super::ConfigArg,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
}

/// `vts run`: whether the scenario met every bound of its `[expect]`.
pub fn run(a: RunArgs) -> anyhow::Result<bool> {
    let mut loaded = load_scenario(a.scenario.as_deref())?;
    if let Some(j) = a.noise_seed {
        loaded.0.noise_seed = Some(vts::gate::seed(loaded.0.seed, j));
    }
    run_loaded(loaded, &a.out, &a.config, a.threads, a.force, a.quiet)
}

/// `vts interact`: as `vts run`, for a scenario with an `[interaction]`.
pub fn interact(a: InteractArgs) -> anyhow::Result<bool> {
    let loaded = load_scenario_or(a.scenario.as_deref(), (INTERACT_SCENARIO, INTERACT_NAME))?;
    if loaded.0.interaction.is_none() {
        anyhow::bail!(
            "{}: no [interaction] section; vts interact needs one (see scenarios/README.md)",
            loaded.2
        );
    }
    run_loaded(loaded, &a.out, &a.config, 0, a.force, a.quiet)
}

/// Runs a loaded scenario into `out` and prints its metrics and missed bounds; whether it
/// met every bound (everything is written either way).
fn run_loaded(
    (sc, text, origin): (Scenario, String, String),
    out: &Path,
    settings: &Settings,
    threads: usize,
    force: bool,
    quiet: bool,
) -> anyhow::Result<bool> {
    let writing = writing(force)?;
    let bar = progress_bar(quiet, &format!("running {}", sc.name))?;
    let started = std::time::Instant::now();
    let r = vts::run::run(
        &sc,
        &text,
        out,
        settings,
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
    print_checks(&r.checks);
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
        eprintln!(
            "`{}` missed {missed} of the {} bounds of its [expect] (listed above); its results \
             are in {}",
            sc.name,
            r.checks.len(),
            out.display()
        );
    }
    Ok(missed == 0)
}

/// The 3D interaction's outcome, driven by the truth and by the tracker.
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

/// How many `[expect]` bounds were met, and each missed one with its measured value.
fn print_checks(checks: &[vts::evaluate::Check]) {
    if !checks.is_empty() {
        let ok = checks.iter().filter(|c| c.pass).count();
        println!("\n[expect]: {ok} of {} bounds met", checks.len());
        for c in checks.iter().filter(|c| !c.pass) {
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
}
