//! `vts realism`: a real depth frame against a simulated frame of a comparable scene.

use std::path::PathBuf;

use anyhow::Context;
use vts::realism;
use vts::scenario::Scenario;

/// `vts realism`'s options.
#[derive(clap::Args)]
pub struct RealismArgs {
    /// The real frames: a real-frame case file (`scenarios/real/*.toml`) or a recording
    /// folder.
    pub real: PathBuf,
    /// The scenario that mirrors them (same layout, distances and sensor preset).
    pub scenario: PathBuf,
    /// Which real frame.
    #[arg(long, default_value_t = 0)]
    pub frame: usize,
    /// Which simulated frame.
    #[arg(long, default_value_t = 0)]
    pub sim_frame: u64,
    /// Write the two frames and their invalid fraction by depth band as a PNG.
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Replace `--png` even when it exists.
    #[arg(long)]
    pub force: bool,
}

/// `vts realism`.
pub fn realism(a: RealismArgs) -> anyhow::Result<()> {
    let real = realism::real_frame(&a.real, a.frame)?.with_context(|| {
        format!(
            "{}: its data folder is absent; nothing to compare",
            a.real.display()
        )
    })?;
    let scenario = Scenario::load(&a.scenario)?;
    let sim = realism::simulated_frame(&scenario, a.sim_frame, 0)?;
    let (rs, ss) = (realism::frame_stats(&real), realism::frame_stats(&sim));
    println!(
        "real {} frame {} ({}x{}) against {} frame {} ({}x{}, {})\n",
        a.real.display(),
        a.frame,
        real.width(),
        real.height(),
        a.scenario.display(),
        a.sim_frame,
        sim.width(),
        sim.height(),
        scenario.sensor.profile
    );
    print!("{}", realism::table(&realism::rows(&rs, &ss)));
    if let Some(png) = &a.png {
        let replace = vts::output::Replace::forced(a.force);
        realism::picture::write(png, replace, &real, &sim, &rs, &ss)?;
        println!("\nwrote {}", png.display());
    }
    Ok(())
}
