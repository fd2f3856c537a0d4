//! Reports a person opens: PNG plots of a run and an animated GIF of its depth frames.
//!
//! - `trajectories.png`: the fingertip's image x and y over time, truth / measured /
//!   filtered, per hand;
//! - `error.png`: the measured and the filtered fingertip's 3D error over time (mm);
//! - `touch.png`: the touch timeline: the truth fingertip's and the tracker's signed
//!   distance to the touch plane (mm), with the truth's and the tracker's touch downs;
//! - `overlay.gif`: the depth frames in false colour with the measured fingertip (white
//!   cross), the filter's prediction (blue square) and the pointer (a ring coloured by the
//!   touch state: grey away, yellow hover, red touch).
//!
//! Plot text needs a TrueType font: DejaVu Sans from the usual system folders, or the file
//! named by `VTS_FONT`. Without one the plots are skipped (the GIF needs none) and
//! [`write_report`] says so.

use std::path::{Path, PathBuf};

use image::codecs::gif::{GifEncoder, Repeat};
use image::{Delay, Frame, Rgba, RgbaImage};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use vts_camera::recording::Recording;
use vts_sim::{Side as TruthSide, Truth};
use vts_tracker::{EventKind, Output, TouchState};

use crate::HarnessError;

const FONT_PATHS: [&str; 4] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf",
];

/// Registers a font for plot text once; `None` when no font file is found.
pub(crate) fn font() -> Option<&'static str> {
    static FONT: std::sync::OnceLock<Option<&'static str>> = std::sync::OnceLock::new();
    *FONT.get_or_init(|| {
        let env = std::env::var("VTS_FONT").ok();
        let bytes = env
            .iter()
            .map(String::as_str)
            .chain(FONT_PATHS)
            .find_map(|p| std::fs::read(p).ok())?;
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).ok()?;
        Some("sans-serif")
    })
}

pub(crate) fn plot_err(path: &Path) -> impl Fn(String) -> HarnessError + '_ {
    move |e| HarnessError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    }
}

/// A legend key: a short line in `style`.
fn line_key(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], style)
}

/// Draws a chart's legend box.
fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    font: &str,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .label_font((font, 12))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|x| x.to_string())
}

/// A chart of time (s, from 0 to `t1`) against `y` on `area`, captioned, its mesh drawn.
fn time_chart<'a, DB: DrawingBackend + 'a>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    caption: &str,
    t1: f64,
    y: std::ops::Range<f64>,
    y_desc: Option<&str>,
    font: &'a str,
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, String> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (font, 16))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(44)
        .build_cartesian_2d(0.0..t1, y)
        .map_err(|x| x.to_string())?;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc("time (s)").label_style((font, 12));
    if let Some(d) = y_desc {
        mesh.y_desc(d);
    }
    mesh.draw().map_err(|x| x.to_string())?;
    Ok(chart)
}

fn side_name(s: TruthSide) -> &'static str {
    match s {
        TruthSide::Left => "left",
        TruthSide::Right => "right",
    }
}

/// One truth hand in one frame, and the tracked hand nearest it.
#[derive(Debug, Clone, Copy)]
struct Point {
    /// Time, s.
    t: f64,
    /// The truth fingertip, px.
    truth: [f32; 2],
    /// The measured fingertip, px.
    measured: Option<[f32; 2]>,
    /// The pointer, px.
    filtered: Option<[f32; 2]>,
    /// The measured fingertip's 3D error, mm.
    err_measured: Option<f64>,
    /// The pointer's 3D error, mm.
    err_filtered: Option<f64>,
}

type Series = Vec<Point>;

/// Which image position of a [`Point`] a line shows.
type Pick = fn(&Point) -> Option<[f32; 2]>;

/// The tracked hand nearest each truth hand's fingertip (within 40 px), per frame.
fn series(truth: &[Truth], outputs: &[Output], fps: f64) -> Vec<(TruthSide, Series)> {
    let mut out: Vec<(TruthSide, Series)> =
        vec![(TruthSide::Left, vec![]), (TruthSide::Right, vec![])];
    for (i, (t, o)) in truth.iter().zip(outputs).enumerate() {
        for h in &t.hands {
            let Some(px) = h.fingertip_px else { continue };
            if h.visible_pixels < 30 {
                continue;
            }
            let best = o
                .hands
                .iter()
                .filter(|x| x.measured.is_some())
                .map(|x| {
                    (
                        x,
                        ((x.filtered_px[0] - px[0]).hypot(x.filtered_px[1] - px[1])),
                    )
                })
                .filter(|(_, d)| *d < 40.0)
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(x, _)| x);
            let truth_mm = h.fingertip_m.map(|v| v * 1000.0);
            let err = |p: [f32; 3]| {
                ((p[0] - truth_mm[0]).powi(2)
                    + (p[1] - truth_mm[1]).powi(2)
                    + (p[2] - truth_mm[2]).powi(2))
                .sqrt() as f64
            };
            let s = match h.side {
                TruthSide::Left => 0,
                TruthSide::Right => 1,
            };
            out[s].1.push(Point {
                t: i as f64 / fps,
                truth: px,
                measured: best.and_then(|b| b.measured.map(|m| m.tip_px)),
                filtered: best.map(|b| b.filtered_px),
                err_measured: best.and_then(|b| b.measured.map(|m| err(m.tip_mm))),
                err_filtered: best.map(|b| err(b.filtered_mm)),
            });
        }
    }
    out.retain(|(_, v)| v.iter().any(|p| p.measured.is_some()));
    out
}

fn trajectories(path: &Path, s: &[(TruthSide, Series)], font: &str) -> Result<(), HarnessError> {
    let e = plot_err(path);
    let root = BitMapBackend::new(path, (1000, 320 * s.len().max(1) as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let panels = root.split_evenly((s.len().max(1), 2));
    for (k, (side, v)) in s.iter().enumerate() {
        for axis in 0..2 {
            let area = &panels[k * 2 + axis];
            let t1 = v.last().map_or(1.0, |x| x.t).max(0.1);
            let vals = v.iter().map(|x| x.truth[axis] as f64);
            let (lo, hi) = vals.fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
            let (lo, hi) = if lo < hi {
                (lo - 10.0, hi + 10.0)
            } else {
                (0.0, 320.0)
            };
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("{} hand: image {} (px)", side_name(*side), ["x", "y"][axis]),
                    (font, 16),
                )
                .margin(8)
                .x_label_area_size(28)
                .y_label_area_size(40)
                .build_cartesian_2d(0.0..t1, lo..hi)
                .map_err(|x| e(x.to_string()))?;
            chart
                .configure_mesh()
                .x_desc("time (s)")
                .label_style((font, 12))
                .draw()
                .map_err(|x| e(x.to_string()))?;
            let lines: [(&str, RGBColor, Pick); 3] = [
                ("truth", BLACK, |p| Some(p.truth)),
                ("measured", RGBColor(230, 120, 0), |p| p.measured),
                ("filtered", RGBColor(0, 110, 220), |p| p.filtered),
            ];
            for (name, colour, get) in lines {
                chart
                    .draw_series(LineSeries::new(
                        v.iter()
                            .filter_map(|x| get(x).map(|p| (x.t, p[axis] as f64))),
                        colour.stroke_width(2),
                    ))
                    .map_err(|x| e(x.to_string()))?
                    .label(name)
                    .legend(line_key(colour.stroke_width(2)));
            }
            legend(&mut chart, font).map_err(&e)?;
        }
    }
    root.present().map_err(|x| e(x.to_string()))
}

fn errors(path: &Path, s: &[(TruthSide, Series)], font: &str) -> Result<(), HarnessError> {
    let e = plot_err(path);
    let root = BitMapBackend::new(path, (1000, 360)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let t1 = s
        .iter()
        .flat_map(|(_, v)| v.last().map(|x| x.t))
        .fold(0.1, f64::max);
    let hi = s
        .iter()
        .flat_map(|(_, v)| {
            v.iter()
                .flat_map(|x| [x.err_measured, x.err_filtered])
                .flatten()
        })
        .fold(10.0, f64::max)
        .min(100.0);
    let mut chart = time_chart(
        &root,
        "fingertip error over time (mm, 3D)",
        t1,
        0.0..hi,
        Some("mm"),
        font,
    )
    .map_err(&e)?;
    for (side, v) in s {
        for (kind, colour, pick) in [
            ("measured", RGBColor(230, 120, 0), 4usize),
            ("filtered", RGBColor(0, 110, 220), 5),
        ] {
            let colour = if *side == TruthSide::Left {
                colour.mix(0.55)
            } else {
                colour.mix(1.0)
            };
            chart
                .draw_series(LineSeries::new(
                    v.iter().filter_map(|x| {
                        if pick == 4 {
                            x.err_measured
                        } else {
                            x.err_filtered
                        }
                        .map(|y| (x.t, y.min(hi)))
                    }),
                    colour.stroke_width(2),
                ))
                .map_err(|x| e(x.to_string()))?
                .label(format!("{} {kind}", side_name(*side)))
                .legend(line_key(colour.stroke_width(2)));
        }
    }
    legend(&mut chart, font).map_err(&e)?;
    root.present().map_err(|x| e(x.to_string()))
}

fn touch_timeline(
    path: &Path,
    truth: &[Truth],
    outputs: &[Output],
    fps: f64,
    font: &str,
) -> Result<(), HarnessError> {
    let e = plot_err(path);
    let root = BitMapBackend::new(path, (1000, 360)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let t1 = (truth.len() as f64 / fps).max(0.1);
    let mut chart = time_chart(
        &root,
        "touch timeline: signed distance to the touch plane (mm; below 0 = through)",
        t1,
        -60.0..200.0,
        None,
        font,
    )
    .map_err(&e)?;
    chart
        .draw_series(LineSeries::new(
            [(0.0, 0.0), (t1, 0.0)],
            RED.stroke_width(1),
        ))
        .map_err(|x| e(x.to_string()))?;
    for side in [TruthSide::Left, TruthSide::Right] {
        let pts: Vec<(f64, f64)> = truth
            .iter()
            .enumerate()
            .filter_map(|(i, t)| {
                t.hands
                    .iter()
                    .find(|h| h.side == side)
                    .and_then(|h| h.plane_distance_m.get(1))
                    .map(|d| (i as f64 / fps, (*d as f64 * 1000.0).clamp(-60.0, 200.0)))
            })
            .collect();
        chart
            .draw_series(LineSeries::new(
                pts,
                BLACK
                    .mix(if side == TruthSide::Left { 0.45 } else { 1.0 })
                    .stroke_width(2),
            ))
            .map_err(|x| e(x.to_string()))?
            .label(format!("truth, {} hand", side_name(side)))
            .legend(line_key(BLACK.stroke_width(2)));
    }
    let measured: Vec<(f64, f64)> = outputs
        .iter()
        .enumerate()
        .flat_map(|(i, o)| {
            o.hands
                .iter()
                .filter(|h| h.measured.is_some())
                .map(move |h| {
                    (
                        i as f64 / fps,
                        (h.plane_distance_mm[1] as f64).clamp(-60.0, 200.0),
                    )
                })
        })
        .collect();
    chart
        .draw_series(
            measured
                .iter()
                .map(|p| Circle::new(*p, 2, RGBColor(0, 110, 220).filled())),
        )
        .map_err(|x| e(x.to_string()))?
        .label("tracker (measured fingertip)")
        .legend(|(x, y)| Circle::new((x + 8, y), 3, RGBColor(0, 110, 220).filled()));
    let downs: Vec<(f64, f64)> = outputs
        .iter()
        .flat_map(|o| o.events.iter().filter(|ev| ev.kind == EventKind::TouchDown))
        .map(|ev| (ev.frame as f64 / fps, -40.0))
        .collect();
    chart
        .draw_series(
            downs
                .iter()
                .map(|p| TriangleMarker::new(*p, 7, RED.filled())),
        )
        .map_err(|x| e(x.to_string()))?
        .label("tracker touch down")
        .legend(|(x, y)| TriangleMarker::new((x + 8, y), 5, RED.filled()));
    legend(&mut chart, font).map_err(&e)?;
    root.present().map_err(|x| e(x.to_string()))
}

/// False colour for a depth in metres over `[near, far]`: near red, far blue, none black.
pub(crate) fn false_colour(m: Option<f32>, near: f32, far: f32) -> Rgba<u8> {
    let Some(m) = m else {
        return Rgba([0, 0, 0, 255]);
    };
    let t = ((m - near) / (far - near)).clamp(0.0, 1.0);
    let r = (255.0 * (1.0 - t).powf(0.8)) as u8;
    let g = (255.0 * (1.0 - (2.0 * t - 1.0).abs())) as u8;
    let b = (255.0 * t.powf(0.8)) as u8;
    Rgba([r, g, b, 255])
}

/// Sets a pixel when it lies inside the image.
pub(crate) fn put(img: &mut RgbaImage, x: i32, y: i32, c: Rgba<u8>) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, c);
    }
}

fn overlay(
    path: &Path,
    recording: &Path,
    outputs: &[Output],
    near: f32,
    far: f32,
) -> Result<(), HarnessError> {
    let rec = Recording::open(recording)?;
    vts_camera::output::write_whole(path, |tmp| {
        let file = std::fs::File::create(tmp).map_err(|source| HarnessError::Io {
            path: tmp.to_path_buf(),
            source,
        })?;
        let mut enc = GifEncoder::new_with_speed(std::io::BufWriter::new(file), 10);
        let gif_err = |e: image::ImageError| HarnessError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::other(e),
        };
        enc.set_repeat(Repeat::Infinite).map_err(gif_err)?;
        let delay = Delay::from_numer_denom_ms(1000, rec.meta().fps.max(1.0).round() as u32);
        for (i, o) in outputs.iter().enumerate().take(rec.len()) {
            let f = rec.frame(i)?;
            let (w, h) = (f.width(), f.height());
            let mut img = RgbaImage::from_fn(w, h, |x, y| false_colour(f.metres(x, y), near, far));
            for hand in &o.hands {
                let ring = match hand.state {
                    TouchState::Away => Rgba([170, 170, 170, 255]),
                    TouchState::Hover => Rgba([255, 230, 0, 255]),
                    TouchState::Touch => Rgba([255, 0, 0, 255]),
                };
                let [px, py] = hand.filtered_px.map(|v| v.round() as i32);
                for a in 0..48 {
                    let t = a as f32 / 48.0 * std::f32::consts::TAU;
                    for r in [6.0f32, 7.0] {
                        put(
                            &mut img,
                            px + (r * t.cos()).round() as i32,
                            py + (r * t.sin()).round() as i32,
                            ring,
                        );
                    }
                }
                let [qx, qy] = hand.predicted_px.map(|v| v.round() as i32);
                for d in -2..=2 {
                    for (x, y) in [
                        (qx + d, qy - 2),
                        (qx + d, qy + 2),
                        (qx - 2, qy + d),
                        (qx + 2, qy + d),
                    ] {
                        put(&mut img, x, y, Rgba([0, 120, 255, 255]));
                    }
                }
                if let Some(m) = hand.measured {
                    let [mx, my] = m.tip_px.map(|v| v.round() as i32);
                    for d in -3..=3 {
                        put(&mut img, mx + d, my, Rgba([255, 255, 255, 255]));
                        put(&mut img, mx, my + d, Rgba([255, 255, 255, 255]));
                    }
                }
            }
            enc.encode_frame(Frame::from_parts(img, 0, 0, delay))
                .map_err(gif_err)?;
        }
        drop(enc);
        Ok(())
    })
}

/// Writes the plots and the overlay GIF of a run into `dir`; `recording` holds its depth
/// frames. Returns the files written and, when plots were skipped, why.
pub fn write_report(
    dir: &Path,
    recording: &Path,
    truth: &[Truth],
    outputs: &[Output],
    fps: f32,
    window_m: (f32, f32),
) -> Result<(Vec<PathBuf>, Option<String>), HarnessError> {
    let mut written = vec![];
    let fps = fps.max(1.0) as f64;
    let note = match font() {
        Some(font) => {
            let s = series(truth, outputs, fps);
            for (name, result) in [
                ("trajectories.png", trajectories(&dir.join("trajectories.png"), &s, font)),
                ("error.png", errors(&dir.join("error.png"), &s, font)),
                ("touch.png", touch_timeline(&dir.join("touch.png"), truth, outputs, fps, font)),
            ] {
                result?;
                written.push(dir.join(name));
            }
            None
        }
        None => Some(format!(
            "plots skipped: no TrueType font (looked for {} and $VTS_FONT; Debian: fonts-dejavu-core)",
            FONT_PATHS[0]
        )),
    };
    overlay(
        &dir.join("overlay.gif"),
        recording,
        outputs,
        window_m.0,
        window_m.1,
    )?;
    written.push(dir.join("overlay.gif"));
    Ok((written, note))
}

/// `interaction.png`: the phone's angle in both interaction runs and the distance between
/// their box centres over time. `Ok(false)` when no font was found (nothing written).
pub fn interaction_plot(
    path: &Path,
    score: &crate::interact::InteractionScore,
    fps: f64,
) -> Result<bool, HarnessError> {
    let Some(font) = font() else {
        return Ok(false);
    };
    let e = plot_err(path);
    vts_camera::output::write_whole(path, |tmp| {
        let root = BitMapBackend::new(tmp, (1000, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let (top, bottom) = root.split_vertically(300);
        let n = score.truth.states.len().min(score.tracked.states.len());
        let t1 = (n as f64 / fps.max(1.0)).max(0.1);
        let t = |i: usize| i as f64 / fps.max(1.0);
        let angles = score
            .truth
            .states
            .iter()
            .chain(&score.tracked.states)
            .map(|s| s.phone_deg as f64);
        let (lo, hi) = angles.fold((-10.0f64, 10.0f64), |(a, b), v| (a.min(v), b.max(v)));
        let mut chart = time_chart(
            &top,
            "phone angle about its hinge (degrees)",
            t1,
            lo..hi,
            Some("degrees"),
            font,
        )
        .map_err(&e)?;
        for (name, run, colour) in [
            ("driven by the truth", &score.truth, RGBColor(40, 170, 80)),
            (
                "driven by the tracker",
                &score.tracked,
                RGBColor(240, 130, 0),
            ),
        ] {
            chart
                .draw_series(LineSeries::new(
                    run.states
                        .iter()
                        .enumerate()
                        .map(|(i, s)| (t(i), s.phone_deg as f64)),
                    colour.stroke_width(2),
                ))
                .map_err(|x| e(x.to_string()))?
                .label(name)
                .legend(line_key(colour.stroke_width(2)));
        }
        legend(&mut chart, font).map_err(&e)?;
        let dist: Vec<f64> = score
            .truth
            .states
            .iter()
            .zip(&score.tracked.states)
            .map(|(a, b)| {
                let d = (0..3)
                    .map(|k| (a.box_m[k] - b.box_m[k]).powi(2))
                    .sum::<f32>();
                d.sqrt() as f64 * 1000.0
            })
            .collect();
        let hi = dist.iter().copied().fold(10.0, f64::max);
        let mut chart = time_chart(
            &bottom,
            "box centre, tracker- against truth-driven run (mm)",
            t1,
            0.0..hi,
            Some("mm"),
            font,
        )
        .map_err(&e)?;
        chart
            .draw_series(LineSeries::new(
                dist.iter().enumerate().map(|(i, &d)| (t(i), d)),
                RGBColor(0, 110, 220).stroke_width(2),
            ))
            .map_err(|x| e(x.to_string()))?;
        root.present().map_err(|x| e(x.to_string()))?;
        Ok::<(), HarnessError>(())
    })?;
    Ok(true)
}
