//! The learner's tests: hand-computed targets and returns, masks, starts, budgets, stops.

use super::*;
use crate::env::{Encoding, RewardPreset};
use crate::grid::{Cell, OccupancyGrid};

/// An obstacle-free `cols` x `rows` grid from corner (0, 0) to the opposite corner.
fn open_env(cols: u16, rows: u16) -> GridEnv {
    let (c, r) = (cols as usize, rows as usize);
    let grid = OccupancyGrid::from_blocked(c, r, 1.0, vec![false; c * r]);
    GridEnv::new(
        grid,
        Cell::new(0, 0),
        Cell::new(cols - 1, rows - 1),
        RewardPreset::Shortest,
    )
}

fn corridor_env() -> GridEnv {
    open_env(6, 1)
}

fn config(n_step: usize) -> LearnerConfig {
    LearnerConfig {
        n_step,
        replay: ReplayKind::Uniform,
        encoding: Encoding::OneHot,
        buffer_size: 16,
        batch_size: 4,
        ..LearnerConfig::default()
    }
}

/// Drives the learner's storage path with a scripted episode of the given rewards.
fn store_episode(learner: &mut Learner, env: &mut GridEnv, rewards: &[f32], end: (bool, bool)) {
    env.reset(None);
    learner.pending.clear();
    learner.encode_into(env, Which::Current);
    for (k, r) in rewards.iter().enumerate() {
        env.step(Action::Right);
        learner.encode_into(env, Which::Next);
        let last = k + 1 == rewards.len();
        learner.store_step(Action::Right, *r, false, last && end.0, last && end.1);
        std::mem::swap(&mut learner.current, &mut learner.next);
    }
}

#[test]
fn n_step_returns_on_a_hand_computed_episode() {
    let mut env = corridor_env();
    let mut learner = Learner::new(
        LearnerConfig {
            gamma: 0.5,
            ..config(3)
        },
        &env,
        1,
    );
    store_episode(&mut learner, &mut env, &[1.0, 2.0, 4.0, 8.0], (true, false));
    let Replay::Uniform(store) = &learner.replay else {
        unreachable!()
    };
    let got: Vec<(f32, f32)> = (0..store.len())
        .map(|i| {
            let t = store.transition(i);
            (t.1, t.2)
        })
        .collect();
    // t0: 1 + .5*2 + .25*4 = 3, bootstrapping gamma^3 = .125 from s3. The episode ends at
    // s4, so t1: 2 + .5*4 + .25*8 = 6, t2: 4 + .5*8 = 8 and t3: 8 have no bootstrap.
    assert_eq!(got, vec![(3.0, 0.125), (6.0, 0.0), (8.0, 0.0), (8.0, 0.0)]);
}

#[test]
fn truncation_is_not_terminal() {
    let mut env = corridor_env();
    let mut learner = Learner::new(
        LearnerConfig {
            gamma: 0.5,
            ..config(3)
        },
        &env,
        1,
    );
    store_episode(&mut learner, &mut env, &[1.0, 2.0], (false, true));
    let Replay::Uniform(store) = &learner.replay else {
        unreachable!()
    };
    assert_eq!(store.transition(0), (Action::Right as u8, 2.0, 0.25));
    assert_eq!(store.transition(1), (Action::Right as u8, 2.0, 0.5));
}

#[test]
fn ddqn_target_on_a_hand_computed_batch() {
    // Online net prefers action 1 at s', the target net values it 0.5 (its own max is 2.0),
    // the previous target net values action 1 at 0.25 and action 0 at 4.0.
    let online_next = [0.1f32, 3.0, 0.2, 0.0];
    let target_next = [2.0f32, 0.5, 1.0, -1.0];
    let previous_next = [4.0f32, 0.25, 0.0, 0.0];
    let (r, d, q_sa) = (0.2, 0.9, 0.3);
    let (tq2, tq1) = bootstrap(
        TargetRule::Double,
        Some(online_next),
        target_next,
        Some(previous_next),
        (r, d),
    );
    assert!(
        (tq2 - (0.2 + 0.9 * 0.5)).abs() < 1e-6,
        "a* = 1 valued by the target net"
    );
    assert!(
        (tq1.unwrap() - (0.2 + 0.9 * 0.25)).abs() < 1e-6,
        "TQ1 at the same a*"
    );
    let (tq2_max, none) = bootstrap(TargetRule::Max, None, target_next, None, (r, d));
    assert!(
        (tq2_max - (0.2 + 0.9 * 2.0)).abs() < 1e-6,
        "DQN: the target net's max"
    );
    assert_eq!(none, None);
    let (e_double, slope) = sample_error(LossKind::Td, tq2, None, q_sa);
    assert!((e_double - (0.2 + 0.45 - 0.3)).abs() < 1e-6);
    assert_eq!(slope, -1.0);
}

#[test]
fn a_target_sync_moves_the_target_into_the_previous_target() {
    let mut env = open_env(6, 6);
    let config = LearnerConfig {
        target_period: 3,
        learning_starts: 0,
        batch_size: 8,
        ..LearnerConfig::default()
    };
    let mut learner = Learner::new(config, &env, 4);
    learner.run_episode(&mut env, 0);
    let syncs_so_far = learner.gradient_steps / 3;
    while learner.gradient_steps % 3 != 2 {
        learner.gradient_step();
    }
    let (target_before, online_before) = (learner.target.net().clone(), learner.online.clone());
    assert_ne!(
        target_before, online_before,
        "training moved the online net"
    );
    learner.gradient_step(); // the sync step
    assert_eq!(learner.gradient_steps / 3, syncs_so_far + 1);
    assert_eq!(
        learner.previous_target.net(),
        &target_before,
        "theta2 <- theta1"
    );
    assert_eq!(learner.target.net(), &learner.online, "theta1 <- theta");
    assert_ne!(learner.target.net(), &target_before);
}

#[test]
fn second_order_error_reduces_to_the_ddqn_error() {
    let (tq2, q_sa) = (1.5f32, 0.25);
    let ddqn = tq2 - q_sa;
    for sign in [-1.0f32, 1.0] {
        // alpha = 1: e = sign (TQ1 - Q), the DDQN error against theta2, up to sign.
        let (e, slope) = sample_error(
            LossKind::SecondOrderTd { alpha: 1.0, sign },
            tq2,
            Some(0.7),
            q_sa,
        );
        assert!((e - sign * (0.7 - q_sa)).abs() < 1e-6);
        assert_eq!(slope, -sign);
        // theta2 = theta1: TQ1 = TQ2 and e = sign alpha (TQ2 - Q), the DDQN error scaled.
        let alpha = 0.8;
        let (e, _) = sample_error(
            LossKind::SecondOrderTd { alpha, sign },
            tq2,
            Some(tq2),
            q_sa,
        );
        assert!((e - sign * alpha * ddqn).abs() < 1e-6);
    }
    // The general case keeps the (1 - alpha)(TQ2 - TQ1) term.
    let (e, _) = sample_error(
        LossKind::SecondOrderTd {
            alpha: 0.5,
            sign: -1.0,
        },
        2.0,
        Some(1.0),
        0.0,
    );
    assert!((e - (0.5 * 1.0 - 0.5 * 1.0)).abs() < 1e-6);
}

#[test]
fn priorities_come_from_the_td_error_on_one_world_and_the_loss_on_a_set() {
    // Second-order error with the targets apart: it keeps (1 - alpha)(TQ2 - TQ1) when
    // Q(s, a) has reached TQ2; the TD priority is then zero.
    let loss = LossKind::SecondOrderTd {
        alpha: 0.9,
        sign: 1.0,
    };
    let (tq2, tq1, q_sa) = (1.0f32, 0.5, 1.0);
    let (e, _) = sample_error(loss, tq2, Some(tq1), q_sa);
    assert!((e - (0.1 * 0.5 + 0.9 * (0.5 - 1.0))).abs() < 1e-6);
    assert_eq!(priority_error(PriorityError::Td, e, tq2, q_sa), 0.0);
    assert_eq!(priority_error(PriorityError::Loss, e, tq2, q_sa), e.abs());
    let priority = |c: &LearnerConfig| match c.replay {
        ReplayKind::Prioritized { priority, .. } => Some(priority),
        _ => None,
    };
    let iddqn = LearnerConfig::default();
    assert_eq!(priority(&iddqn), Some(PriorityError::Td));
    assert_eq!(priority(&iddqn.for_world_set()), Some(PriorityError::Loss));
    // A saved replay without the field (every config before it) reads as `loss`.
    let old: ReplayKind =
        serde_json::from_str(r#"{"kind":"prioritized","alpha":0.6,"beta0":0.4,"mu":0.01}"#)
            .unwrap();
    assert!(matches!(
        old,
        ReplayKind::Prioritized {
            priority: PriorityError::Loss,
            ..
        }
    ));
    assert!(
        serde_json::from_str::<ReplayKind>(
            r#"{"kind":"prioritized","alpha":0.6,"beta0":0.4,"mu":0.01,"priority":"both"}"#
        )
        .is_err()
    );
}

#[test]
fn tabu_mask_avoids_visited_cells_in_both_branches() {
    // 3 x 1 corridor, agent in the middle after stepping right from the visited start.
    let mut env = open_env(3, 1);
    env.step(Action::Right);
    let cfg = LearnerConfig {
        mask: ActionMask::Tabu,
        ..config(1)
    };
    let mut learner = Learner::new(cfg, &env, 3);
    learner.encode_into(&env, Which::Current);
    for epsilon in [0.0, 1.0] {
        for _ in 0..50 {
            assert_ne!(
                learner.act(&env, epsilon),
                Action::Left,
                "left re-enters the visited start (eps {epsilon})"
            );
        }
    }
    // All four tabu: fall back to the unmasked greedy action.
    let q = learner
        .online
        .forward(&learner.current, &mut learner.act_single)
        .clone();
    let unmasked = Action::from_index(argmax(q.column(0).iter().copied()));
    assert_eq!(
        greedy_action(
            &learner.online,
            &learner.current,
            &mut learner.act_single,
            |_| false
        ),
        unmasked
    );
}

/// Each episode's steps, return and loss as bits (a NaN loss equals itself).
fn episode_bits(episodes: &[EpisodeRecord]) -> Vec<(u32, u64, u64)> {
    episodes
        .iter()
        .map(|e| (e.steps, e.return_train.to_bits(), e.mean_loss.to_bits()))
        .collect()
}

#[test]
fn exploring_starts_draw_cells_that_reach_the_goal_only_while_exploring() {
    // 9 x 9 with a wall down all of column 4: the 36 free cells right of it cannot reach
    // the goal, top left.
    let blocked_cells: Vec<bool> = (0..81).map(|i| i % 9 == 4).collect();
    let grid = OccupancyGrid::from_blocked(9, 9, 1.0, blocked_cells);
    let mut env = GridEnv::new(grid, Cell::new(0, 0), Cell::new(0, 8), RewardPreset::Steps);
    let cfg = |share| LearnerConfig {
        episodes: 100,
        exploring_starts: share,
        ..config(1)
    };
    let mut learner = Learner::new(cfg(1.0), &env, 7);
    let mut elsewhere = std::collections::HashSet::new();
    // Exploration is the first 30% of the 100 episodes.
    let exploring: Vec<usize> = (0..100)
        .filter(|e| !learner.config().explored_by(*e))
        .collect();
    assert!((29..=31).contains(&exploring.len()));
    for episode in 0..100 {
        learner.begin_episode(&mut env, episode);
        if exploring.contains(&episode) {
            assert_ne!(env.agent(), env.goal());
            assert!(
                env.agent().col < 4,
                "{:?} cannot reach the goal",
                env.agent()
            );
            elsewhere.insert(env.agent());
        } else {
            assert_eq!(
                env.agent(),
                env.start(),
                "episode {episode} is past exploration"
            );
        }
    }
    assert!(
        elsewhere.len() > 15,
        "30 draws gave {} cells",
        elsewhere.len()
    );
    let mut learner = Learner::new(cfg(0.0), &env, 7);
    for episode in 0..30 {
        learner.begin_episode(&mut env, episode);
        assert_eq!(env.agent(), env.start());
    }
}

#[test]
fn same_seed_same_episodes_bit_for_bit() {
    let run = |seed| {
        let mut env = corridor_env();
        let cfg = LearnerConfig {
            episodes: 15,
            learning_starts: 10,
            ..Algo::Iddqn.config()
        };
        let learner = Learner::new(cfg, &env, seed);
        learner
            .train(&mut env, |_, _| ControlFlow::Continue(()))
            .episodes
    };
    let (a, b, c) = (run(4), run(4), run(5));
    assert_eq!(episode_bits(&a), episode_bits(&b));
    assert_ne!(
        episode_bits(&a),
        episode_bits(&c),
        "another seed explores differently"
    );
}

#[test]
fn the_budget_follows_the_free_cells_and_the_path_with_a_floor() {
    // complex: 675 free cells, 52 moves -> 0.9 x 675 = 607.5, rounded up to 625.
    assert_eq!(LearnerConfig::budget(675, 52), 625);
    // A 17 x 17 spiral: few free cells, a long path -> 10 x 97 = 970, rounded up to 975.
    assert_eq!(LearnerConfig::budget(214, 97), 975);
    // A tiny world gets the floor.
    assert_eq!(LearnerConfig::budget(20, 5), 300);
    // Explicit episodes are kept; 0 is replaced.
    let fixed = LearnerConfig {
        episodes: 40,
        ..LearnerConfig::default()
    };
    assert_eq!(fixed.for_grid(675, 52).episodes, 40);
    assert_eq!(LearnerConfig::default().for_grid(675, 52).episodes, 625);
    let env = corridor_env();
    assert_eq!(
        Learner::new(LearnerConfig::default(), &env, 1)
            .config()
            .episodes,
        300,
        "a learner resolves the budget of its environment"
    );
}

#[test]
fn the_discount_follows_the_path_beyond_58_moves_only() {
    // Up to 58 moves the floor, bit for bit: simple (42) and complex (52) train as before.
    for moves in [1, 42, 52, 58] {
        assert_eq!(LearnerConfig::discount(moves), 0.95, "{moves} moves");
    }
    // Beyond, gamma^L = e^-3: the goal seen from the start keeps ~5% of its reward.
    for moves in [59, 114, 177, 400] {
        let gamma = LearnerConfig::discount(moves);
        assert!(gamma > 0.95, "{moves} moves: {gamma}");
        let horizon = (gamma as f64).powi(moves as i32);
        assert!(
            (horizon - (-3.0f64).exp()).abs() < 1e-3,
            "{moves}: {horizon}"
        );
    }
    assert!(LearnerConfig::discount(177) > LearnerConfig::discount(114));
    // An explicit gamma is kept; 0 is replaced, by the learner too.
    let fixed = LearnerConfig {
        gamma: 0.9,
        ..LearnerConfig::default()
    };
    assert_eq!(fixed.for_grid(675, 120).gamma, 0.9);
    let resolved = LearnerConfig::default().for_grid(675, 120);
    assert_eq!(resolved.gamma, LearnerConfig::discount(120));
    assert!(!resolved.from_the_task());
    let env = corridor_env();
    let learner = Learner::new(
        LearnerConfig {
            episodes: 40,
            ..LearnerConfig::default()
        },
        &env,
        1,
    );
    assert_eq!(
        learner.config().gamma,
        0.95,
        "a learner resolves the discount"
    );
    assert_eq!(learner.config().episodes, 40);
    assert_eq!(LearnerConfig::default().for_world_set().gamma, 0.95);
}

#[test]
fn the_step_cap_leaves_room_for_four_times_the_path() {
    let default = LearnerConfig::default();
    assert_eq!(default.for_grid(675, 52).max_episode_steps, 1000);
    assert_eq!(default.for_grid(675, 250).max_episode_steps, 1000);
    assert_eq!(default.for_grid(5000, 400).max_episode_steps, 1600);
    let uncapped = LearnerConfig {
        max_episode_steps: 0,
        ..LearnerConfig::default()
    };
    assert_eq!(
        uncapped.for_grid(5000, 400).max_episode_steps,
        0,
        "0 stays off"
    );
}

#[test]
fn a_run_stops_once_explored_and_its_greedy_path_is_stable() {
    let train = |stop_when_stable| {
        let mut env = corridor_env();
        let cfg = LearnerConfig {
            episodes: 200,
            eval_every: 5,
            stop_when_stable,
            learning_starts: 10,
            ..Algo::Iddqn.config()
        };
        Learner::new(cfg, &env, 3).train(&mut env, |_, _| ControlFlow::Continue(()))
    };
    let settled = train(3);
    let full = train(0);
    assert_eq!(full.episodes.len(), 200);
    assert_eq!(full.settled_after, None);
    let after = settled.settled_after.expect("a 5-move corridor settles");
    assert_eq!(settled.episodes.len(), after);
    assert!(after < 200);
    // Right after an evaluation, once exploration (30% of 200 episodes) was over, and the
    // last three evaluations reached the goal with the same number of moves.
    assert!(after > 60, "stopped at {after}, before exploration ended");
    assert_eq!(after % 5, 0, "stopped at {after}, not after an evaluation");
    let lengths: Vec<usize> = settled
        .episodes
        .iter()
        .filter_map(|e| e.greedy_path_length)
        .collect();
    let last = &lengths[lengths.len() - 3..];
    assert!(last.iter().all(|&l| l == 5), "last evaluations {last:?}");
    // Up to the stop, the two runs are the same run.
    assert_eq!(
        episode_bits(&settled.episodes),
        episode_bits(&full.episodes[..after])
    );
}

#[test]
fn keep_best_returns_the_network_of_the_shortest_evaluated_path() {
    // An open 9 x 9 field with a short budget: evaluations see paths of several lengths.
    let run = |keep_best, seed| {
        let mut env = open_env(9, 9);
        let cfg = LearnerConfig {
            episodes: 40,
            eval_every: 5,
            stop_when_stable: 0,
            learning_starts: 10,
            keep_best,
            ..Algo::Ddqn.config()
        };
        let outcome =
            Learner::new(cfg, &env, seed).train(&mut env, |_, _| ControlFlow::Continue(()));
        let path = outcome.policy.greedy_path(&mut env);
        (outcome, path)
    };
    let mut differed = 0;
    for seed in 1..=10 {
        let (kept, path) = run(true, seed);
        let (end, end_path) = run(false, seed);
        assert_eq!(end.kept_from, None);
        assert_eq!(
            episode_bits(&kept.episodes),
            episode_bits(&end.episodes),
            "same training"
        );
        let lengths: Vec<(usize, usize)> = kept
            .episodes
            .iter()
            .filter_map(|e| e.greedy_path_length.map(|l| (e.episode, l)))
            .filter(|(_, l)| *l > 0)
            .collect();
        let Some(&(_, shortest)) = lengths.iter().min_by_key(|(_, l)| *l) else {
            assert_eq!(kept.kept_from, None, "no evaluation reached the goal");
            continue;
        };
        let from = kept.kept_from.expect("an evaluation reached the goal");
        let latest = lengths.iter().rfind(|(_, l)| *l == shortest).unwrap().0;
        assert_eq!(from, latest, "the latest of the shortest: {lengths:?}");
        assert_eq!(
            path.len() - 1,
            shortest,
            "seed {seed}: the kept network plans it again"
        );
        if end_path != path {
            differed += 1;
        }
    }
    assert!(
        differed > 0,
        "in some seed the network at the end plans another path"
    );
}

use super::super::Algo;
