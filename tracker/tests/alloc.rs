//! Once warm, `Tracker::process` allocates nothing: a counting allocator over 220 frames of
//! two drawn hands that move, push through the touch plane, vanish and come back, for
//! every filter × segmentation × median.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use common::{drawn_frame, DrawnHand};
use vts_tracker::filter::{FilterConfig, ImmConfig, KalmanConfig, OneEuroConfig};
use vts_tracker::median::MedianSize;
use vts_tracker::segment::SegmentMethod;
use vts_tracker::{EventKind, Tracker, TrackerConfig};

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; only counts calls made on a counting thread.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        // SAFETY: the caller upholds `GlobalAlloc::alloc`'s contract.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System.alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        // SAFETY: the caller upholds `GlobalAlloc::realloc`'s contract.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

fn frames() -> Vec<vts_camera::DepthFrame> {
    (0..260u64)
        .map(|i| {
            let t = i as f32 / 30.0;
            // The right hand (image left) pushes through the touch plane every 2 s.
            let push = (t * std::f32::consts::PI).sin().max(0.0);
            let a = DrawnHand {
                x: 110.0 + 20.0 * (t * 1.3).sin(),
                y: 120.0 + 10.0 * (t * 0.7).cos(),
                r_px: 14.0,
                z_mm: 1010.0 - 90.0 * push,
                dome_mm: 40.0,
            };
            let b = DrawnHand {
                x: 210.0 - 15.0 * (t * 0.9).sin(),
                y: 125.0,
                r_px: 13.0,
                z_mm: 1000.0,
                dome_mm: 40.0,
            };
            // The left hand leaves for 20 frames (longer than a track coasts: it retires and
            // comes back as a new one), then for 6 (it coasts and is re-acquired).
            let hands: Vec<DrawnHand> = if (60..80).contains(&i) || (150..156).contains(&i) {
                vec![a]
            } else {
                vec![a, b]
            };
            drawn_frame(320, 240, 1400.0, &hands, i)
        })
        .collect()
}

const KINDS: [EventKind; 7] = [
    EventKind::Entered,
    EventKind::Left,
    EventKind::HoverMove,
    EventKind::TouchDown,
    EventKind::TouchMove,
    EventKind::TouchUp,
    EventKind::Click,
];

#[test]
fn a_warm_tracker_allocates_nothing() {
    let frames = frames();
    let filters = [
        FilterConfig::None,
        FilterConfig::Kalman(KalmanConfig::default()),
        FilterConfig::OneEuro(OneEuroConfig::default()),
        FilterConfig::Imm(ImmConfig::default()),
    ];
    for filter in filters {
        for segmentation in [SegmentMethod::DepthStep, SegmentMethod::XDepth] {
            for median in [MedianSize::Off, MedianSize::M3, MedianSize::M5] {
                let cfg = TrackerConfig {
                    filter,
                    segmentation,
                    median,
                    ..TrackerConfig::default()
                };
                let mut t =
                    Tracker::new(cfg, common::intrinsics(320, 240), 320, 240).expect("tracker");
                let mut seen = [false; KINDS.len()];
                for f in &frames[..40] {
                    t.process(f).expect("warm");
                }
                COUNT.with(|c| c.set(0));
                COUNTING.with(|c| c.set(true));
                let mut hands = 0;
                for f in &frames[40..] {
                    let out = t.process(f).expect("process");
                    hands += out.hands.len();
                    for e in &out.events {
                        if let Some(k) = KINDS.iter().position(|&k| k == e.kind) {
                            seen[k] = true;
                        }
                    }
                }
                COUNTING.with(|c| c.set(false));
                let n = COUNT.with(|c| c.get());
                let what = format!("{filter:?} {segmentation:?} {median:?}");
                assert_eq!(n, 0, "{what}: {n} allocations over 220 warm frames");
                // The frames exercised the whole machine.
                assert!(hands > 300, "{what}: {hands} hand-frames");
                for (k, seen) in KINDS.iter().zip(seen) {
                    assert!(seen, "{what}: no {k:?} event");
                }
            }
        }
    }
}
