//! The whole-map planner's network, the shipped one (`assets/policies/whole-map.safetensors`):
//! one Q-map (a forward without recording) and one forward plus backward (recorded, with the
//! errors of 8 moves) on a generated maze of 20 x 20, 30 x 30 (the training size) and
//! 64 x 64 cells, each with the rounds its goal needs ([`rounds_for`]); their operation
//! counts are in `docs/whole-map.md`.
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use rover_sim::env::Action;
use rover_sim::generate::{GenKind, GenOptions, generate};
use rover_sim::grid::Task;
use rover_sim::rl::Policy;
use rover_sim::rl::vprop::{MapInput, PARAMETERS, Trace, rounds_for};

fn maze(side: usize) -> Task {
    let options = GenOptions {
        size: (side as f32, side as f32),
        cells: (side, side),
        ..GenOptions::default()
    };
    Task::new(&generate(GenKind::Maze, 1_000_007, &options).unwrap().world).unwrap()
}

fn passes(c: &mut Criterion) {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/policies/whole-map.safetensors"
    );
    let (policy, _) = Policy::load(std::path::Path::new(file)).expect("the shipped policy");
    let net = policy.whole_map_net().expect("a whole-map policy");
    for side in [20, 30, 64] {
        let task = maze(side);
        let input = MapInput::new(&task.grid, task.goal).unwrap();
        let k = rounds_for(&task.grid, task.goal);
        let mut trace = Trace::default();
        net.forward(&input, k, false, &mut trace);
        eprintln!(
            "maze {side} x {side}: a budget of {k} rounds, {} run",
            trace.rounds()
        );
        c.bench_function(&format!("q_map_maze_{side}"), |b| {
            b.iter(|| {
                net.forward(&input, k, false, &mut trace);
                black_box(trace.q(&input, task.start, Action::Up))
            })
        });
        let dq: Vec<(_, _, f32)> = task.shortest[..8]
            .iter()
            .map(|c| (*c, Action::Right, 0.1))
            .collect();
        let mut grads = vec![0.0; PARAMETERS];
        c.bench_function(&format!("forward_backward_maze_{side}"), |b| {
            b.iter(|| {
                net.forward(&input, k, true, &mut trace);
                net.backward(&input, &trace, &dq, &mut grads);
                black_box(grads[0])
            })
        });
    }
}

criterion_group!(benches, passes);
criterion_main!(benches);
