//! The real frames (`../shared/realdata`) as other cameras and other rooms would show them:
//! mirrored (the user's other hand, the room the other way round), at half the resolution
//! (a coarser camera: the hand a quarter of the pixels), with 3 % of the pixels dropped at
//! random (a noisier camera's speckle) and with a fifth of the image cut off on the right
//! (a narrower view). The default tracker must still find exactly the annotated hands, with
//! no false hand and no touch, on every one: what it does on the real frames must not rest
//! on where in the image, at what scale or how cleanly they happen to be. The annotations
//! and intrinsics are changed with the pixels. Under CI a missing folder fails; elsewhere
//! the test says on the terminal that it skipped.

mod common;

use vts::real::{AnnotatedFrame, LoadedCase};
use vts_camera::{DepthFrame, DepthSamples, Intrinsics};
use vts_tracker::TrackerConfig;

/// A frame's depth and amplitude as plain 16-bit images (the real cases are 16-bit PNGs).
fn planes(f: &DepthFrame) -> (Vec<u16>, Option<Vec<u16>>) {
    let depth = match f.samples() {
        DepthSamples::Unit16(v) => v.clone(),
        DepthSamples::Codes8(v) => v.iter().map(|&c| c as u16).collect(),
    };
    (depth, f.amplitude().map(<[u16]>::to_vec))
}

/// `f` with its pixels rebuilt at `w × h`: pixel (x, y) takes the source pixel at index
/// `pick(x, y)` (its depth and amplitude), and its depth becomes "no measurement" where
/// `keep(x, y)` is false.
fn remap(
    f: &DepthFrame,
    w: u32,
    h: u32,
    pick: impl Fn(u32, u32) -> usize,
    keep: impl Fn(u32, u32) -> bool,
) -> DepthFrame {
    let (depth, amp) = planes(f);
    let mut d = Vec::with_capacity((w * h) as usize);
    let mut a = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let i = pick(x, y);
            d.push(if keep(x, y) { depth[i] } else { 0 });
            if let Some(amp) = &amp {
                a.push(amp[i]);
            }
        }
    }
    let samples = match f.samples() {
        DepthSamples::Unit16(_) => DepthSamples::Unit16(d),
        DepthSamples::Codes8(_) => DepthSamples::Codes8(d.iter().map(|&v| v as u8).collect()),
    };
    let mut out = DepthFrame::from_samples(w, h, f.encoding(), f.kind(), samples).expect("frame");
    out.sequence = f.sequence;
    out.timestamp_s = f.timestamp_s;
    if amp.is_some() {
        out.set_amplitude(Some(a)).expect("amplitude");
    }
    out
}

/// One way of changing a case: its frames, intrinsics and boxes.
struct Variant {
    name: &'static str,
    frames: Vec<DepthFrame>,
    intrinsics: Intrinsics,
    annotated: Vec<AnnotatedFrame>,
}

fn with_boxes(c: &LoadedCase, map: impl Fn([f32; 4]) -> [f32; 4]) -> Vec<AnnotatedFrame> {
    c.frames
        .iter()
        .map(|a| AnnotatedFrame {
            files: a.files.clone(),
            boxes: a.boxes.iter().map(|&b| map(b)).collect(),
        })
        .collect()
}

fn variants(c: &LoadedCase) -> Vec<Variant> {
    let frames = c.read_frames().expect("frames");
    let (w, h) = (frames[0].width(), frames[0].height());
    let k = c.import.intrinsics;
    let mut out = Vec::new();

    let mut mirrored = k;
    mirrored.cx = (w - 1) as f32 - k.cx;
    mirrored.distortion.p2 = -k.distortion.p2;
    out.push(Variant {
        name: "mirrored",
        frames: frames
            .iter()
            .map(|f| remap(f, w, h, |x, y| (y * w + (w - 1 - x)) as usize, |_, _| true))
            .collect(),
        intrinsics: mirrored,
        // Column x goes to w − 1 − x, as cx does.
        annotated: with_boxes(c, |b| [(w - 1) as f32 - b[0] - b[2], b[1], b[2], b[3]]),
    });

    // Every other pixel of every other row: pixel (x, y) is the old (2x, 2y), so a point's
    // column is half the old one and fx, fy, cx, cy halve.
    let mut half = k;
    (half.fx, half.fy) = (k.fx / 2.0, k.fy / 2.0);
    (half.cx, half.cy) = (k.cx / 2.0, k.cy / 2.0);
    out.push(Variant {
        name: "half resolution",
        frames: frames
            .iter()
            .map(|f| {
                remap(
                    f,
                    w / 2,
                    h / 2,
                    |x, y| (2 * y * w + 2 * x) as usize,
                    |_, _| true,
                )
            })
            .collect(),
        intrinsics: half,
        annotated: with_boxes(c, |b| b.map(|v| v / 2.0)),
    });

    // 3 % of the pixels lose their depth, drawn by a fixed hash of the pixel.
    let dropped = |x: u32, y: u32| {
        let mut z = (u64::from(y) << 32 | u64::from(x)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 29)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        (z >> 40) % 100 < 3
    };
    out.push(Variant {
        name: "3 % speckle",
        frames: frames
            .iter()
            .map(|f| remap(f, w, h, |x, y| (y * w + x) as usize, |x, y| !dropped(x, y)))
            .collect(),
        intrinsics: k,
        annotated: with_boxes(c, |b| b),
    });

    // The right fifth cut off, where no annotated hand is.
    let w_cut = w * 4 / 5;
    let inside = c
        .frames
        .iter()
        .all(|a| a.boxes.iter().all(|b| b[0] + b[2] <= w_cut as f32));
    if inside {
        out.push(Variant {
            name: "right fifth cut off",
            frames: frames
                .iter()
                .map(|f| remap(f, w_cut, h, |x, y| (y * w + x) as usize, |_, _| true))
                .collect(),
            intrinsics: k,
            annotated: with_boxes(c, |b| b),
        });
    }
    out
}

#[test]
fn the_real_frames_mirrored_coarser_speckled_or_cut_still_give_exactly_their_hands() {
    let mut failed = Vec::new();
    for c in common::real_cases() {
        let cfg = c
            .case
            .tracker_config(&TrackerConfig::default())
            .expect("cfg");
        for v in variants(&c) {
            let score = c
                .score_frames(cfg, &v.frames, v.intrinsics, &v.annotated)
                .expect("score");
            for f in &score.frames {
                eprintln!(
                    "{} {} {}: {} annotated, {} found, {} false, centroids {:?}",
                    score.name, v.name, f.frame, f.annotated, f.found, f.false_hands, f.centroids
                );
            }
            if !score.passed() {
                failed.push(format!("{} {}", score.name, v.name));
            }
        }
    }
    assert!(
        failed.is_empty(),
        "not exactly the annotated hands: {failed:?}"
    );
}
