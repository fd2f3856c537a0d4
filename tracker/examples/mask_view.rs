//! Writes a frame's tracker view as a PNG: depth in grey, the hand mask in colour, the
//! measured fingertips as white crosses. `cargo run --release -p vts-tracker --example
//! mask_view -- RECORDING FRAME OUT.png [paper]`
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
    let s = t.scratch();
    let (w, h) = (m.width as usize, m.height as usize);
    let mut img = image::RgbImage::new(w as u32, h as u32);
    for y in 0..h {
        for x in 0..w {
            let z = s.filtered.row(y)[x];
            let g = if z == 0 {
                0
            } else {
                (255 - ((z as u32).saturating_sub(600) / 6).min(255)) as u8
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
    let blobs = t.detect(&rec.frame(n)?)?.to_vec();
    for b in &blobs {
        println!(
            "blob area {} px {:.0} mm2 tip {:?} nearest {} mm",
            b.area_px, b.area_mm2, b.tip_px, b.nearest_mm
        );
        let (cx, cy) = (b.tip_px[0] as i32, b.tip_px[1] as i32);
        for d in -3..=3 {
            for (x, y) in [(cx + d, cy), (cx, cy + d)] {
                if x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h {
                    img.put_pixel(x as u32, y as u32, image::Rgb([255, 255, 255]));
                }
            }
        }
    }
    println!("body {:?}", t.segment_stats());
    img.save(&args[3])?;
    Ok(())
}
