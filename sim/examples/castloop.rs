//! Casts the reference scene's rays three times: a fixed workload for instruction-count
//! profiling (`valgrind --tool=callgrind --toggle-collect='*cast_all_serial*'`).
fn main() -> Result<(), Box<dyn std::error::Error>> {
    use vts_sim::raycast::*;
    let cfg = vts_sim::simulator::reference_config();
    let mut scene = vts_sim::Scene::build(&cfg.scene, 2.0, 1)?;
    let p = &cfg.profile;
    let grid = RayGrid::new(&p.intrinsics, p.width, p.height, 1);
    let mut caster = Caster::new(
        scene.meshes().iter().map(BlasMesh::new).collect(),
        grid.clone(),
    );
    let mut inst = Vec::new();
    scene.pose(0.8, &mut inst);
    caster.set_static(scene.static_instances());
    caster.prepare(&inst);
    let mut hits = vec![None; grid.len()];
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(3);
    let mut best = f64::MAX;
    for _ in 0..n {
        let t = std::time::Instant::now();
        caster.cast_all_serial(&mut hits);
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!("fastest of {n}: {:.3} ms per frame", best * 1e3);
    println!("{} hits", hits.iter().filter(|h| h.is_some()).count());
    Ok(())
}
