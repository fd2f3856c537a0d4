//! Writes a frame's tracker view as a PNG: depth in grey, the hand mask in colour, the
//! measured fingertips as white crosses. `cargo run --release -p vts-tracker --example
//! mask_view -- RECORDING FRAME OUT.png [paper]`
#[path = "common/overlay.rs"]
mod overlay;

use std::path::Path;
use vts_camera::recording::Recording;
use vts_tracker::{Tracker, TrackerConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 4 {
        return Err("usage: mask_view RECORDING FRAME OUT.png [paper]".into());
    }
    let rec = Recording::open(Path::new(&args[1]))?;
    let n: usize = args[2].parse()?;
    let m = rec.meta().clone();
    let cfg = if args.get(4).is_some_and(|a| a == "paper") {
        TrackerConfig::paper()
    } else {
        TrackerConfig::default()
    };
    let mut t = Tracker::new(cfg, m.intrinsics, m.width, m.height)?;
    for i in 0..=n {
        t.process(&rec.frame(i)?)?;
    }
    let blobs = t.detect(&rec.frame(n)?)?.to_vec();
    let img = overlay::draw(&t, &blobs, 600, 6);
    img.save(&args[3])?;
    Ok(())
}
