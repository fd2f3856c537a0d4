//! Primary-ray throughput and per-frame set-up cost on the reference scene (one person of
//! about 30 000 triangles in a room, Zcam 320×240), one thread.
//!
//! `flat_cwbvh` is the simple reference: one obvhs CWBVH over every world-space triangle of
//! the posed scene (with obvhs's pre-splitting of large triangles, so the room's big quads do
//! not bloat it), built outside the timed loop, traversed for the same rays.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use obvhs::{
    cwbvh::builder::build_cwbvh_from_tris,
    ray::{Ray, RayHit},
    triangle::Triangle,
    BvhBuildParams,
};
use std::hint::black_box;
use vts_sim::raycast::{BlasMesh, Caster, RayGrid};

fn bench(c: &mut Criterion) {
    let cfg = vts_sim::simulator::reference_config();
    let mut scene = vts_sim::Scene::build(&cfg.scene, cfg.duration_s, cfg.seed).expect("scene");
    let p = &cfg.profile;
    let grid = RayGrid::new(&p.intrinsics, p.width, p.height, 1);
    let mut caster = Caster::new(
        scene.meshes().iter().map(BlasMesh::new).collect(),
        grid.clone(),
    );
    caster.set_static(scene.static_instances());
    let mut instances = Vec::new();
    scene.pose(0.9, &mut instances);
    caster.prepare(&instances);
    let mut hits = vec![None; grid.len()];
    eprintln!(
        "reference scene: {} triangles, {} rays",
        scene.triangle_count(),
        grid.len()
    );

    let mut g = c.benchmark_group("primary_rays_320x240");
    g.throughput(Throughput::Elements(grid.len() as u64));
    g.bench_function("two_level_tiled", |b| {
        b.iter(|| caster.cast_all_serial(black_box(&mut hits)))
    });

    // The same caster with the room treated as moving: no cached static hits.
    let mut uncached = Caster::new(
        scene.meshes().iter().map(BlasMesh::new).collect(),
        grid.clone(),
    );
    let mut all = scene.static_instances().to_vec();
    all.extend_from_slice(&instances);
    uncached.prepare(&all);
    g.bench_function("two_level_tiled_no_static_cache", |b| {
        b.iter(|| uncached.cast_all_serial(black_box(&mut hits)))
    });

    // Reference: one flat CWBVH over all posed triangles.
    let mut tris = Vec::new();
    for inst in &all {
        let m = &scene.meshes()[inst.mesh as usize];
        for i in 0..m.triangle_count() {
            let [a, b, c] = m
                .triangle(i)
                .map(|v| inst.to_world.transform_point3a(v.into()));
            tris.push(Triangle {
                v0: a,
                v1: b,
                v2: c,
            });
        }
    }
    let bvh = build_cwbvh_from_tris(
        &tris,
        BvhBuildParams::medium_build(),
        &mut Default::default(),
    );
    let dirs: Vec<glam::Vec3A> = (0..grid.len()).map(|i| grid.dir(i).into()).collect();
    g.bench_function("flat_cwbvh", |b| {
        b.iter(|| {
            let mut n = 0u32;
            for d in &dirs {
                let mut hit = RayHit::none();
                if bvh.ray_traverse(Ray::new_inf(glam::Vec3A::ZERO, *d), &mut hit, |r, id| {
                    tris[bvh.primitive_indices[id] as usize].intersect(r)
                }) {
                    n += 1;
                }
            }
            black_box(n)
        })
    });
    g.finish();

    let mut t = 0u32;
    c.bench_function("pose_and_prepare_frame", |b| {
        b.iter(|| {
            t = (t + 1) % 60;
            scene.pose(t as f32 / 30.0, &mut instances);
            caster.prepare(black_box(&instances));
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
