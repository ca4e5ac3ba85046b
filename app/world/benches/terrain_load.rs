//! Load time of the built-in bay and of an imported 4096 × 4096 grid (ESRI ASCII and
//! GeoTIFF), and their memory (printed once: 8 bytes a cell); ray casts against the bay; one
//! tick of a scenario run in the pool with an obstacle.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use dynasim_world::collision::CollisionWorld;
use dynasim_world::terrain::BAY_ASC;
use dynasim_world::{esri, geotiff, ElevationGrid, Terrain};
use glam::DVec3;
use std::path::Path;

fn big_grid(n: usize) -> ElevationGrid {
    let elevation_m = (0..n * n)
        .map(|i| -((i % 977) as f64) * 0.37 - ((i / n) as f64) * 0.01)
        .collect();
    ElevationGrid {
        ncols: n,
        nrows: n,
        cell_m: 10.0,
        x0_m: 0.0,
        y0_m: 0.0,
        elevation_m,
    }
}

fn bench(c: &mut Criterion) {
    let bay = esri::parse(Path::new("bay.asc"), BAY_ASC).unwrap();
    println!(
        "bay: {} × {} cells, {:.1} MB of elevations",
        bay.ncols,
        bay.nrows,
        (bay.elevation_m.len() * 8) as f64 / 1e6
    );
    c.bench_function("load/bay_asc", |b| {
        b.iter(|| esri::parse(Path::new("bay.asc"), BAY_ASC).unwrap())
    });

    // Ray casts against the bay: a fan of slanting sonar rays from a point over the shelf.
    let world = CollisionWorld::for_terrain(&Terrain::Grid(bay.clone()));
    let mut k = 0u32;
    c.bench_function("ray_cast/bay", |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            let a = f64::from(k % 360).to_radians();
            let dir = DVec3::new(a.cos(), a.sin(), 0.6);
            world.cast_ray(DVec3::new(30_000.0, 30_000.0, 20.0), dir, 2000.0)
        })
    });

    // One tick of a run in its world: the scenario step, the hull swept against the pool and
    // a pillar, the sensors (5 sonars of 5 rays at 10 Hz) and the avoider.
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios/pool-obstacle.toml"),
    )
    .unwrap();
    let mut scenario =
        dynasim_sim::Scenario::from_toml(Path::new("pool-obstacle.toml"), &text).unwrap();
    let terrain = dynasim_world::prepare(&mut scenario).unwrap();
    let mut run = dynasim_world::WorldRun::new(&scenario, terrain.clone());
    c.bench_function("world_step/pool_obstacle", |b| {
        b.iter(|| {
            if run.finished() {
                run = dynasim_world::WorldRun::new(&scenario, terrain.clone());
            }
            run.step()
        })
    });

    let n = 4096;
    let g = big_grid(n);
    let dir = std::env::temp_dir();
    let asc = dir.join("dynasim-bench-4096.asc");
    let tif = dir.join("dynasim-bench-4096.tif");
    esri::write(&asc, &g).unwrap();
    geotiff::write(&tif, &g).unwrap();
    println!(
        "4096 × 4096: {:.1} MB of elevations in memory; files {:.0} MB (asc), {:.0} MB (tif)",
        (g.elevation_m.len() * 8) as f64 / 1e6,
        std::fs::metadata(&asc).unwrap().len() as f64 / 1e6,
        std::fs::metadata(&tif).unwrap().len() as f64 / 1e6
    );
    let mut group = c.benchmark_group("load_4096");
    group.sample_size(10);
    group.bench_function("esri_ascii", |b| b.iter(|| esri::read(&asc).unwrap()));
    group.bench_function("geotiff", |b| b.iter(|| geotiff::read(&tif).unwrap()));
    group.finish();
    let _ = std::fs::remove_file(&asc);
    let _ = std::fs::remove_file(&tif);
}

criterion_group!(benches, bench);
criterion_main!(benches);
