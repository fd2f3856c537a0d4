//! Fast paths against their definitions, and the whole pipeline against arbitrary input.

mod common;

use proptest::prelude::*;
use vts_camera::{DepthEncoding, DepthFrame, DepthKind, DepthSamples, DepthWindow, Intrinsics};
use vts_tracker::depth::Decoder;
use vts_tracker::geometry::PixelRays;
use vts_tracker::image::{DepthImage, Image};
use vts_tracker::keying::{Key, KeyStats, Roi};
use vts_tracker::label::{label_bfs, Labeller};
use vts_tracker::median::{median_naive, Median, MedianSize};
use vts_tracker::segment::SegmentMethod;
use vts_tracker::{Tracker, TrackerConfig, TrackerError};

/// A depth image: mostly a few depth levels with holes, like keyed depth.
fn depth_image() -> impl Strategy<Value = DepthImage> {
    depth_image_up_to(70, 40)
}

/// Images of up to `max_w` × `max_h` samples, a random share of them 0.
fn depth_image_up_to(max_w: usize, max_h: usize) -> impl Strategy<Value = DepthImage> {
    (1usize..max_w, 1usize..max_h, 0u32..100).prop_flat_map(|(w, h, holes)| {
        proptest::collection::vec((0u32..100, 500u16..3000), w * h).prop_map(move |px| {
            let data = px
                .into_iter()
                .map(|(r, z)| if r < holes { 0 } else { z })
                .collect();
            Image::from_vec(w, h, data).expect("size")
        })
    })
}

proptest! {
    #[test]
    fn the_fast_median_equals_its_definition(img in depth_image(), near in 400u16..1500, span in 100u16..3000, roi: Option<(u8, u8, u8, u8)>) {
        let (w, h) = (img.width(), img.height());
        let key = Key {
            near_mm: near,
            far_mm: near.saturating_add(span),
            roi: roi.map(|(x, y, rw, rh)| Roi { x: x as u32 % 80, y: y as u32 % 50, width: rw as u32, height: rh as u32 }),
        };
        let mut keyed = DepthImage::new(w, h);
        let mut stats = KeyStats::default();
        key.apply(&img, &mut keyed, &mut stats).expect("key");
        let mut m = Median::default();
        for size in [MedianSize::M3, MedianSize::M5, MedianSize::Off] {
            let mut want = DepthImage::new(w, h);
            median_naive(&keyed, size, &mut want).expect("naive");
            let mut got = DepthImage::new(w, h);
            m.apply(&keyed, &stats, size, &mut got).expect("fast");
            prop_assert_eq!(got.data(), want.data(), "{:?} fast path", size);
            m.apply_portable(&keyed, &stats, size, &mut got).expect("portable");
            prop_assert_eq!(got.data(), want.data(), "{:?} portable path", size);
        }
    }

    #[test]
    // Rows up to 300 samples: the ends are looked for 64 and then 16 samples at a time.
    fn keying_keeps_exactly_the_window_and_its_spans_are_tight(img in depth_image_up_to(300, 12), near in 400u16..1500, span in 100u16..3000) {
        let key = Key { near_mm: near, far_mm: near + span, roi: None };
        let mut keyed = DepthImage::new(img.width(), img.height());
        let mut stats = KeyStats::default();
        key.apply(&img, &mut keyed, &mut stats).expect("key");
        let mut in_place = img.clone();
        let mut stats2 = KeyStats::default();
        key.apply_in_place(&mut in_place, &mut stats2);
        prop_assert_eq!(in_place.data(), keyed.data());
        prop_assert_eq!(&stats2.spans, &stats.spans);
        for y in 0..img.height() {
            let kept: Vec<usize> = (0..img.width()).filter(|&x| keyed.row(y)[x] != 0).collect();
            for x in 0..img.width() {
                let z = img.row(y)[x];
                let want = if z >= near && z <= near + span { z } else { 0 };
                prop_assert_eq!(keyed.row(y)[x], want);
            }
            let want = kept.first().map(|&f| (f as u32, *kept.last().unwrap_or(&f) as u32));
            prop_assert_eq!(stats.spans[y], want);
        }
    }

    #[test]
    fn the_run_labeller_equals_grassfire(w in 1usize..60, h in 1usize..40, density in 0u32..100, values in 1u8..4, seed: u64) {
        let mut s = seed | 1;
        let data: Vec<u8> = (0..w * h).map(|_| {
            s ^= s << 13; s ^= s >> 7; s ^= s << 17;
            if (s % 100) < density as u64 { 1 + (s >> 20) as u8 % values } else { 0 }
        }).collect();
        let mask = Image::from_vec(w, h, data).expect("size");
        let (want, n) = label_bfs(&mask);
        let mut lab = Labeller::default();
        // Twice, so the second call's clearing of the first call's runs is checked too.
        lab.label(&Image::from_vec(w, h, vec![1; w * h]).expect("size"));
        let comps = lab.label(&mask).to_vec();
        prop_assert_eq!(lab.labels().data(), want.data());
        prop_assert_eq!(comps.len(), n);
        for (i, c) in comps.iter().enumerate() {
            let (mut a, mut sx, mut sy, mut sxx, mut syy, mut sxy) = (0u32, 0f64, 0f64, 0f64, 0f64, 0f64);
            for y in 0..h {
                for x in 0..w {
                    if want.row(y)[x] == i as u32 + 1 {
                        let (xf, yf) = (x as f64, y as f64);
                        a += 1; sx += xf; sy += yf; sxx += xf * xf; syy += yf * yf; sxy += xf * yf;
                    }
                }
            }
            prop_assert_eq!(c.area, a);
            for (got, want) in [(c.sx, sx), (c.sy, sy), (c.sxx, sxx), (c.syy, syy), (c.sxy, sxy)] {
                prop_assert!((got - want).abs() < 1e-6 * want.abs().max(1.0), "{} vs {}", got, want);
            }
        }
    }

    #[test]
    fn decoding_follows_the_camera_contract(w in 1u32..40, h in 1u32..30, codes in proptest::collection::vec(any::<u16>(), 1200), radial: bool, eight_bit: bool, unit in prop_oneof![Just(0.001f64), Just(0.000125), Just(0.0002)]) {
        let n = (w * h) as usize;
        let kind = if radial { DepthKind::Radial } else { DepthKind::Z };
        let (enc, samples) = if eight_bit {
            (DepthEncoding::Codes8 { window: DepthWindow { near_m: 0.7, far_m: 3.0 } },
             DepthSamples::Codes8(codes[..n].iter().map(|&c| c as u8).collect()))
        } else {
            (DepthEncoding::Unit16 { unit_m: unit }, DepthSamples::Unit16(codes[..n].to_vec()))
        };
        let frame = DepthFrame::from_samples(w, h, enc, kind, samples).expect("frame");
        let k = Intrinsics::from_hfov(w, h, 60.0);
        let mut rays = PixelRays::default();
        rays.prepare(&k, w as usize, h as usize);
        let mut out = DepthImage::default();
        Decoder.decode(&frame, &rays, &mut out);
        for y in 0..h {
            for x in 0..w {
                let got = out.row(y as usize)[x as usize];
                match frame.metres(x, y) {
                    None => prop_assert_eq!(got, 0),
                    Some(m) => {
                        let z = if radial { k.radial_to_z(x as f32, y as f32, m) } else { m };
                        // Under half a millimetre still counts as a sample: 1 mm.
                        let want = (z * 1000.0).clamp(1.0, 32767.0);
                        prop_assert!(got >= 1, "a sample must stay a sample");
                        prop_assert!((got as f32 - want).abs() <= 0.5 + 1e-3 * want.max(1.0), "{} mm vs {} mm", got, want);
                    }
                }
            }
        }
    }

    #[test]
    fn any_frame_is_processed_without_panic(w in 1u32..90, h in 1u32..70, fill in 0u8..4, seed: u64, x_depth: bool, hands in 1usize..4) {
        let mut s = seed | 1;
        let n = (w * h) as usize;
        let v: Vec<u16> = (0..n).map(|_| {
            s ^= s << 13; s ^= s >> 7; s ^= s << 17;
            match fill { 0 => 0, 1 => u16::MAX, 2 => (s % 3000) as u16, _ => if s % 5 == 0 { 0 } else { 500 + (s % 1200) as u16 } }
        }).collect();
        let frame = DepthFrame::from_samples(w, h, common::MM, DepthKind::Z, DepthSamples::Unit16(v)).expect("frame");
        let cfg = TrackerConfig {
            max_hands: hands,
            segmentation: if x_depth { SegmentMethod::XDepth } else { SegmentMethod::DepthStep },
            ..TrackerConfig::default()
        };
        let mut t = Tracker::new(cfg, common::intrinsics(w, h), w, h).expect("tracker");
        for _ in 0..3 {
            let out = t.process(&frame).expect("process");
            prop_assert!(out.hands.len() <= hands);
            for hand in &out.hands {
                if let Some(m) = &hand.measured {
                    for p in [m.tip_px, m.centroid_px] {
                        prop_assert!(p[0] >= 0.0 && p[0] <= (w - 1) as f32 && p[1] >= 0.0 && p[1] <= (h - 1) as f32, "{:?} outside {}x{}", p, w, h);
                    }
                }
            }
        }
        let other = DepthFrame::new_invalid(w + 1, h, common::MM, DepthKind::Z).expect("frame");
        let is_size_error = matches!(t.process(&other), Err(TrackerError::FrameSize { .. }));
        prop_assert!(is_size_error);
    }
}
