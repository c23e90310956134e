//! The gym environments' batch step in Rust, without Python: 256 grid tasks with egocentric
//! input (what `GridVectorEnv(256, encoding="egocentric")` runs per call) and 64 rovers in
//! rapier2d at 10 Hz with a 90-beam lidar among `crossing`'s movers (`DriveVectorEnv(64)`).
//! Set RAYON_NUM_THREADS=1 to see what the cores add.
use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rover_sim::env::Encoding;
use rover_sim::gym::{
    Autoreset, Batch, BatchStep, DriveGym, DriveGymConfig, GridGym, GridGymConfig, GymEnv,
    resolve_worlds,
};

/// Steps `batch` once per iteration with a fixed pseudo-random action stream.
fn bench_batch<E: GymEnv + Send>(
    c: &mut Criterion,
    name: &str,
    mut batch: Batch<E>,
    discrete: bool,
) {
    let (n, dim, adim) = (batch.len(), batch.obs_dim(), batch.action_dim());
    let mut obs = vec![0.0; n * dim];
    batch.reset(Some(0), &mut obs);
    let (mut rewards, mut terminated, mut truncated) =
        (vec![0.0; n], vec![false; n], vec![false; n]);
    let mut tick = 0u32;
    let mut group = c.benchmark_group("gym");
    group.throughput(Throughput::Elements(n as u64));
    group.bench_function(name, |b| {
        b.iter(|| {
            tick = tick.wrapping_add(1);
            let actions: Vec<f32> = (0..n * adim)
                .map(|i| {
                    let h =
                        (i as u32 ^ tick.wrapping_mul(2654435761)).wrapping_mul(2246822519) >> 16;
                    if discrete {
                        (h % 4) as f32
                    } else {
                        (h % 2001) as f32 / 1000.0 - 1.0
                    }
                })
                .collect();
            let out = BatchStep {
                obs: &mut obs,
                rewards: &mut rewards,
                terminated: &mut terminated,
                truncated: &mut truncated,
                final_obs: None,
            };
            black_box(batch.step(&actions, out, &mut || false).unwrap().len())
        })
    });
    group.finish();
}

fn grid_batch(c: &mut Criterion) {
    let worlds = resolve_worlds("simple.ron").unwrap();
    let config = GridGymConfig {
        encoding: Encoding::Egocentric {
            k: 7,
            coarse: 0,
            movers: false,
            counts: 0,
            terrain: false,
        },
        ..GridGymConfig::default()
    };
    let envs = (0..256)
        .map(|_| GridGym::new(worlds.clone(), config).unwrap())
        .collect();
    bench_batch(
        c,
        "grid_egocentric_x256",
        Batch::new(envs, Autoreset::NextStep),
        true,
    );
}

fn drive_batch(c: &mut Criterion) {
    let worlds = resolve_worlds("crossing.ron").unwrap();
    let envs = (0..64)
        .map(|_| DriveGym::new(worlds.clone(), DriveGymConfig::default()).unwrap())
        .collect();
    bench_batch(
        c,
        "drive_crossing_x64",
        Batch::new(envs, Autoreset::NextStep),
        false,
    );
}

criterion_group!(benches, grid_batch, drive_batch);
criterion_main!(benches);
