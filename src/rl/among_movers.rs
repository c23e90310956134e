//! Planners judged on the grid among a world's movers: for each drive seed, the movers move
//! as that drive moves them ([`crate::sim::GridMovers`]) and the planner's path is walked
//! move by move; a path that meets a mover fails there. The learned policy decides each move
//! from its input (which shows the movers only with the egocentric `movers` layers). Two A*
//! baselines on the same movers: the static grid's path walked blind, and A* replanned at
//! every move around the movers' current cells.

use serde::Serialize;

use super::policy::Policy;
use super::rollout::rollout_cap;
use crate::env::{Action, GridEnv, MoveEvent, RewardPreset};
use crate::grid::{Task, shortest_path};
use crate::sim::MoverDraw;

/// The A* baselines' names, one per kind of baseline wherever it runs: the path planned on the
/// static grid and followed blind, and A* that replans around the movers it meets (here at every
/// move on the grid; in `eval`, by repairs while driving in physics).
pub const ASTAR_BLIND: &str = "astar-blind";
/// A* that replans around the movers (see [`ASTAR_BLIND`]).
pub const ASTAR_REPLAN: &str = "astar-replan";

/// One planner on one seed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MoverRun {
    /// The drive seed of the movers.
    pub seed: u64,
    /// Reached the goal without meeting a mover.
    pub reached: bool,
    /// Met a mover (the walk ended there).
    pub mover_hit: bool,
    /// Moves taken.
    pub moves: u32,
}

/// Walks the A* path of `task` blind among the movers of `seed`.
pub fn astar_blind_among_movers(task: &Task, seed: u64) -> MoverRun {
    let mut path = task.shortest.windows(2);
    walk(task, seed, task.shortest_moves(), |_| {
        let pair = path.next()?;
        Action::between(pair[0], pair[1])
    })
}

/// A* replanned at every move among the movers of `seed`: the static grid with every mover's
/// current cell blocked (all of them, wherever they are: more than a policy's 9 x 9 view;
/// no prediction of where they go), its first move taken; with no way round, a move into a
/// wall or obstacle, the only way to wait with the paper's four moves (or, with none
/// blocked around, the static A* move). Cut like a greedy rollout ([`rollout_cap`]).
pub fn astar_replanning_among_movers(task: &Task, seed: u64) -> MoverRun {
    let mut grid = task.grid.clone();
    walk(task, seed, rollout_cap(task.shortest_moves()), |env| {
        let here = env.agent();
        let movers: Vec<_> = env
            .mover_cells()
            .iter()
            .copied()
            .filter(|c| !grid.is_blocked(*c) && *c != task.goal && *c != here)
            .collect();
        for &c in &movers {
            grid.set_blocked(c, true);
        }
        let planned = shortest_path(&grid, here, task.goal);
        for &c in &movers {
            grid.set_blocked(c, false);
        }
        match planned.as_deref() {
            Some([_, next, ..]) => Action::between(here, *next),
            _ => Action::ALL
                .into_iter()
                .find(|a| matches!(env.peek(*a).0, MoveEvent::Blocked | MoveEvent::OffGrid)),
        }
        .or_else(|| {
            let static_path = shortest_path(&task.grid, here, task.goal)?;
            Action::between(here, *static_path.get(1)?)
        })
    })
}

/// Walks `task` among the movers of `seed`, taking the move `choose` gives (`None`: stop) for
/// at most `limit` moves, until the goal or a mover.
fn walk(
    task: &Task,
    seed: u64,
    limit: usize,
    mut choose: impl FnMut(&GridEnv) -> Option<Action>,
) -> MoverRun {
    let mut env = GridEnv::for_task(task, RewardPreset::Shortest)
        .with_task_movers(task, MoverDraw::Fixed(seed));
    let mut run = MoverRun {
        seed,
        reached: false,
        mover_hit: false,
        moves: 0,
    };
    for _ in 0..limit {
        let Some(action) = choose(&env) else { break };
        let step = env.step(action);
        run.moves += 1;
        match step.event {
            MoveEvent::MoverHit => {
                run.mover_hit = true;
                break;
            }
            MoveEvent::Goal => {
                run.reached = true;
                break;
            }
            _ => {}
        }
    }
    run
}

/// The greedy rollout of `policy` among the movers of `seed`, cut like every greedy path
/// ([`rollout_cap`] of the static A* moves).
pub fn policy_among_movers(policy: &Policy, task: &Task, seed: u64) -> MoverRun {
    let mut env = GridEnv::for_task(task, policy.config().reward)
        .with_task_movers(task, MoverDraw::Fixed(seed));
    let limit = rollout_cap(task.shortest_moves());
    let (cells, last) = policy.greedy_walk(&mut env, limit);
    MoverRun {
        seed,
        reached: task.reaches_goal(&cells),
        mover_hit: last == Some(MoveEvent::MoverHit),
        moves: env.steps(),
    }
}

/// Reached counts and hits over runs: (reached, mover hits, mean moves of the reached).
pub fn summarise(runs: &[MoverRun]) -> (usize, usize, Option<f64>) {
    let reached: Vec<&MoverRun> = runs.iter().filter(|r| r.reached).collect();
    let hits = runs.iter().filter(|r| r.mover_hit).count();
    let mean = (!reached.is_empty())
        .then(|| reached.iter().map(|r| r.moves as f64).sum::<f64>() / reached.len() as f64);
    (reached.len(), hits, mean)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::pacing_field;
    use crate::rl::{Algo, train};

    #[test]
    fn trained_with_the_movers_the_policy_goes_round_the_one_that_blind_astar_meets() {
        let task = pacing_field();
        let blind = astar_blind_among_movers(&task, 1);
        let replanned = astar_replanning_among_movers(&task, 1);
        assert!(replanned.reached && replanned.moves == 13, "{replanned:?}");
        assert!(blind.mover_hit && !blind.reached, "{blind:?}");
        let config = crate::rl::LearnerConfig {
            grid_movers: true,
            episodes: 300,
            ..Algo::Ddqn.config()
        };
        let trained = train(
            &task,
            &config,
            1,
            |_, _| std::ops::ControlFlow::Continue(()),
        );
        assert!(trained.greedy.reached_goal, "{:?}", trained.greedy.cells);
        assert!(!trained.greedy.cells.contains(&crate::grid::Cell::new(6, 1)));
        assert_eq!(trained.greedy.moves(), 13, "the shortest way round: 11 + 2");
        let run = policy_among_movers(&trained.outcome.policy, &task, 5);
        assert!(run.reached && !run.mover_hit && run.moves == 13, "{run:?}");
        // Trained on the static grid, the same learner walks into it.
        let static_config = crate::rl::LearnerConfig {
            grid_movers: false,
            ..config
        };
        let trained = train(&task, &static_config, 1, |_, _| {
            std::ops::ControlFlow::Continue(())
        });
        let run = policy_among_movers(&trained.outcome.policy, &task, 5);
        assert!(run.mover_hit, "{run:?}");
    }
}
