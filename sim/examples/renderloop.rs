//! Renders frames of the reference scene with the physical sensor (a fixed workload for
//! profiling): `renderloop [frames] [ideal]`.
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut cfg = vts_sim::simulator::reference_config();
    let ideal = std::env::args().nth(2).is_some_and(|a| a == "ideal");
    if !ideal {
        cfg.sensor = vts_sim::sensor::SensorModel::Physical(
            vts_sim::sensor::Radiometry::for_profile(&cfg.profile).expect("preset"),
        );
    }
    let mut sim = vts_sim::Simulator::new(cfg)?;
    let n: u64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(100);
    let mut frame = sim.blank_frame()?;
    let mut truth = vts_sim::Truth::default();
    let mut best = f64::MAX;
    for i in 0..n {
        let t = std::time::Instant::now();
        sim.render_into(i % sim.frame_count(), &mut frame, &mut truth)?;
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!("fastest of {n}: {:.3} ms per frame", best * 1e3);
    Ok(())
}
