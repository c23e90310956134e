//! The one greedy-rollout rule: how far a planner's greedy walk may go before it counts as a
//! failure.

/// A greedy rollout succeeds when it reaches the goal within this many times the A* moves
/// (steps into walls count): a policy that loops never gets there.
pub const SUCCESS_FACTOR: usize = 4;

/// The one greedy-rollout rule: at most [`SUCCESS_FACTOR`] times the A* moves between its
/// endpoints (at least one move). Every greedy path (training's evaluations, reports, the
/// held-out benchmark, rollouts among movers, the policy pilot) is cut by it.
pub fn rollout_cap(shortest_moves: usize) -> usize {
    SUCCESS_FACTOR * shortest_moves.max(1)
}
