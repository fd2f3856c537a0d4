//! The SR305 real frames through the tracker, as pictures: `cargo run --release -p
//! vts-tracker --example sr305_view -- FRAME.png OUT.png` (hover plane 0.7 m).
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
    let s = t.scratch();
    let mut img = image::RgbImage::new(w, h);
    for y in 0..h as usize {
        for x in 0..w as usize {
            let z = s.filtered.row(y)[x];
            let g = if z == 0 {
                0
            } else {
                (255 - ((z as u32).saturating_sub(400) / 4).min(255)) as u8
            };
            let px = match s.mask.row(y)[x] {
                0 => [g, g, g],
                1 => [255, g / 2, 0],
                2 => [0, g / 2, 255],
                _ => [0, 255, 0],
            };
            img.put_pixel(x as u32, y as u32, image::Rgb(px));
        }
    }
    for b in &blobs {
        println!(
            "blob area {} px {:.0} mm2 centroid {:?} tip {:?} nearest {} mm",
            b.area_px, b.area_mm2, b.centroid_px, b.tip_px, b.nearest_mm
        );
    }
    println!("{:?}", t.segment_stats());
    img.save(&args[2])?;
    Ok(())
}
