//! The realism report's picture: the real and the simulated frame side by side (grey by
//! depth over 0–4 m, nearer brighter; no depth red), and under them, per depth band of
//! [`super::stats`], a pair of bars: the invalid fraction of the real frame (blue, left)
//! and of the simulated one (orange, right), full height 100 %.

use std::path::Path;

use image::{Rgb, RgbImage};
use vts_camera::output::{write_output_file, Replace};
use vts_camera::DepthFrame;

use super::stats::{FrameStats, DEPTH_BANDS};
use crate::HarnessError;

const FAR_M: f32 = 4.0;
const NO_DEPTH: Rgb<u8> = Rgb([220, 30, 30]);
const REAL: Rgb<u8> = Rgb([40, 90, 200]);
const SIM: Rgb<u8> = Rgb([235, 140, 30]);
const CHART_H: u32 = 120;

fn paint_frame(img: &mut RgbImage, frame: &DepthFrame, x0: u32) {
    for y in 0..frame.height() {
        for x in 0..frame.width() {
            let c = match frame.metres(x, y) {
                Some(d) => {
                    let v = (255.0 * (1.0 - (d / FAR_M).clamp(0.0, 1.0))) as u8;
                    Rgb([v, v, v])
                }
                None => NO_DEPTH,
            };
            img.put_pixel(x0 + x, y, c);
        }
    }
}

fn bar(img: &mut RgbImage, x0: u32, width: u32, fraction: f64, colour: Rgb<u8>) {
    let (w, h) = img.dimensions();
    let height = (fraction.clamp(0.0, 1.0) * (CHART_H - 10) as f64) as u32;
    for y in h - height..h {
        for x in x0..(x0 + width).min(w) {
            img.put_pixel(x, y, colour);
        }
    }
}

/// The picture, as an image.
pub fn render(real: &DepthFrame, sim: &DepthFrame, rs: &FrameStats, ss: &FrameStats) -> RgbImage {
    let gap = 8;
    let width = real.width() + gap + sim.width();
    let height = real.height().max(sim.height()) + CHART_H;
    let mut img = RgbImage::from_pixel(width, height, Rgb([255, 255, 255]));
    paint_frame(&mut img, real, 0);
    paint_frame(&mut img, sim, real.width() + gap);
    let slot = width / (DEPTH_BANDS as u32 + 1);
    for k in 0..=DEPTH_BANDS {
        let x0 = k as u32 * slot + slot / 6;
        let w = slot / 3;
        let f = |s: &FrameStats| s.invalid_by_depth[k].fraction().unwrap_or(0.0);
        bar(&mut img, x0, w, f(rs), REAL);
        bar(&mut img, x0 + w, w, f(ss), SIM);
    }
    img
}

/// Writes the picture to `path` (PNG), whole or not at all; an existing file is replaced
/// only under `replace` = [`Replace::Any`] (a PNG does not say who wrote it).
pub fn write(
    path: &Path,
    replace: Replace,
    real: &DepthFrame,
    sim: &DepthFrame,
    rs: &FrameStats,
    ss: &FrameStats,
) -> Result<(), HarnessError> {
    let img = render(real, sim, rs, ss);
    write_output_file(
        path,
        replace,
        |_| false,
        |tmp| {
            img.save_with_format(tmp, image::ImageFormat::Png)
                .map_err(|e| HarnessError::Output {
                    output: path.display().to_string(),
                    message: format!("cannot write the PNG: {e}"),
                })
        },
    )
}
