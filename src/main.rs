//! The `vts` command line: one typed argument struct a command, each handled in
//! `src/cmd/` (one file a command); this file only dispatches.

use clap::{Parser, Subcommand};

mod cmd;

/// The exit status of `vts run` and `vts interact` when the run completed and wrote
/// everything but missed a bound of its `[expect]` (an error exits with 1).
const MISSED_A_BOUND: i32 = 2;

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

#[derive(Subcommand)]
enum Command {
    /// The main job: simulate a scenario, track it, score the tracker against the truth,
    /// and write everything into one folder.
    Run(cmd::run::RunArgs),
    /// Simulate a scenario and write a recording with its ground truth.
    Generate(cmd::generate::GenerateArgs),
    /// Make a recording from depth frames vts did not write (see docs/recording-format.md).
    Import {
        #[command(subcommand)]
        from: cmd::import::ImportFrom,
    },
    /// Run the tracker over a recording and write one JSON line per frame.
    Track(cmd::track::TrackArgs),
    /// The paper's 3D mode: the tracked hands turn a phone on a hinge and push a box in a
    /// rapier3d world; scored against the same world driven by the true hands.
    Interact(cmd::run::InteractArgs),
    /// Back-project one frame of a recording into a PLY point cloud (camera frame, metres).
    Cloud(cmd::track::CloudArgs),
    /// Score tracks against a recording's ground truth.
    Score(cmd::score::ScoreArgs),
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
    Live(cmd::live::LiveArgs),
    /// Record a source into a TUM-style recording that `vts track` and
    /// `--source replay:DIR` read back.
    Record(cmd::live::RecordArgs),
    /// Touch planes for a real setup from a capture of the empty surface (a wall, a display,
    /// a table top): a robust plane fit, the planes in front of it, as a settings file.
    Calibrate(cmd::calibrate::CalibrateArgs),
    /// Run the library under two tracker configurations and print them side by side.
    Compare(cmd::compare::CompareArgs),
    /// A real depth frame against a simulated frame of a comparable scene: invalid pixels,
    /// edge fray and noise side by side, with the simulator's goals.
    Realism(cmd::realism::RealismArgs),
}

fn main() -> anyhow::Result<()> {
    let command = Cli::parse()
        .command
        .unwrap_or_else(|| Command::Run(Default::default()));
    let met = |all_met: bool| {
        if !all_met {
            // Ran and wrote everything, but missed a bound: 2, apart from errors' 1.
            std::process::exit(MISSED_A_BOUND);
        }
        Ok(())
    };
    match command {
        Command::Run(a) => met(cmd::run::run(a)?),
        Command::Interact(a) => met(cmd::run::interact(a)?),
        Command::Generate(a) => cmd::generate::generate(a),
        Command::Import { from } => cmd::import::import(from),
        Command::Track(a) => cmd::track::track(a),
        Command::Cloud(a) => cmd::track::cloud(a),
        Command::Score(a) => cmd::score::score(a),
        Command::Regress(a) => cmd::regress::regress(a),
        Command::Sweep { merge, args } => {
            let all_ran = match merge {
                Some(m) => cmd::sweep::merge(m)?,
                None => cmd::sweep::sweep(args)?,
            };
            if !all_ran {
                std::process::exit(1);
            }
            Ok(())
        }
        Command::Compare(a) => cmd::compare::compare(a),
        Command::Realism(a) => cmd::realism::realism(a),
        Command::Live(a) => cmd::live::live(a),
        Command::Record(a) => cmd::live::record(a),
        Command::Calibrate(a) => cmd::calibrate::calibrate(a),
    }
}
