//! The SR305 real frames through the tracker, as pictures: `cargo run --release -p
//! vts-tracker --example sr305_view -- FRAME.png OUT.png` (hover plane 0.7 m).
#[path = "common/overlay.rs"]
mod overlay;

use vts_camera::recording::read_png_gray;
use vts_camera::{DepthEncoding, DepthFrame, DepthKind, Distortion, Intrinsics};
use vts_tracker::{Plane, Tracker, TrackerConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        return Err("usage: sr305_view FRAME.png OUT.png".into());
    }
    let k = Intrinsics {
        fx: 476.007,
        fy: 476.007,
        cx: 313.683,
        cy: 242.755,
        distortion: Distortion::default(),
    };
    let mut cfg = TrackerConfig::default();
    cfg.touch.hover = Plane::at_z(700.0);
    cfg.touch.touch = Plane::at_z(450.0);
    let mut t = Tracker::new(cfg, k, 640, 480)?;
    let (w, h, samples) = read_png_gray(std::path::Path::new(&args[1]), Some((640, 480)))?;
    let frame = DepthFrame::from_samples(
        w,
        h,
        DepthEncoding::Unit16 { unit_m: 0.000125 },
        DepthKind::Z,
        samples,
    )?;
    let blobs = t.detect(&frame)?.to_vec();
    let img = overlay::draw(&t, &blobs, 400, 4);
    img.save(&args[2])?;
    Ok(())
}
