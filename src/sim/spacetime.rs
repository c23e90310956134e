//! Space-time A*: a quickest path on the static grid that also keeps out of where movers are
//! predicted to be. States are (cell, step); each step the rover moves to a 4-neighbour or
//! waits, taking one move's time on the quickest ground; entering a cell whose ground is
//! slower takes that cell's whole number of steps (`duration`, one everywhere on a world
//! without terrain), and the rover is counted in the entered cell for all of them. A state is
//! forbidden when its cell is predicted occupied at that step, and a move when it swaps cells
//! with something coming the other way. A step costs one, plus an extra cost of the cell and
//! step it ends in (the navigator's traffic, cells where movers have been seen, and its
//! softer predictions), so that of two equally fast ways the one that spends fewer steps
//! where movers go is taken. Beyond the prediction horizon nothing is known, so the cost to go
//! is the static steps to the goal (the durations summed along the quickest way), which is
//! also the (exact beyond the horizon, and consistent since every move into a cell costs at
//! least its duration) heuristic: the first horizon or goal state taken off the queue is the
//! cheapest. Written here because it is a page over the grid's own types.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::grid::{Cell, OccupancyGrid};

/// Which cells are predicted occupied at each step 1..=horizon.
#[derive(Clone, Debug, PartialEq)]
pub struct Occupancy {
    cells: usize,
    horizon: usize,
    occupied: Vec<bool>,
}

impl Occupancy {
    /// Nothing occupied, over `horizon` steps of a grid of `cells` cells.
    pub fn new(cells: usize, horizon: usize) -> Occupancy {
        Occupancy {
            cells,
            horizon,
            occupied: vec![false; cells * (horizon + 1)],
        }
    }

    /// Nothing occupied again (the memory is kept).
    pub fn clear(&mut self) {
        self.occupied.fill(false);
    }

    /// The steps predicted.
    pub fn horizon(&self) -> usize {
        self.horizon
    }

    /// Marks cell `index` occupied at `step` (ignored beyond the horizon).
    pub fn mark(&mut self, step: usize, index: usize) {
        if step <= self.horizon {
            self.occupied[step * self.cells + index] = true;
        }
    }

    /// Whether cell `index` is predicted occupied at `step` (never beyond the horizon).
    pub fn at(&self, step: usize, index: usize) -> bool {
        step <= self.horizon && self.occupied[step * self.cells + index]
    }
}

/// The search's memory, kept between plans: entries are valid only under the current
/// generation, so a new plan starts without clearing anything.
#[derive(Clone, Debug, Default)]
pub struct Planner {
    came_from: Vec<u32>,
    cost: Vec<u32>,
    stamp: Vec<u32>,
    generation: u32,
    open: BinaryHeap<(Reverse<u32>, Reverse<u32>)>,
}

/// The state a state was reached from (itself for the start), under the current generation.
struct Visited<'a> {
    came_from: &'a mut [u32],
    cost: &'a mut [u32],
    stamp: &'a mut [u32],
    generation: u32,
}

impl Visited<'_> {
    fn get(&self, s: usize) -> Option<usize> {
        (self.stamp[s] == self.generation).then(|| self.came_from[s] as usize)
    }

    /// The cheapest cost found to `s` so far (`u32::MAX`: not reached).
    fn cost(&self, s: usize) -> u32 {
        if self.stamp[s] == self.generation {
            self.cost[s]
        } else {
            u32::MAX
        }
    }

    fn set(&mut self, s: usize, from: usize, cost: u32) {
        self.stamp[s] = self.generation;
        self.came_from[s] = from as u32;
        self.cost[s] = cost;
    }

    /// The cells from the start to state `s` (one per step), then downhill on the static
    /// steps to the goal `distance` beyond the horizon to `goal` (a cell entered after one
    /// whose distance is its own plus its `duration`); `None` if that descent is cut off.
    fn path_to(
        &self,
        s: usize,
        grid: &OccupancyGrid,
        distance: &[u32],
        duration: &impl Fn(usize) -> usize,
        goal: Cell,
    ) -> Option<Vec<Cell>> {
        let n = grid.cols() * grid.rows();
        let cell = grid.cell_of_index(s % n);
        let mut cells = vec![cell];
        let mut at = s;
        while let Some(from) = self.get(at).filter(|f| *f != at) {
            at = from;
            cells.push(grid.cell_of_index(at % n));
        }
        cells.reverse();
        let mut last = cell;
        while last != goal {
            let here = distance[grid.index(last)];
            last = grid.free_neighbours(last).find(|c| {
                let j = grid.index(*c);
                distance[j] != u32::MAX && distance[j] + duration(j) as u32 == here
            })?;
            cells.push(last);
        }
        Some(cells)
    }

    /// Records waiting in cell `index` over `steps` after state `s` (reached at cost `g`),
    /// each step costing one plus `extra(step, index)`, where that is cheaper than what was
    /// known; returns the last state of the wait (`s` itself for no steps).
    fn waits(
        &mut self,
        s: usize,
        g: u32,
        index: usize,
        steps: std::ops::RangeInclusive<usize>,
        n: usize,
        extra: &impl Fn(usize, usize) -> u32,
    ) -> usize {
        let (mut from, mut waited) = (s, g);
        for k in steps {
            let wait = k * n + index;
            waited += 1 + extra(k, index);
            if self.cost(wait) > waited {
                self.set(wait, from, waited);
            }
            from = wait;
        }
        from
    }

    /// Whether state `s` was reached by waiting in its cell ever since the start (of `n`
    /// cells per step).
    fn only_waited(&self, s: usize, n: usize) -> bool {
        let index = s % n;
        let mut at = s;
        loop {
            match self.get(at) {
                Some(from) if from == at => break true,
                Some(from) if from % n == index => at = from,
                _ => break false,
            }
        }
    }
}

impl Planner {
    /// A planner with no memory yet.
    pub fn new() -> Planner {
        Planner::default()
    }

    /// Room for `states` (cell, step) states, all unvisited: a new generation of the stamps
    /// (they are cleared only when the generation wraps round).
    fn begin(&mut self, states: usize) {
        if self.stamp.len() < states {
            self.stamp = vec![0; states];
            self.came_from = vec![0; states];
            self.cost = vec![0; states];
            self.generation = 0;
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamp.fill(0);
            self.generation = 1;
        }
    }

    /// The cheapest way from `start` to `goal` (one entry per step, so a wait or a slow move
    /// repeats a cell), avoiding `occupancy`; after the horizon it follows the static quickest
    /// way down `distance` (the steps to the goal). Entering the cell of row-major index `j`
    /// takes `duration(j)` steps (at least one), each costing one plus `extra(step, j)`. A
    /// first move into `next` may only start after `turn_steps(next)` steps in `start`
    /// (turning in place toward it). `None` when every way is blocked within the horizon.
    #[allow(clippy::too_many_arguments)]
    pub fn plan(
        &mut self,
        grid: &OccupancyGrid,
        distance: &[u32],
        occupancy: &Occupancy,
        start: Cell,
        goal: Cell,
        turn_steps: impl Fn(Cell) -> usize,
        duration: impl Fn(usize) -> usize,
        extra: impl Fn(usize, usize) -> u32,
    ) -> Option<Vec<Cell>> {
        let n = grid.cols() * grid.rows();
        let horizon = occupancy.horizon();
        self.begin(n * (horizon + 1));
        let mut visited = Visited {
            came_from: &mut self.came_from,
            cost: &mut self.cost,
            stamp: &mut self.stamp,
            generation: self.generation,
        };
        let open = &mut self.open;
        open.clear();
        let state = |index: usize, step: usize| step * n + index;
        let d0 = *distance.get(grid.index(start))?;
        if d0 == u32::MAX {
            return None;
        }
        let first = state(grid.index(start), 0);
        visited.set(first, first, 0);
        open.push((Reverse(d0), Reverse(first as u32)));
        while let Some((Reverse(f), Reverse(s))) = open.pop() {
            let s = s as usize;
            let (step, index) = (s / n, s % n);
            let g = visited.cost(s);
            // Reached more cheaply since it was queued.
            if f > g + distance[index] {
                continue;
            }
            let cell = grid.cell_of_index(index);
            if cell == goal || step == horizon {
                return visited.path_to(s, grid, distance, &duration, goal);
            }
            // Still in the start cell since the start (only waits so far)?
            let at_start = cell == start && visited.only_waited(s, n);
            let moves = grid.free_neighbours(cell).chain(std::iter::once(cell));
            for next in moves {
                let j = grid.index(next);
                if distance[j] == u32::MAX {
                    continue;
                }
                // Turning toward `next` first: the move starts later.
                let delay = if at_start && next != start {
                    turn_steps(next)
                } else {
                    0
                };
                let depart = step + delay;
                if depart >= horizon {
                    continue;
                }
                // In `next` from the step after departing until arriving (cut at the horizon).
                let enter = if next == cell { 1 } else { duration(j).max(1) };
                let arrive = (depart + enter).min(horizon);
                // Swapping cells with something coming the other way is a collision too.
                let swap =
                    next != cell && occupancy.at(depart, j) && occupancy.at(depart + 1, index);
                if swap
                    || (step + 1..=depart).any(|k| occupancy.at(k, index))
                    || (depart + 1..=arrive).any(|k| occupancy.at(k, j))
                {
                    continue;
                }
                let cost_in = |i: usize, steps: std::ops::RangeInclusive<usize>| -> u32 {
                    steps.map(|k| 1 + extra(k, i)).sum()
                };
                let cost =
                    g + cost_in(index, step + 1..=depart) + cost_in(j, depart + 1..=depart + enter);
                let to = state(j, arrive);
                if visited.cost(to) <= cost {
                    continue;
                }
                // The turning steps are waits in the start cell, the slow move's steps but
                // its last are spent in `next`.
                let mut from = visited.waits(s, g, index, step + 1..=depart, n, &extra);
                let entered = visited.cost(from) + 1 + extra(depart + 1, j);
                if depart + 1 < arrive {
                    let first_in = state(j, depart + 1);
                    if visited.cost(first_in) > entered {
                        visited.set(first_in, from, entered);
                    }
                    from = visited.waits(first_in, entered, j, depart + 2..=arrive - 1, n, &extra);
                }
                visited.set(to, from, cost);
                open.push((Reverse(cost + distance[j]), Reverse(to as u32)));
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::distances_from;

    fn corridor() -> OccupancyGrid {
        // 7 x 3, the middle row a corridor, the others walls but for a bay above column 3.
        let mut blocked = vec![true; 21];
        for col in 0..7 {
            blocked[7 + col] = false;
        }
        blocked[14 + 3] = false;
        OccupancyGrid::from_blocked(7, 3, 1.0, blocked)
    }

    #[test]
    fn with_nothing_predicted_it_is_the_static_shortest_path() {
        let grid = corridor();
        let goal = Cell::new(6, 1);
        let d = distances_from(&grid, goal);
        let path = Planner::new()
            .plan(
                &grid,
                &d,
                &Occupancy::new(21, 8),
                Cell::new(0, 1),
                goal,
                |_| 0,
                |_| 1,
                |_, _| 0,
            )
            .unwrap();
        assert_eq!(path.len(), 7);
        assert_eq!(path.last(), Some(&goal));
    }

    #[test]
    fn it_waits_in_the_bay_for_a_mover_coming_down_the_corridor() {
        let grid = corridor();
        let goal = Cell::new(6, 1);
        let d = distances_from(&grid, goal);
        // A mover comes from the east end one cell per step: at step k in column 6 - k.
        let mut occupancy = Occupancy::new(21, 8);
        for step in 1..=6 {
            occupancy.mark(step, grid.index(Cell::new(6 - step as u16, 1)));
        }
        let path = Planner::new()
            .plan(
                &grid,
                &d,
                &occupancy,
                Cell::new(1, 1),
                goal,
                |_| 0,
                |_| 1,
                |_, _| 0,
            )
            .unwrap();
        // No cell is occupied when the rover is in it.
        for (step, cell) in path.iter().enumerate() {
            assert!(
                !occupancy.at(step, grid.index(*cell)),
                "step {step}: {cell:?}"
            );
        }
        assert!(
            path.contains(&Cell::new(3, 2)),
            "steps into the bay: {path:?}"
        );
        assert_eq!(path.last(), Some(&goal));
    }

    #[test]
    fn turning_first_delays_the_first_move() {
        let grid = corridor();
        let goal = Cell::new(6, 1);
        let d = distances_from(&grid, goal);
        // Facing away from the goal: two steps of turning before the first move.
        let path = Planner::new()
            .plan(
                &grid,
                &d,
                &Occupancy::new(21, 8),
                Cell::new(0, 1),
                goal,
                |_| 2,
                |_| 1,
                |_, _| 0,
            )
            .unwrap();
        assert_eq!(
            &path[..4],
            &[
                Cell::new(0, 1),
                Cell::new(0, 1),
                Cell::new(0, 1),
                Cell::new(1, 1)
            ]
        );
        assert_eq!(path.len(), 9);
    }

    /// A 5 x 3 field whose middle row is open in columns 1 to 3 only: from (2, 0) to (2, 2)
    /// straight through (2, 1) in two moves, or round by (1, 1) or (3, 1) in four.
    fn gap_field() -> OccupancyGrid {
        let mut blocked = vec![false; 15];
        blocked[5] = true;
        blocked[9] = true;
        OccupancyGrid::from_blocked(5, 3, 1.0, blocked)
    }

    #[test]
    fn a_costly_cell_is_crossed_when_the_detour_costs_more_and_avoided_when_it_costs_less() {
        let grid = gap_field();
        let (start, goal) = (Cell::new(2, 0), Cell::new(2, 2));
        let d = distances_from(&grid, goal);
        let gap = grid.index(Cell::new(2, 1));
        let plan = |extra: u32| {
            Planner::new()
                .plan(
                    &grid,
                    &d,
                    &Occupancy::new(15, 8),
                    start,
                    goal,
                    |_| 0,
                    |_| 1,
                    |_, i| if i == gap { extra } else { 0 },
                )
                .unwrap()
        };
        // One extra move's cost in the gap: still cheaper than the two-move detour.
        let straight = plan(1);
        assert_eq!(straight, vec![start, Cell::new(2, 1), goal]);
        // Three: the detour (four moves, cost four) beats the gap (two moves, cost five).
        let round = plan(3);
        assert_eq!(round.len(), 5, "{round:?}");
        assert!(!round.contains(&Cell::new(2, 1)), "{round:?}");
        assert_eq!(round.last(), Some(&goal));
    }

    #[test]
    fn a_slow_cell_takes_its_steps_and_is_avoided_when_the_detour_is_quicker() {
        let grid = gap_field();
        let (start, goal) = (Cell::new(2, 0), Cell::new(2, 2));
        let gap = grid.index(Cell::new(2, 1));
        let enter =
            |slow: u32| -> Vec<u32> { (0..15).map(|i| if i == gap { slow } else { 1 }).collect() };
        let plan = |slow: u32, occupancy: &Occupancy| {
            let d = crate::grid::entry_costs_to(&grid, goal, &enter(slow));
            Planner::new()
                .plan(
                    &grid,
                    &d,
                    occupancy,
                    start,
                    goal,
                    |_| 0,
                    |i| if i == gap { slow as usize } else { 1 },
                    |_, _| 0,
                )
                .unwrap()
        };
        let free = Occupancy::new(15, 8);
        // Two steps in the gap: three in all, quicker than the four-move detour.
        assert_eq!(
            plan(2, &free),
            vec![start, Cell::new(2, 1), Cell::new(2, 1), goal]
        );
        // Four: the detour is quicker.
        let round = plan(4, &free);
        assert_eq!(round.len(), 5, "{round:?}");
        assert!(!round.contains(&Cell::new(2, 1)), "{round:?}");
        // Something in the gap at step 2 meets a rover still crossing it, though a unit move
        // would have left it by then: the slow rover goes round.
        let mut occupancy = Occupancy::new(15, 8);
        occupancy.mark(2, gap);
        assert_eq!(plan(1, &occupancy)[1], Cell::new(2, 1));
        let round = plan(2, &occupancy);
        for (step, cell) in round.iter().enumerate() {
            assert!(!occupancy.at(step, grid.index(*cell)), "{round:?}");
        }
        assert_eq!(round.len(), 5, "{round:?}");
    }
}
