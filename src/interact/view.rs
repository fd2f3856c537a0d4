//! `interaction.gif`: each frame's depth in false colour beside a top view of the world,
//! the truth-driven run in green and the tracker-driven run in orange (table grey; the
//! phone a line through its hinge; the box a square, darker once off the table; each hand
//! a ring).

use std::path::Path;

use glam::{Quat, Vec3};
use image::codecs::gif::{GifEncoder, Repeat};
use image::{Delay, Frame, Rgba, RgbaImage};
use vts_camera::recording::Recording;

use super::{InteractionScore, Layout, WorldState};
use crate::report::put;
use crate::HarnessError;

const VIEW: u32 = 240;
/// Top-view scale, pixels per metre.
const SCALE: f32 = 220.0;
const TRUTH: Rgba<u8> = Rgba([40, 200, 90, 255]);
const TRACKED: Rgba<u8> = Rgba([255, 140, 0, 255]);

/// World (x, z) to top-view pixels in the panel starting at column `x0`: user at the
/// bottom, the scene away from the user at the top.
fn to_px(x0: u32, p: Vec3) -> (f32, f32) {
    (
        x0 as f32 + VIEW as f32 / 2.0 + p.x * SCALE,
        VIEW as f32 / 2.0 + p.z * SCALE,
    )
}

fn line(img: &mut RgbaImage, a: (f32, f32), b: (f32, f32), c: Rgba<u8>) {
    let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as i32).max(1);
    for k in 0..=n {
        let f = k as f32 / n as f32;
        put(
            img,
            (a.0 + (b.0 - a.0) * f).round() as i32,
            (a.1 + (b.1 - a.1) * f).round() as i32,
            c,
        );
    }
}

fn draw_state(img: &mut RgbaImage, x0: u32, layout: &Layout, s: &WorldState, c: Rgba<u8>) {
    // Phone: its width, turned by its angle about the vertical hinge.
    let hinge = Vec3::new(layout.phone_at_m[0], 0.0, layout.phone_at_m[1]);
    let half = Quat::from_rotation_y(s.phone_deg.to_radians())
        * Vec3::new(0.0, 0.0, layout.phone_half_m[2]);
    line(img, to_px(x0, hinge - half), to_px(x0, hinge + half), c);
    // Box: its four top corners, darker once it has left the table top.
    let q = Quat::from_xyzw(s.box_rot[0], s.box_rot[1], s.box_rot[2], s.box_rot[3]);
    let centre = Vec3::from(s.box_m);
    let b = layout.box_half_m;
    let colour = if centre.y < 0.0 {
        Rgba([c[0] / 2, c[1] / 2, c[2] / 2, 255])
    } else {
        c
    };
    let corners = [(-b, -b), (b, -b), (b, b), (-b, b)]
        .map(|(x, z)| to_px(x0, centre + q * Vec3::new(x, 0.0, z)));
    for k in 0..4 {
        line(img, corners[k], corners[(k + 1) % 4], colour);
    }
    // Hands: rings of the sphere's radius.
    for h in s.hands_m {
        let (cx, cy) = to_px(x0, Vec3::from(h));
        let r = layout.hand_radius_m * SCALE;
        for a in 0..40 {
            let t = a as f32 / 40.0 * std::f32::consts::TAU;
            put(
                img,
                (cx + r * t.cos()).round() as i32,
                (cy + r * t.sin()).round() as i32,
                c,
            );
        }
    }
}

/// Writes the animation to `path` (whole or not at all) from the recording's frames and the
/// two runs.
pub fn write_gif(
    path: &Path,
    recording: &Path,
    layout: &Layout,
    score: &InteractionScore,
    window_m: (f32, f32),
) -> Result<(), HarnessError> {
    let rec = Recording::open(recording)?;
    let (w, h) = (rec.meta().width, rec.meta().height);
    let gif_err = |e: image::ImageError| HarnessError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    };
    vts_camera::output::write_whole(path, |tmp| {
        let file = std::fs::File::create(tmp).map_err(|source| HarnessError::Io {
            path: tmp.to_path_buf(),
            source,
        })?;
        let mut enc = GifEncoder::new_with_speed(std::io::BufWriter::new(file), 10);
        enc.set_repeat(Repeat::Infinite).map_err(gif_err)?;
        let delay = Delay::from_numer_denom_ms(1000, rec.meta().fps.max(1.0).round() as u32);
        let n = rec
            .len()
            .min(score.truth.states.len())
            .min(score.tracked.states.len());
        let (near, far) = window_m;
        for i in 0..n {
            let f = rec.frame(i)?;
            let mut img = RgbaImage::from_pixel(w + VIEW, h.max(VIEW), Rgba([20, 20, 20, 255]));
            for y in 0..h {
                for x in 0..w {
                    img.put_pixel(x, y, crate::report::false_colour(f.metres(x, y), near, far));
                }
            }
            let [tx, tz] = layout.table_half_m;
            let (a, b) = (
                to_px(w, Vec3::new(-tx, 0.0, -tz)),
                to_px(w, Vec3::new(tx, 0.0, tz)),
            );
            for y in a.1.round() as i32..=b.1.round() as i32 {
                for x in a.0.round() as i32..=b.0.round() as i32 {
                    put(&mut img, x, y, Rgba([70, 70, 70, 255]));
                }
            }
            draw_state(&mut img, w, layout, &score.truth.states[i], TRUTH);
            draw_state(&mut img, w, layout, &score.tracked.states[i], TRACKED);
            enc.encode_frame(Frame::from_parts(img, 0, 0, delay))
                .map_err(gif_err)?;
        }
        Ok(())
    })
}
