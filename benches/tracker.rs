//! The tracker on simulated Zcam frames: the whole pipeline and each stage alone.
//!
//! The frame is `scenarios/two-hands.toml` at t = 1.5 s (both hands between the planes),
//! rendered by the physical sensor model at 320×240 and again at 640×480 (the same camera
//! at twice the resolution). References in the same run: the plain per-pixel median and the
//! breadth-first labeller. `pipeline_far_hover_320x240` is `scenarios/far-hover.toml` at
//! t = 2 s, a hand hovering 2.2 m away with its finger pointing sideways, where the
//! fingertip the median erased is read again on the raw depth ([`vts_tracker::raw_tip`]).

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use vts::scenario::Scenario;
use vts::settings::with_planes;
use vts_camera::DepthFrame;
use vts_sim::Simulator;
use vts_tracker::image::{DepthImage, Image};
use vts_tracker::keying::{Key, KeyStats};
use vts_tracker::label::{label_bfs, Labeller};
use vts_tracker::median::{median_naive, Median, MedianSize};
use vts_tracker::noise::DepthNoise;
use vts_tracker::reflectivity::Reflectivity;
use vts_tracker::segment::{DepthStep, XDepth};
use vts_tracker::{Tracker, TrackerConfig};

const SCENARIO: &str = include_str!("../scenarios/two-hands.toml");
const FAR_HOVER: &str = include_str!("../scenarios/far-hover.toml");

fn frame(scale: u32) -> (DepthFrame, vts_camera::Intrinsics, Scenario) {
    frame_of((SCENARIO, "two-hands.toml"), scale, 45)
}

/// Frame `index` of a scenario (its text and name), the camera `scale` times its size.
fn frame_of(
    (text, name): (&str, &str),
    scale: u32,
    index: u64,
) -> (DepthFrame, vts_camera::Intrinsics, Scenario) {
    let sc = Scenario::parse(text, name).expect("scenario");
    let mut cfg = sc.sim_config(1).expect("config");
    if scale != 1 {
        let p = &mut cfg.profile;
        p.width *= scale;
        p.height *= scale;
        p.intrinsics = p.intrinsics.scaled(scale as f32);
    }
    let k = cfg.profile.intrinsics;
    let mut sim = Simulator::new(cfg).expect("sim");
    let (f, _) = sim.render(index).expect("render");
    (f, k, sc)
}

/// The whole pipeline on a far hand: the fingertip read again on the raw depth.
fn bench_far(c: &mut Criterion) {
    let (f, k, sc) = frame_of((FAR_HOVER, "far-hover.toml"), 1, 60);
    let (w, h) = (f.width(), f.height());
    let cfg = with_planes(&TrackerConfig::default(), &sc.planes());
    let mut t = Tracker::new(cfg, k, w, h).expect("tracker");
    t.process(&f).expect("process");
    let hands = t.process(&f).expect("process").hands.len();
    assert_eq!(hands, 1, "the far benchmark frame must show its hand");
    c.bench_function(&format!("pipeline_far_hover_{w}x{h}"), |b| {
        b.iter(|| black_box(t.process(black_box(&f)).expect("process").hands.len()))
    });
}

fn bench(c: &mut Criterion) {
    for scale in [1u32, 2] {
        let (f, k, sc) = frame(scale);
        let (w, h) = (f.width(), f.height());
        let tag = format!("{w}x{h}");
        let default = with_planes(&TrackerConfig::default(), &sc.planes());
        let paper = with_planes(&TrackerConfig::paper(), &sc.planes());
        for (name, cfg) in [("default", default), ("paper", paper)] {
            let mut t = Tracker::new(cfg, k, w, h).expect("tracker");
            // Twice: a new track is reported once it is confirmed, on its second frame.
            t.process(&f).expect("process");
            let hands = t.process(&f).expect("process").hands.len();
            assert_eq!(
                hands, 2,
                "{tag} {name}: the benchmark frame must show two hands"
            );
            c.bench_function(&format!("pipeline_{name}_{tag}"), |b| {
                b.iter(|| black_box(t.process(black_box(&f)).expect("process").hands.len()))
            });
        }
        if scale != 1 {
            continue;
        }
        // Stages alone, on the scratch images of one default run.
        let cfg = with_planes(&TrackerConfig::default(), &sc.planes());
        let mut t = Tracker::new(cfg, k, w, h).expect("tracker");
        t.process(&f).expect("process");
        let s = t.scratch().clone();
        let (ws, hs) = (w as usize, h as usize);
        c.bench_function("stage_detect_all_image_stages", |b| {
            b.iter(|| black_box(t.detect(black_box(&f)).expect("detect").len()))
        });
        let rays = {
            let mut r = vts_tracker::geometry::PixelRays::default();
            r.prepare(&k, ws, hs);
            r
        };
        let mut decoded = DepthImage::new(ws, hs);
        c.bench_function("stage_decode", |b| {
            b.iter(|| vts_tracker::depth::Decoder.decode(black_box(&f), &rays, &mut decoded))
        });
        let (near, far) = cfg.key_window_mm();
        let key = Key {
            near_mm: near as u16,
            far_mm: far as u16,
            roi: None,
        };
        let mut keyed = DepthImage::new(ws, hs);
        let mut stats = KeyStats::default();
        c.bench_function("stage_keying", |b| {
            b.iter(|| {
                key.apply(black_box(&decoded), &mut keyed, &mut stats)
                    .expect("key")
            })
        });
        let mut med = Median::default();
        let mut out = DepthImage::new(ws, hs);
        for (name, size) in [("3x3", MedianSize::M3), ("5x5", MedianSize::M5)] {
            c.bench_function(&format!("stage_median_{name}"), |b| {
                b.iter(|| {
                    med.apply(black_box(&s.keyed), &s.key, size, &mut out)
                        .expect("median")
                })
            });
        }
        c.bench_function("reference_median_3x3_naive", |b| {
            b.iter(|| median_naive(black_box(&s.keyed), MedianSize::M3, &mut out).expect("median"))
        });
        let mut mask = Image::<u8>::new(ws, hs);
        let mut ds = DepthStep::default();
        let mut refl = Reflectivity::default();
        c.bench_function("stage_reflectivity_reference", |b| {
            b.iter(|| {
                refl.prepare(
                    cfg.min_reflectivity,
                    black_box(&s.decoded),
                    f.amplitude(),
                    &rays,
                )
            })
        });
        let mut noise = DepthNoise::default();
        c.bench_function("stage_depth_noise", |b| {
            b.iter(|| noise.prepare(black_box(&s.decoded), f.amplitude()))
        });
        c.bench_function("stage_segment_depth_step", |b| {
            b.iter(|| {
                ds.segment(
                    &cfg.depth_step,
                    black_box(&s.filtered),
                    &s.decoded,
                    refl.light(&s.decoded, f.amplitude(), &rays),
                    noise.seeds(f.amplitude(), cfg.depth_step.seed_noise_sigmas),
                    &s.key,
                    &rays,
                    2,
                    &mut mask,
                )
                .expect("segment")
            })
        });
        let mut xd = XDepth::default();
        c.bench_function("stage_segment_x_depth", |b| {
            b.iter(|| {
                xd.segment(&cfg.x_depth, black_box(&s.filtered), &s.key, &mut mask)
                    .expect("segment")
            })
        });
        let mut lab = Labeller::default();
        c.bench_function("stage_label", |b| {
            b.iter(|| lab.label(black_box(&s.mask)).len())
        });
        c.bench_function("reference_label_bfs", |b| {
            b.iter(|| label_bfs(black_box(&s.mask)).1)
        });
    }
}

criterion_group!(benches, bench, bench_far);
criterion_main!(benches);
