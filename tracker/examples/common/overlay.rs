//! The tracker's view of its last frame as a picture, shared by the debug examples: the
//! filtered depth in grey (nearer brighter, from `near_mm`, `mm_per_level` per grey level),
//! the hand mask in colour (region 1 orange, 2 blue, more green), the measured fingertips as
//! white crosses; the blobs are printed.

use vts_tracker::moments::Blob;
use vts_tracker::Tracker;

pub fn draw(t: &Tracker, blobs: &[Blob], near_mm: u32, mm_per_level: u32) -> image::RgbImage {
    let s = t.scratch();
    let (w, h) = (s.filtered.width(), s.filtered.height());
    let mut img = image::RgbImage::new(w as u32, h as u32);
    for y in 0..h {
        for x in 0..w {
            let z = s.filtered.row(y)[x];
            let g = if z == 0 {
                0
            } else {
                (255 - ((z as u32).saturating_sub(near_mm) / mm_per_level).min(255)) as u8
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
    for b in blobs {
        println!(
            "blob area {} px {:.0} mm2 centroid {:?} tip {:?} nearest {} mm",
            b.area_px, b.area_mm2, b.centroid_px, b.tip_px, b.nearest_mm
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
    println!("{:?}", t.segment_stats());
    img
}
