//! `vts compare`: the library under two tracker settings, side by side.

use std::path::PathBuf;

use anyhow::Context;
use rayon::prelude::*;
use vts::evaluate::{self, ScenarioResult};
use vts::metric::{self, Metric};
use vts::settings::Settings;

/// `vts compare`'s options.
#[derive(clap::Args)]
pub struct CompareArgs {
    /// The library's folder.
    #[arg(long, default_value = "scenarios")]
    pub dir: PathBuf,
    /// The first tracker settings: `default`, `paper` or a TOML settings file (laid over
    /// each scenario's own).
    #[arg(long, default_value = "paper", value_parser = super::parse_settings)]
    pub a: Settings,
    /// The second.
    #[arg(long, default_value = "default", value_parser = super::parse_settings)]
    pub b: Settings,
}

/// The metrics of `vts compare`'s table, from the metrics table: finding, identity,
/// position, touches (the interaction's have their own table).
static COMPARED: &[&Metric] = &[
    &metric::RECALL,
    &metric::PRECISION,
    &metric::IDF1,
    &metric::ID_SWITCHES,
    &metric::IDS_PER_HAND,
    &metric::TIP_ERROR_MEDIAN,
    &metric::TOUCH_F1,
    &metric::FALSE_TOUCHES,
    &metric::TOUCH_LATENCY,
    &metric::JITTER,
    &metric::LAG,
];

/// `vts compare`.
pub fn compare(args: CompareArgs) -> anyhow::Result<()> {
    let (ca, cb) = (&args.a, &args.b);
    let lib = evaluate::library(&args.dir)?;
    let rows: Vec<anyhow::Result<(ScenarioResult, ScenarioResult)>> = lib
        .par_iter()
        .map(|(p, s)| {
            let sim = evaluate::simulate(s).with_context(|| format!("scenario {}", p.display()))?;
            let mut out = vec![];
            for settings in [ca, cb] {
                let cfg = settings.for_scenario(s)?;
                let o = evaluate::track_frames(&sim.frames, &sim.profile, cfg)?;
                out.push(evaluate::result_of(s, &sim, &o, &cfg));
            }
            let second = out.pop().context("two results")?;
            let first = out.pop().context("two results")?;
            Ok((first, second))
        })
        .collect();
    println!("values: {} / {}\n", ca.label(), cb.label());
    let header: Vec<String> = COMPARED
        .iter()
        .map(|m| match m.unit {
            "" => m.name.to_string(),
            u => format!("{} ({u})", m.name),
        })
        .collect();
    println!("| scenario | {} | [expect] met |", header.join(" | "));
    println!("|---|{}---|", "---|".repeat(COMPARED.len()));
    let met = |r: &ScenarioResult| {
        let n = r.checks.iter().filter(|c| c.pass).count();
        format!("{n}/{}", r.checks.len())
    };
    let mut interactions = Vec::new();
    for r in rows {
        let (x, y) = r?;
        if let (Some(ix), Some(iy)) = (&x.interaction, &y.interaction) {
            interactions.push((x.name.clone(), ix.clone(), iy.clone()));
        }
        let cells: Vec<String> = COMPARED
            .iter()
            .map(|m| {
                let v = |r: &ScenarioResult| m.show(m.read(&r.metrics, r.interaction.as_ref()));
                format!("{} / {}", v(&x), v(&y))
            })
            .collect();
        println!(
            "| {} | {} | {} / {} |",
            x.name,
            cells.join(" | "),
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
