//! Renders one frame of the reference scene to `snapshot-depth.png` and
//! `snapshot-labels.png` (for a quick look).
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut sim = vts_sim::Simulator::new(vts_sim::simulator::reference_config())?;
    let t: u64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(24);
    let (frame, truth) = sim.render(t)?;
    let (w, h) = (frame.width(), frame.height());
    let depth: Vec<u8> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| frame.raw(x, y).unwrap_or(0) as u8)
        .collect();
    image::GrayImage::from_raw(w, h, depth)
        .ok_or("size")?
        .save("snapshot-depth.png")?;
    let labels: Vec<u8> = truth.labels.iter().map(|l| l * 60).collect();
    image::GrayImage::from_raw(w, h, labels)
        .ok_or("size")?
        .save("snapshot-labels.png")?;
    println!(
        "{} triangles; hands {:?}",
        sim.scene().triangle_count(),
        truth.hands
    );
    Ok(())
}
