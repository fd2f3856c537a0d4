//! Whole frames of the reference scene (one person, Zcam 320×240): pose, prepare, cast,
//! measure with the sensor model, fill the ground truth. `ideal` is the simple reference
//! (exact distances); `physical` adds the range-gated noise model; `_office` furnishes the
//! room with the office preset (desk, monitor, chair, shelf of books, door);
//! `azure_psf_1ray_1thread` renders the same scene with the Azure Kinect NFOV preset
//! (640×576, continuous wave, a point-spread function: the frame measured whole).
//!
//! The `sensor_320x240` group times the range-gated measurement alone on one frame's hits:
//! the row path against its per-pixel definition (`SensorModel::measure_reference`, the
//! same bytes).

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use vts_sim::raycast::{BlasMesh, Caster, RayGrid};
use vts_sim::room::RoomPreset;
use vts_sim::sensor::{PresetPhysics, Radiometry, SensorInputs, SensorModel, SensorOutputs};
use vts_sim::Simulator;

fn sim(physical: bool, sub: u32, threads: usize, room: RoomPreset) -> Simulator {
    let mut cfg = vts_sim::simulator::reference_config();
    cfg.scene.room.preset = room;
    if physical {
        cfg.sensor = SensorModel::Physical(Radiometry::for_profile(&cfg.profile).expect("preset"));
    }
    cfg.rays_per_pixel_axis = sub;
    cfg.threads = threads;
    Simulator::new(cfg).expect("simulator")
}

/// The reference scene seen by preset `name` with its own physics.
fn preset_sim(name: &str) -> Simulator {
    let mut cfg = vts_sim::simulator::reference_config();
    cfg.profile = vts_camera::SensorProfile::preset(name).expect("preset");
    let physics = PresetPhysics::for_profile(&cfg.profile).expect("physics");
    cfg.sensor = SensorModel::Physical(physics.radiometry);
    cfg.edge_filter = physics.edge_filter;
    cfg.threads = 1;
    Simulator::new(cfg).expect("simulator")
}

fn render_loop(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    mut s: Simulator,
) {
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

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("render_frame_320x240");
    let (empty, office) = (RoomPreset::Empty, RoomPreset::Office);
    for (name, physical, sub, threads, room) in [
        ("ideal_1ray_1thread", false, 1, 1, empty),
        ("physical_1ray_1thread", true, 1, 1, empty),
        ("physical_1ray_1thread_office", true, 1, 1, office),
        ("physical_2x2_1thread", true, 2, 1, empty),
        ("physical_1ray_2threads", true, 1, 2, empty),
        ("physical_2x2_2threads", true, 2, 2, empty),
    ] {
        render_loop(&mut g, name, sim(physical, sub, threads, room));
    }
    g.finish();
    let mut g = c.benchmark_group("render_frame_640x576");
    render_loop(
        &mut g,
        "azure_psf_1ray_1thread",
        preset_sim("azure-kinect-nfov"),
    );
    g.finish();

    let cfg = vts_sim::simulator::reference_config();
    let mut scene = vts_sim::Scene::build(&cfg.scene, cfg.duration_s, cfg.seed).expect("scene");
    let p = &cfg.profile;
    let grid = RayGrid::new(&p.intrinsics, p.width, p.height, 1);
    let mut caster = Caster::new(scene.meshes().iter().map(BlasMesh::new).collect(), grid);
    caster.set_static(scene.static_instances());
    let mut instances = Vec::new();
    scene.pose(0.9, &mut instances);
    caster.prepare(&instances);
    let mut hits = vec![None; caster.grid().len()];
    caster.cast_all_serial(&mut hits);
    let albedo: Vec<f32> = scene.objects().iter().map(|o| o.albedo).collect();
    let model = SensorModel::Physical(Radiometry::for_profile(p).expect("preset"));
    let inputs = SensorInputs {
        profile: p,
        grid: caster.grid(),
        hits: &hits,
        phase_hits: None,
        multipath: None,
        albedo: &albedo,
        seed: 1,
        frame: 27,
        edge_filter: None,
    };
    let mut frame =
        vts_camera::DepthFrame::new_invalid(p.width, p.height, p.encoding, p.kind).expect("frame");
    let mut out = SensorOutputs::default();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let mut g = c.benchmark_group("sensor_320x240");
    g.bench_function("gated_rows", |b| {
        b.iter(|| {
            pool.install(|| model.measure(&inputs, &mut frame, &mut out))
                .expect("measure");
            black_box(&frame);
        })
    });
    g.bench_function("gated_per_pixel_reference", |b| {
        b.iter(|| {
            pool.install(|| model.measure_reference(&inputs, &mut frame, &mut out))
                .expect("measure");
            black_box(&frame);
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
