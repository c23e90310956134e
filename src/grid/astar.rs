//! One A* on the 4-connected grid, two ways: with unit move costs and the Manhattan heuristic
//! (admissible and consistent there), so the path it returns is a shortest one, the optimum
//! planners are judged by; and on a world with terrain cost-aware, so its path is a fastest one
//! (each move costs the seconds to cross the cell entered; the heuristic, the Manhattan metres
//! at the fastest ground's pace, is admissible and consistent). Also the breadth-first
//! distance field from one cell (generators, guided inputs).

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

use super::{Cell, CellCosts, OccupancyGrid};

/// The shortest 4-connected path of free cells from `start` to `goal`, both included,
/// or `None` when the goal cannot be reached. Its length in moves is `len() - 1`.
pub fn shortest_path(grid: &OccupancyGrid, start: Cell, goal: Cell) -> Option<Vec<Cell>> {
    astar(grid, start, goal, |_, _, _| 1u32, |c| c.manhattan(goal))
}

/// The fastest 4-connected path of free cells from `start` to `goal` under `costs`, both
/// included, or `None` when the goal cannot be reached.
pub fn fastest_path(
    grid: &OccupancyGrid,
    costs: &CellCosts,
    start: Cell,
    goal: Cell,
) -> Option<Vec<Cell>> {
    astar(
        grid,
        start,
        goal,
        |from, to, j| Seconds(f64::from(costs.move_seconds(from, to, j))),
        |c| Seconds(f64::from(costs.lower_bound(c, goal))),
    )
}

/// What a path costs in one of the searches: moves or seconds.
trait PathCost: Copy + Ord + std::ops::Add<Output = Self> {
    const ZERO: Self;
}

impl PathCost for u32 {
    const ZERO: u32 = 0;
}

/// A non-negative time in seconds, ordered for the open list.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Seconds(f64);

impl Eq for Seconds {}

impl PartialOrd for Seconds {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Seconds {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0)
    }
}

impl std::ops::Add for Seconds {
    type Output = Seconds;
    fn add(self, other: Seconds) -> Seconds {
        Seconds(self.0 + other.0)
    }
}

impl PathCost for Seconds {
    const ZERO: Seconds = Seconds(0.0);
}

/// A* from `start` to `goal` where the move from a cell into its neighbour (row-major index
/// `j`) costs `step(from, to, j)` and `h` is a consistent lower bound on the cost to the goal.
/// Ties on f are broken by larger g (deeper first) and then by index, so results are stable.
fn astar<C: PathCost>(
    grid: &OccupancyGrid,
    start: Cell,
    goal: Cell,
    step: impl Fn(Cell, Cell, usize) -> C,
    h: impl Fn(Cell) -> C,
) -> Option<Vec<Cell>> {
    if grid.is_blocked(start) || grid.is_blocked(goal) {
        return None;
    }
    let n = grid.cols() * grid.rows();
    let mut cost: Vec<Option<C>> = vec![None; n];
    let mut came_from = vec![usize::MAX; n];
    let mut open = BinaryHeap::new();
    cost[grid.index(start)] = Some(C::ZERO);
    open.push((Reverse(h(start)), C::ZERO, Reverse(grid.index(start))));
    while let Some((_, g, Reverse(i))) = open.pop() {
        let cell = grid.cell_of_index(i);
        if cell == goal {
            return Some(walk_back(grid, &came_from, i));
        }
        if cost[i].is_some_and(|c| g > c) {
            continue;
        }
        for next in grid.free_neighbours(cell) {
            let j = grid.index(next);
            let through = g + step(cell, next, j);
            if cost[j].is_none_or(|c| through < c) {
                cost[j] = Some(through);
                came_from[j] = i;
                open.push((Reverse(through + h(next)), through, Reverse(j)));
            }
        }
    }
    None
}

/// The path that ends at row-major index `end`, following `came_from` back to its start.
fn walk_back(grid: &OccupancyGrid, came_from: &[usize], end: usize) -> Vec<Cell> {
    let mut path = vec![grid.cell_of_index(end)];
    let mut at = end;
    while came_from[at] != usize::MAX {
        at = came_from[at];
        path.push(grid.cell_of_index(at));
    }
    path.reverse();
    path
}

/// Moves from `from` to every cell over free 4-neighbours, by breadth-first search
/// (`u32::MAX`: unreachable; a blocked `from` reaches nothing).
pub fn distances_from(grid: &OccupancyGrid, from: Cell) -> Vec<u32> {
    let mut distance = vec![u32::MAX; grid.cols() * grid.rows()];
    if grid.is_blocked(from) {
        return distance;
    }
    let mut queue = std::collections::VecDeque::new();
    distance[grid.index(from)] = 0;
    queue.push_back(from);
    while let Some(cell) = queue.pop_front() {
        let d = distance[grid.index(cell)];
        for next in grid.free_neighbours(cell) {
            let slot = &mut distance[grid.index(next)];
            if *slot == u32::MAX {
                *slot = d + 1;
                queue.push_back(next);
            }
        }
    }
    distance
}

/// The cost of the cheapest way from every cell to `to` over free 4-neighbours when entering
/// the cell of row-major index `j` costs `enter[j]` (at least one), by Dijkstra's algorithm
/// (`u32::MAX`: unreachable; a blocked `to` is reached from nowhere). With every entry one it
/// is the breadth-first moves of [`distances_from`].
pub fn entry_costs_to(grid: &OccupancyGrid, to: Cell, enter: &[u32]) -> Vec<u32> {
    let mut cost = vec![u32::MAX; grid.cols() * grid.rows()];
    if grid.is_blocked(to) {
        return cost;
    }
    let mut open = BinaryHeap::new();
    cost[grid.index(to)] = 0;
    open.push(Reverse((0u32, grid.index(to))));
    while let Some(Reverse((c, i))) = open.pop() {
        if c > cost[i] {
            continue;
        }
        let cell = grid.cell_of_index(i);
        // Reaching `cell` from a neighbour costs entering `cell`.
        let through = c + enter[i].max(1);
        for next in grid.free_neighbours(cell) {
            let j = grid.index(next);
            if through < cost[j] {
                cost[j] = through;
                open.push(Reverse((through, j)));
            }
        }
    }
    cost
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid_from(rows_top_first: &[&str]) -> OccupancyGrid {
        let rows = rows_top_first.len();
        let cols = rows_top_first[0].len();
        let mut blocked = vec![false; cols * rows];
        for (k, line) in rows_top_first.iter().enumerate() {
            let row = rows - 1 - k;
            for (col, ch) in line.bytes().enumerate() {
                blocked[row * cols + col] = ch == b'#';
            }
        }
        OccupancyGrid::from_blocked(cols, rows, 1.0, blocked)
    }

    #[test]
    fn finds_the_detour_around_a_wall() {
        let grid = grid_from(&["....", ".##.", ".#..", "...."]);
        let path = shortest_path(&grid, Cell::new(0, 0), Cell::new(2, 1)).unwrap();
        assert_eq!(path.len() - 1, 3, "{path:?}");
        assert!(path.windows(2).all(|w| w[0].manhattan(w[1]) == 1));
        assert!(path.iter().all(|c| !grid.is_blocked(*c)));
    }

    #[test]
    fn walled_off_goal_is_unreachable() {
        let grid = grid_from(&["..#.", "..#.", "###.", "...."]);
        assert!(shortest_path(&grid, Cell::new(0, 3), Cell::new(3, 3)).is_none());
    }

    #[test]
    fn matches_breadth_first_search_on_a_random_maze() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..50 {
            let (cols, rows) = (rng.random_range(2..15), rng.random_range(2..15));
            let blocked: Vec<bool> = (0..cols * rows)
                .map(|i| i != 0 && i != cols * rows - 1 && rng.random_bool(0.3))
                .collect();
            let grid = OccupancyGrid::from_blocked(cols, rows, 1.0, blocked);
            let (s, g) = (Cell::new(0, 0), Cell::new(cols as u16 - 1, rows as u16 - 1));
            let mut dist = vec![u32::MAX; cols * rows];
            let mut queue = std::collections::VecDeque::from([s]);
            dist[0] = 0;
            while let Some(c) = queue.pop_front() {
                for n in grid.free_neighbours(c) {
                    if dist[grid.index(n)] == u32::MAX {
                        dist[grid.index(n)] = dist[grid.index(c)] + 1;
                        queue.push_back(n);
                    }
                }
            }
            let bfs = dist[grid.index(g)];
            match shortest_path(&grid, s, g) {
                Some(p) => assert_eq!((p.len() - 1) as u32, bfs),
                None => assert_eq!(bfs, u32::MAX),
            }
        }
    }

    #[test]
    fn entry_costs_are_the_breadth_first_moves_at_one_and_a_fixed_point_otherwise() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for _ in 0..40 {
            let (cols, rows) = (rng.random_range(2..12), rng.random_range(2..12));
            let blocked: Vec<bool> = (0..cols * rows).map(|_| rng.random_bool(0.25)).collect();
            let grid = OccupancyGrid::from_blocked(cols, rows, 1.0, blocked);
            let to = Cell::new(
                rng.random_range(0..cols as u16),
                rng.random_range(0..rows as u16),
            );
            let ones = vec![1; cols * rows];
            assert_eq!(entry_costs_to(&grid, to, &ones), distances_from(&grid, to));
            // Random entry costs: relaxing every move until nothing changes gives the same.
            let enter: Vec<u32> = (0..cols * rows).map(|_| rng.random_range(1..6)).collect();
            let mut cost = vec![u32::MAX; cols * rows];
            if !grid.is_blocked(to) {
                cost[grid.index(to)] = 0;
            }
            let mut changed = true;
            while changed {
                changed = false;
                for i in 0..cols * rows {
                    let cell = grid.cell_of_index(i);
                    if grid.is_blocked(cell) || cost[i] == u32::MAX {
                        continue;
                    }
                    for next in grid.free_neighbours(cell) {
                        let j = grid.index(next);
                        if cost[i] + enter[i] < cost[j] {
                            cost[j] = cost[i] + enter[i];
                            changed = true;
                        }
                    }
                }
            }
            assert_eq!(entry_costs_to(&grid, to, &enter), cost);
        }
    }
}
