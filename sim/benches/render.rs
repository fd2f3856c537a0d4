//! Whole frames of the reference scene (one person, Zcam 320×240): pose, prepare, cast,
//! measure with the sensor model, fill the ground truth. `ideal` is the simple reference
//! (exact distances); `physical` adds the range-gated noise model.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use vts_sim::sensor::{Radiometry, SensorModel};
use vts_sim::Simulator;

fn sim(physical: bool, sub: u32, threads: usize) -> Simulator {
    let mut cfg = vts_sim::simulator::reference_config();
    if physical {
        cfg.sensor = SensorModel::Physical(Radiometry::for_profile(&cfg.profile));
    }
    cfg.rays_per_pixel_axis = sub;
    cfg.threads = threads;
    Simulator::new(cfg).expect("simulator")
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("render_frame_320x240");
    for (name, physical, sub, threads) in [
        ("ideal_1ray_1thread", false, 1, 1),
        ("physical_1ray_1thread", true, 1, 1),
        ("physical_2x2_1thread", true, 2, 1),
        ("physical_1ray_2threads", true, 1, 2),
        ("physical_2x2_2threads", true, 2, 2),
    ] {
        let mut s = sim(physical, sub, threads);
        let mut frame = s.blank_frame().expect("frame");
        let mut truth = vts_sim::Truth::default();
        let n = s.frame_count();
        let mut i = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % n;
                s.render_into(i, &mut frame, &mut truth).expect("render");
                black_box(&frame);
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
