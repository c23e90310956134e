#!/usr/bin/env python3
"""Generate the "any-world" set: 24 procedurally built world files (RON) in 12 families.

The set is for tuning a path planner's default training settings on one half of the
worlds ("tune") and for reporting on the other half ("report") without the reported
numbers having been seen while tuning. Every family has two variants, "a" and "b", built
from different seeds and on different grids (sizes from 10 x 10 to 50 x 50 cells, cells of
0.5 m, 1.0 m and 1.5 m, some grids non-square):

     1 rocks       scattered convex rocks (hulls of 5-8 random points) and boulders, ~15-25% blocked
     2 orchard     lines of trees with gaps and a few missing trees
     3 maze        a braided maze on a coarse lattice, corridors 2 cells wide
     4 rooms       3 x 3 or 2 x 3 rooms, walls with doorways
     5 u-traps     U-shaped pens open toward the start, across the line to the goal
     6 serpentine  long walls with gaps at alternating ends: a zig-zag far longer than the width
     7 corridor    one narrow (2-cell) winding corridor through mostly blocked space
     8 open        an open field with very few obstacles
     9 dense       ~30-35% blocked by small rotated boxes and discs
    10 slalom      fences with offset gates
    11 mixed       a non-square field of mixed shapes: walls, sheds, rocks, trees
    12 rings       nested rings with openings (a) / a square spiral (b), goal in the centre

Split rule (fixed here, never chosen from results): with the families numbered 1-12 as
above, variant "a" of an odd-numbered family goes to tune and its variant "b" to report;
for an even-numbered family it is the other way round (a -> report, b -> tune). So each set
holds exactly one variant of every family, and the grid sizes alternate between the sets.

Output: worlds/any-world/tune/<name>.ron and worlds/any-world/report/<name>.ron, with
names such as "rocks-a" (the name in the file equals its stem).

Determinism: every world is drawn from its own random.Random(seed * 1000 + attempt) and all
coordinates are written with 2 decimals, so running the script twice gives identical bytes.
Generation does not need the simulator: the script carries its own model of the grid
rasteriser (docs/world-format.md, "Rasterisation": g = max(0, radius + margin - half the
shorter cell side); a cell is blocked when an obstacle overlaps its open square, or for
g > 0 comes closer than g, border ring included) and a breadth-first shortest path. A drawn
world is kept only when, under that model, the start and goal cells are free and joined, the
rover's disc at the start touches nothing, the shortest path is at least the grid's width
and below 200 moves, and the family's own bounds hold (e.g. the blocked share); otherwise
the next attempt (sub-seed) is drawn. Random obstacles that would block a cell near the
start or goal, or cut the start off from the goal, are dropped as they are placed.

Usage (from the repository root):

    python3 scripts/any-world-set.py                      # write the 24 worlds
    python3 scripts/any-world-set.py --long               # ... and the 4 long tuning worlds
    python3 scripts/any-world-set.py --fresh              # ... and the 24 fresh report worlds
    python3 scripts/any-world-set.py --check BIN          # ... then run `BIN grid --world F --json`
                                                          #     on each file, compare with the model
                                                          #     and print a table
    python3 scripts/any-world-set.py --check BIN --readme # ... and also write worlds/any-world/README.md
                                                          #     with the table from the simulator's output

BIN is a built rover-sim binary (e.g. target/release/rover-sim). With --check the script
exits with status 1 if the simulator rejects a file or disagrees with the model about the
blocked cells or the shortest path. --out DIR writes the set somewhere else.
"""

import argparse
import json
import math
import os
import random
import subprocess
import sys
from collections import deque

MAX_PATH = 199  # A* length must stay below 200 moves
MAX_ATTEMPTS = 400
EPS = 1e-9


# --------------------------------------------------------------------------------------
# Numbers and shapes
# --------------------------------------------------------------------------------------

def r2(v):
    """Round to the 2 decimals that are written, never giving -0.0."""
    return round(v, 2) + 0.0


def fmt(v):
    return "%.2f" % v


def cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def convex_hull(points):
    """Monotone chain; counter-clockwise, collinear points dropped."""
    pts = sorted(set(points))
    if len(pts) < 3:
        return pts
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= EPS:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= EPS:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def strictly_convex(pts, min_turn=1e-3, min_edge=0.05):
    n = len(pts)
    if n < 3:
        return False
    for i in range(n):
        a, b, c = pts[i], pts[(i + 1) % n], pts[(i + 2) % n]
        if math.hypot(b[0] - a[0], b[1] - a[1]) < min_edge:
            return False
        if cross(a, b, c) <= min_turn:  # counter-clockwise, every turn to the left
            return False
    return True


class Box:
    kind = "Box"

    def __init__(self, cx, cy, hx, hy, angle=0.0):
        self.cx, self.cy, self.hx, self.hy, self.angle = r2(cx), r2(cy), r2(hx), r2(hy), r2(angle)
        c, s = math.cos(self.angle), math.sin(self.angle)
        self.poly = [(self.cx + c * dx - s * dy, self.cy + s * dx + c * dy)
                     for dx, dy in ((-self.hx, -self.hy), (self.hx, -self.hy),
                                    (self.hx, self.hy), (-self.hx, self.hy))]

    def ron(self):
        return "Box(center: (%s, %s), half_extents: (%s, %s), angle: %s)" % (
            fmt(self.cx), fmt(self.cy), fmt(self.hx), fmt(self.hy), fmt(self.angle))

    def bbox(self):
        xs = [p[0] for p in self.poly]
        ys = [p[1] for p in self.poly]
        return min(xs), min(ys), max(xs), max(ys)


class Circle:
    kind = "Circle"

    def __init__(self, cx, cy, r):
        self.cx, self.cy, self.r = r2(cx), r2(cy), r2(r)
        self.poly = None

    def ron(self):
        return "Circle(center: (%s, %s), radius: %s)" % (fmt(self.cx), fmt(self.cy), fmt(self.r))

    def bbox(self):
        return self.cx - self.r, self.cy - self.r, self.cx + self.r, self.cy + self.r


class Polygon:
    kind = "Polygon"

    def __init__(self, pts):
        self.poly = list(pts)

    def ron(self):
        return "Polygon(points: [%s])" % ", ".join(
            "(%s, %s)" % (fmt(x), fmt(y)) for x, y in self.poly)

    def bbox(self):
        xs = [p[0] for p in self.poly]
        ys = [p[1] for p in self.poly]
        return min(xs), min(ys), max(xs), max(ys)


def make_polygon(points):
    """Convex hull of the points, rounded; None if the rounded hull is not strictly convex."""
    hull = convex_hull([(r2(x), r2(y)) for x, y in points])
    if not strictly_convex(hull):
        return None
    return Polygon(hull)


def random_rock(rng, cx, cy, radius):
    """Convex hull of 5-8 random points around (cx, cy)."""
    for _ in range(20):
        n = rng.randint(5, 8)
        pts = []
        for _ in range(n):
            a = rng.uniform(0.0, 2.0 * math.pi)
            d = radius * rng.uniform(0.45, 1.0)
            pts.append((cx + d * math.cos(a), cy + d * math.sin(a)))
        poly = make_polygon(pts)
        if poly is not None:
            return poly
    return None


# --------------------------------------------------------------------------------------
# Geometry for the rasteriser model
# --------------------------------------------------------------------------------------

def project(poly, ax, ay):
    vals = [p[0] * ax + p[1] * ay for p in poly]
    return min(vals), max(vals)


def sat_overlap(pa, pb):
    """Smallest projection overlap over the edge normals of two convex polygons
    (> 0: interiors intersect; 0: touching; < 0: apart)."""
    best = float("inf")
    for poly in (pa, pb):
        n = len(poly)
        for i in range(n):
            x0, y0 = poly[i]
            x1, y1 = poly[(i + 1) % n]
            ax, ay = y1 - y0, x0 - x1
            ln = math.hypot(ax, ay)
            ax, ay = ax / ln, ay / ln
            a0, a1 = project(pa, ax, ay)
            b0, b1 = project(pb, ax, ay)
            best = min(best, min(a1, b1) - max(a0, b0))
    return best


def point_seg_dist(p, a, b):
    dx, dy = b[0] - a[0], b[1] - a[1]
    ll = dx * dx + dy * dy
    t = 0.0 if ll == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / ll))
    return math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy)


def poly_poly_dist(pa, pb):
    if sat_overlap(pa, pb) >= -EPS:
        return 0.0
    best = float("inf")
    for p, q in ((pa, pb), (pb, pa)):
        for v in p:
            for i in range(len(q)):
                best = min(best, point_seg_dist(v, q[i], q[(i + 1) % len(q)]))
    return best


def point_rect_dist(px, py, x0, y0, x1, y1):
    dx = max(x0 - px, 0.0, px - x1)
    dy = max(y0 - py, 0.0, py - y1)
    return math.hypot(dx, dy)


def point_shape_dist(px, py, ob):
    if ob.poly is None:
        return math.hypot(px - ob.cx, py - ob.cy) - ob.r
    poly = ob.poly
    n = len(poly)
    inside = all(cross(poly[i], poly[(i + 1) % n], (px, py)) > 0 for i in range(n)) or \
        all(cross(poly[i], poly[(i + 1) % n], (px, py)) < 0 for i in range(n))
    if inside:
        return 0.0
    return min(point_seg_dist((px, py), poly[i], poly[(i + 1) % n]) for i in range(n))


# --------------------------------------------------------------------------------------
# World, rasteriser model, shortest path
# --------------------------------------------------------------------------------------

class World:
    def __init__(self, name, cols, rows, cell, start, goal, small_rover=False):
        self.name = name
        self.cols, self.rows, self.cell = cols, rows, cell
        self.width, self.height = cols * cell, rows * cell
        self.start_cell, self.goal_cell = start, goal
        if small_rover:
            self.radius, self.margin = 0.2, 0.05
        else:
            self.radius, self.margin = 0.3, 0.1
        self.small_rover = small_rover
        self.g = max(0.0, self.radius + self.margin - cell / 2.0)
        self.obstacles = []  # list of (comment or None, obstacle)
        self.comment = []
        self.blocked = set()
        if self.g > 0:
            for c in range(cols):
                self.blocked.add((c, 0))
                self.blocked.add((c, rows - 1))
            for r in range(rows):
                self.blocked.add((0, r))
                self.blocked.add((cols - 1, r))

    # points
    def centre(self, c, r):
        return ((c + 0.5) * self.cell, (r + 0.5) * self.cell)

    @property
    def start(self):
        return self.centre(*self.start_cell)

    @property
    def goal(self):
        return self.centre(*self.goal_cell)

    # rasterising
    def cells_of(self, ob):
        w = h = self.cell
        g = self.g
        x0, y0, x1, y1 = ob.bbox()
        c0 = max(0, int(math.floor((x0 - g) / w)) - 1)
        c1 = min(self.cols - 1, int(math.floor((x1 + g) / w)) + 1)
        r0 = max(0, int(math.floor((y0 - g) / h)) - 1)
        r1 = min(self.rows - 1, int(math.floor((y1 + g) / h)) + 1)
        out = set()
        for c in range(c0, c1 + 1):
            for r in range(r0, r1 + 1):
                sx0, sy0, sx1, sy1 = c * w, r * h, (c + 1) * w, (r + 1) * h
                if ob.poly is None:
                    d = point_rect_dist(ob.cx, ob.cy, sx0, sy0, sx1, sy1)
                    hit = d < ob.r - EPS if g == 0 else d - ob.r < g
                else:
                    sq = [(sx0, sy0), (sx1, sy0), (sx1, sy1), (sx0, sy1)]
                    if g == 0:
                        hit = sat_overlap(sq, ob.poly) > EPS
                    else:
                        hit = poly_poly_dist(sq, ob.poly) < g
                if hit:
                    out.add((c, r))
        return out

    def add(self, ob, note=None):
        self.obstacles.append((note, ob))
        self.blocked |= self.cells_of(ob)

    def try_add(self, ob, keep_out=(), note=None):
        """Add ob unless it blocks a keep-out cell or cuts the start off from the goal."""
        cells = self.cells_of(ob)
        if any(k in cells for k in keep_out):
            return False
        new = cells - self.blocked
        if not new:
            return False
        if self.path_length(self.blocked | new) is None:
            return False
        self.obstacles.append((note, ob))
        self.blocked |= new
        return True

    def path_length(self, blocked=None):
        blocked = self.blocked if blocked is None else blocked
        s, t = self.start_cell, self.goal_cell
        if s in blocked or t in blocked:
            return None
        dist = {s: 0}
        q = deque([s])
        while q:
            c, r = q.popleft()
            if (c, r) == t:
                return dist[(c, r)]
            for nc, nr in ((c + 1, r), (c - 1, r), (c, r + 1), (c, r - 1)):
                if 0 <= nc < self.cols and 0 <= nr < self.rows and (nc, nr) not in blocked \
                        and (nc, nr) not in dist:
                    dist[(nc, nr)] = dist[(c, r)] + 1
                    q.append((nc, nr))
        return None

    def ratio(self):
        return len(self.blocked) / float(self.cols * self.rows)

    def near(self, cell, k=1):
        c0, r0 = cell
        return [(c, r) for c in range(c0 - k, c0 + k + 1) for r in range(r0 - k, r0 + k + 1)]

    def keep_out(self, k=1):
        return self.near(self.start_cell, k) + self.near(self.goal_cell, k)

    def rover_clear(self):
        sx, sy = self.start
        R = self.radius
        if sx - R <= 0 or sy - R <= 0 or sx + R >= self.width or sy + R >= self.height:
            return False
        return all(point_shape_dist(sx, sy, ob) > R + 0.01 for _, ob in self.obstacles)

    # cell masks as boxes
    def add_cells(self, cells, note=None, inset=0.05):
        """Cover a set of cells with as few axis-aligned boxes as a greedy merge finds; each
        box is inset by `inset` m so that it blocks exactly its cells (when g = 0)."""
        left = set(cells)
        first = True
        for r in range(self.rows):
            c = 0
            while c < self.cols:
                if (c, r) not in left:
                    c += 1
                    continue
                c1 = c
                while (c1 + 1, r) in left:
                    c1 += 1
                r1 = r
                while all((x, r1 + 1) in left for x in range(c, c1 + 1)):
                    r1 += 1
                for x in range(c, c1 + 1):
                    for y in range(r, r1 + 1):
                        left.discard((x, y))
                self.add(self.cell_box(c, r, c1, r1, inset), note if first else None)
                first = False
                c = c1 + 1

    def cell_box(self, c0, r0, c1, r1, inset=0.05):
        w = self.cell
        return Box((c0 + c1 + 1) / 2.0 * w, (r0 + r1 + 1) / 2.0 * w,
                   (c1 - c0 + 1) / 2.0 * w - inset, (r1 - r0 + 1) / 2.0 * w - inset)

    # output
    def ron(self):
        out = ["// %s" % line for line in self.comment]
        out.append("World(")
        out.append('    name: "%s",' % self.name)
        out.append("    size: (%s, %s)," % (fmt(self.width), fmt(self.height)))
        out.append("    grid: (cols: %d, rows: %d)," % (self.cols, self.rows))
        out.append("    start: (%s, %s)," % tuple(fmt(v) for v in self.start))
        out.append("    goal: (%s, %s)," % tuple(fmt(v) for v in self.goal))
        if self.small_rover:
            out.append("    rover: (radius: %s, margin: %s)," % (fmt(self.radius), fmt(self.margin)))
        out.append("    obstacles: [")
        for note, ob in self.obstacles:
            if note:
                out.append("        // %s" % note)
            out.append("        %s," % ob.ron())
        out.append("    ],")
        out.append(")")
        return "\n".join(out) + "\n"


# --------------------------------------------------------------------------------------
# Helpers shared by the families
# --------------------------------------------------------------------------------------

def scatter(w, rng, target, max_tries, shape_fn, keep_out):
    """Place shapes from shape_fn(rng, w) until the blocked share reaches target."""
    tries = 0
    while w.ratio() < target and tries < max_tries:
        tries += 1
        ob = shape_fn(rng, w)
        if ob is not None:
            w.try_add(ob, keep_out)


def random_point(rng, w, pad=0.0):
    return rng.uniform(pad, w.width - pad), rng.uniform(pad, w.height - pad)


def rock_or_boulder(rng, w, big=(0.8, 2.2), boulder_share=0.3):
    x, y = random_point(rng, w)
    size = rng.uniform(*big) * w.cell
    if rng.random() < boulder_share:
        return Circle(x, y, size * 0.7)
    return random_rock(rng, x, y, size)


def coarse_maze(rng, m, n, braid=0.0):
    """Randomised depth-first maze on m x n coarse cells; returns the set of open passages
    (frozenset of two coarse cells). With braid > 0, that share of the remaining walls is
    knocked out as well (loops)."""
    seen = {(0, 0)}
    stack = [(0, 0)]
    passages = set()
    while stack:
        x, y = stack[-1]
        nbrs = [(x + dx, y + dy) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if 0 <= x + dx < m and 0 <= y + dy < n and (x + dx, y + dy) not in seen]
        if not nbrs:
            stack.pop()
            continue
        nxt = rng.choice(nbrs)
        passages.add(frozenset(((x, y), nxt)))
        seen.add(nxt)
        stack.append(nxt)
    if braid > 0:
        walls = []
        for x in range(m):
            for y in range(n):
                for nb in ((x + 1, y), (x, y + 1)):
                    if nb[0] < m and nb[1] < n and frozenset(((x, y), nb)) not in passages:
                        walls.append(frozenset(((x, y), nb)))
        rng.shuffle(walls)
        for wall in walls[:int(round(braid * len(walls)))]:
            passages.add(wall)
    return passages


def lattice_walls(cols, rows, m, n, passages, pitch=3, lane=2):
    """Blocked cells of a coarse lattice: coarse cell (x, y) is the lane x lane block at
    (pitch*x, pitch*y); the 1-cell lines between blocks are walls except where a passage
    joins two neighbouring coarse cells."""
    blocked = set()
    for c in range(cols):
        for r in range(rows):
            if c % pitch == lane or r % pitch == lane:
                blocked.add((c, r))
    for p in passages:
        (x0, y0), (x1, y1) = sorted(p)
        if y0 == y1:  # east-west neighbours: open the wall column between them
            wc = pitch * x0 + lane
            for r in range(pitch * y0, pitch * y0 + lane):
                blocked.discard((wc, r))
        else:
            wr = pitch * y0 + lane
            for c in range(pitch * x0, pitch * x0 + lane):
                blocked.discard((c, wr))
    return blocked


def coarse_path(passages, a, b):
    prev = {a: None}
    q = deque([a])
    while q:
        u = q.popleft()
        if u == b:
            break
        for p in passages:
            if u in p:
                (v,) = tuple(p - {u})
                if v not in prev:
                    prev[v] = u
                    q.append(v)
    path = [b]
    while prev[path[-1]] is not None:
        path.append(prev[path[-1]])
    return path[::-1]


# --------------------------------------------------------------------------------------
# Families. Each builder gets a fresh World and its rng, fills it, and returns a list of
# one-line description and an extra check (a function of the shortest path length).
# --------------------------------------------------------------------------------------

def build_rocks(w, rng):
    target = rng.uniform(0.17, 0.23)
    scatter(w, rng, target, 3000, rock_or_boulder, w.keep_out(1))
    ok = lambda L: 0.15 <= w.ratio() <= 0.25
    return ["scattered convex rocks (hulls of 5-8 random points) and round boulders"], ok


def build_orchard(w, rng):
    # Tree lines run along the longer side of the arena; the rover crosses them through gaps.
    along_x = w.cols >= w.rows
    n_along, n_across = (w.cols, w.rows) if along_x else (w.rows, w.cols)
    spacing = rng.choice([3, 4])
    lines = list(range(2, n_across - 2, spacing))
    trees = []
    for i, k in enumerate(lines):
        gaps = set()
        n_gaps = rng.choice([1, 1, 2])
        for _ in range(n_gaps):
            g0 = rng.randint(1, n_along - 3)
            gaps.update((g0, g0 + 1))
        for j in range(n_along):
            if j not in gaps:
                trees.append((j, k))
    # A few trees are missing.
    for _ in range(rng.randint(2, 4)):
        trees.pop(rng.randrange(len(trees)))
    first = True
    for j, k in trees:
        c, r = (j, k) if along_x else (k, j)
        x, y = w.centre(c, r)
        jit = 0.03 * w.cell
        x += rng.uniform(-jit, jit)
        y += rng.uniform(-jit, jit)
        rad = rng.uniform(0.30, 0.44) * w.cell
        w.add(Circle(x, y, rad), "Tree lines (one tree per cell), with gaps." if first else None)
        first = False
    ok = lambda L: True
    return ["lines of trees along the long side, one or two gaps per line, a few trees missing"], ok


def build_maze(w, rng):
    m, n = (w.cols + 1) // 3, (w.rows + 1) // 3
    passages = coarse_maze(rng, m, n, braid=0.2)
    w.add_cells(lattice_walls(w.cols, w.rows, m, n, passages), "Maze walls (1 cell thick).")
    ok = lambda L: L >= 1.5 * w.cols
    return ["a braided %d x %d maze, corridors 2 cells wide, a fifth of the walls knocked out" % (m, n)], ok


def split_positions(n_cells, n_rooms):
    return [int(round(i * (n_cells + 1) / float(n_rooms))) - 1 for i in range(1, n_rooms)]


def build_rooms(w, rng, nx, ny):
    xs = split_positions(w.cols, nx)
    ys = split_positions(w.rows, ny)
    xb = [-1] + xs + [w.cols]
    yb = [-1] + ys + [w.rows]
    walls = set()
    for c in xs:
        for r in range(w.rows):
            walls.add((c, r))
    for r in ys:
        for c in range(w.cols):
            walls.add((c, r))
    # Doors: a spanning tree of the rooms plus some extra doors.
    doors = coarse_maze(rng, nx, ny, braid=0.35)
    for p in sorted(doors, key=lambda s: sorted(s)):
        (x0, y0), (x1, y1) = sorted(p)
        width = rng.choice([2, 3])
        if y0 == y1:  # door in the vertical wall at column xs[x0]
            lo, hi = yb[y0] + 2, yb[y0 + 1] - 1 - width  # keep a cell clear of the corners
            s = rng.randint(lo, hi)
            for r in range(s, s + width):
                walls.discard((xs[x0], r))
        else:
            lo, hi = xb[x0] + 2, xb[x0 + 1] - 1 - width
            s = rng.randint(lo, hi)
            for c in range(s, s + width):
                walls.discard((c, ys[y0]))
    w.add_cells(walls, "Walls (1 cell thick) with doorways 2-3 cells wide.")
    ok = lambda L: True
    return ["%d x %d rooms joined by 2-3 cell doorways, start and goal in opposite corner rooms" % (nx, ny)], ok


def build_u_traps(w, rng, n_traps):
    sx, sy = w.start_cell
    gx, gy = w.goal_cell
    taken = set(w.near(w.start_cell, 2) + w.near(w.goal_cell, 2))
    placed = 0
    for i in range(n_traps):
        t = (i + 1) / float(n_traps + 1) + rng.uniform(-0.05, 0.05)
        px, py = sx + t * (gx - sx), sy + t * (gy - sy)
        for _ in range(30):
            hi = max(5, w.cols // 5)
            iw, depth = rng.randint(4, hi), rng.randint(4, hi)
            south = rng.random() < 0.5  # open to the south (else to the west)
            if south:
                c0 = int(round(px - iw / 2.0)) - 1
                c1 = c0 + iw + 1
                r1 = int(round(py + depth / 2.0))
                r0 = r1 - depth
                parts = [(c0, r0, c0, r1), (c1, r0, c1, r1), (c0 + 1, r1, c1 - 1, r1)]
            else:
                r0 = int(round(py - iw / 2.0)) - 1
                r1 = r0 + iw + 1
                c1 = int(round(px + depth / 2.0))
                c0 = c1 - depth
                parts = [(c0, r0, c1, r0), (c0, r1, c1, r1), (c1, r0 + 1, c1, r1 - 1)]
            cells = {(c, r) for a, b, cc, d in parts for c in range(a, cc + 1) for r in range(b, d + 1)}
            halo = {(c + dc, r + dr) for c, r in cells for dc in (-2, -1, 0, 1, 2) for dr in (-2, -1, 0, 1, 2)}
            if min(c for c, _ in cells) < 2 or max(c for c, _ in cells) > w.cols - 3 or \
                    min(r for _, r in cells) < 2 or max(r for _, r in cells) > w.rows - 3:
                continue
            if halo & taken:
                continue
            taken |= cells
            notes = ["U-trap %d, open to the %s: back wall and two sides." % (placed + 1, "south" if south else "west")]
            for k, (a, b, cc, d) in enumerate(parts):
                w.add(w.cell_box(a, b, cc, d), notes[0] if k == 0 else None)
            placed += 1
            break
    # A little loose clutter between the pens.
    before = len(w.obstacles)
    scatter(w, rng, w.ratio() + 0.04, 200,
            lambda rg, ww: rock_or_boulder(rg, ww, big=(0.5, 1.2)), w.keep_out(2))
    if len(w.obstacles) > before:
        w.obstacles[before] = ("Loose rocks and boulders.", w.obstacles[before][1])
    ok = lambda L: placed == n_traps
    return ["%d U-shaped pens open toward the start (south or west) across the start-goal line" % n_traps], ok


def build_serpentine(w, rng):
    # Walls across the width of the field, the gap at alternating ends.
    walls = set()
    r = 2
    side = 0
    while r <= w.rows - 3:
        gap = rng.choice([2, 3])
        for c in range(w.cols):
            if (side == 0 and c >= w.cols - gap) or (side == 1 and c < gap):
                continue
            walls.add((c, r))
        side = 1 - side
        r += rng.choice([3, 3, 4])
    w.add_cells(walls, "Walls across the field, the gap at alternating ends.")
    # The goal sits at the far end of the top lane from where the last gap lets the rover in.
    last_gap_left = side == 0  # 'side' flipped after the last wall
    w.goal_cell = (w.cols - 2, w.rows - 2) if last_gap_left else (1, w.rows - 2)
    ok = lambda L: L > 3 * w.cols
    return ["long walls with a 2-3 cell gap at alternating ends force a zig-zag over 3x the width"], ok


def build_corridor(w, rng):
    m, n = (w.cols + 1) // 3, (w.rows + 1) // 3
    passages = coarse_maze(rng, m, n)
    path = coarse_path(passages, (0, 0), (m - 1, n - 1))
    open_cells = set()
    for x, y in path:
        for c in range(3 * x, 3 * x + 2):
            for r in range(3 * y, 3 * y + 2):
                open_cells.add((c, r))
    for a, b in zip(path, path[1:]):
        (x0, y0), (x1, y1) = sorted((a, b))
        if y0 == y1:
            for r in range(3 * y0, 3 * y0 + 2):
                open_cells.add((3 * x0 + 2, r))
        else:
            for c in range(3 * x0, 3 * x0 + 2):
                open_cells.add((c, 3 * y0 + 2))
    rock = {(c, r) for c in range(w.cols) for r in range(w.rows)} - open_cells
    w.add_cells(rock, "Solid rock around the corridor.")
    ok = lambda L: L >= 2.5 * w.cols
    return ["one winding corridor, 2 cells wide and without branches, through solid rock"], ok


def build_open(w, rng, n_obs):
    def small(rg, ww):
        x, y = random_point(rg, ww)
        k = rg.random()
        s = rg.uniform(0.4, 1.5) * ww.cell
        if k < 0.35:
            return Circle(x, y, s * 0.6)
        if k < 0.7:
            return Box(x, y, s, s * rg.uniform(0.3, 0.8), rg.uniform(0.0, math.pi))
        return random_rock(rg, x, y, s)
    tries = 0
    while len(w.obstacles) < n_obs and tries < 500:
        tries += 1
        ob = small(rng, w)
        if ob is not None:
            w.try_add(ob, w.keep_out(2))
    if w.obstacles:
        w.obstacles[0] = ("A few isolated obstacles.", w.obstacles[0][1])
    ok = lambda L: len(w.obstacles) == n_obs and w.ratio() < 0.08
    return ["an open field with very few obstacles"], ok


def build_dense(w, rng):
    target = rng.uniform(0.31, 0.34)

    def small(rg, ww):
        x, y = random_point(rg, ww)
        if rg.random() < 0.4:
            return Circle(x, y, rg.uniform(0.3, 0.8) * ww.cell)
        return Box(x, y, rg.uniform(0.3, 1.0) * ww.cell, rg.uniform(0.2, 0.6) * ww.cell,
                   rg.uniform(0.0, math.pi))
    scatter(w, rng, target, 8000, small, w.keep_out(1))
    if w.obstacles:
        w.obstacles[0] = ("Small rotated boxes and discs.", w.obstacles[0][1])
    ok = lambda L: 0.30 <= w.ratio() <= 0.35
    return ["dense clutter of small rotated boxes and discs, about a third of the cells blocked"], ok


def build_slalom(w, rng):
    # Fences across the short side with one gate each; gates alternate between the
    # two sides of the centre line, with some jitter.
    along_x = w.cols >= w.rows
    n_along, n_across = (w.cols, w.rows) if along_x else (w.rows, w.cols)
    fences = []
    k = rng.randint(4, 5)
    while k <= n_along - 4:
        fences.append(k)
        k += rng.randint(4, 6)
    walls = set()
    for i, k in enumerate(fences):
        gate = rng.choice([2, 3])
        if i % 2 == 0:
            g0 = rng.randint(1, n_across // 3)
        else:
            g0 = rng.randint(n_across - n_across // 3 - gate, n_across - 1 - gate)
        for j in range(n_across):
            if g0 <= j < g0 + gate:
                continue
            walls.add((k, j) if along_x else (j, k))
    w.add_cells(walls, "Fences, each with one gate; the gates alternate sides.")
    ok = lambda L: True
    return ["%d fences across the field, each with a 2-3 cell gate, gates offset to alternate sides" % len(fences)], ok


def build_mixed(w, rng):
    def wall(rg, ww):
        x, y = random_point(rg, ww, 2 * ww.cell)
        return Box(x, y, rg.uniform(2.0, 5.0) * ww.cell, rg.uniform(0.2, 0.4) * ww.cell,
                   rg.uniform(0.0, math.pi))

    def shed(rg, ww):
        x, y = random_point(rg, ww, 2 * ww.cell)
        return Box(x, y, rg.uniform(1.0, 2.5) * ww.cell, rg.uniform(0.8, 1.8) * ww.cell,
                   rg.choice([0.0, 0.0, rg.uniform(-0.4, 0.4)]))

    def small(rg, ww):
        if rg.random() < 0.5:
            x, y = random_point(rg, ww)
            return Circle(x, y, rg.uniform(0.35, 0.9) * ww.cell)
        return rock_or_boulder(rg, ww, big=(0.6, 1.6), boulder_share=0.0)
    ko = w.keep_out(1)
    for fn, count, note in ((wall, rng.randint(3, 5), "Long walls at random angles."),
                            (shed, rng.randint(2, 4), "Sheds."),):
        before = len(w.obstacles)
        tries = 0
        while len(w.obstacles) - before < count and tries < 200:
            tries += 1
            w.try_add(fn(rng, w), ko)
        if len(w.obstacles) > before:
            w.obstacles[before] = (note, w.obstacles[before][1])
    before = len(w.obstacles)
    scatter(w, rng, rng.uniform(0.18, 0.23), 3000, small, ko)
    if len(w.obstacles) > before:
        w.obstacles[before] = ("Trees and rocks.", w.obstacles[before][1])
    ok = lambda L: 0.15 <= w.ratio() <= 0.25
    return ["a long narrow field of mixed shapes: slanted walls, sheds, trees and rocks"], ok


def build_rings(w, rng):
    # Square rings around the centre cell, each with one opening; consecutive openings
    # are on different sides, so the path goes part of the way round every ring.
    cc, cr = w.cols // 2, w.rows // 2
    w.goal_cell = (cc, cr)
    walls = set()
    side = rng.randrange(4)
    k = 2
    n = 0
    while cc - k >= 3 and cr - k >= 3:
        ring = set()
        for c in range(cc - k, cc + k + 1):
            ring.add((c, cr - k))
            ring.add((c, cr + k))
        for r in range(cr - k, cr + k + 1):
            ring.add((cc - k, r))
            ring.add((cc + k, r))
        width = rng.choice([2, 3])
        off = rng.randint(-k + 1, k - width)
        for j in range(off, off + width):
            cell = [(cc + j, cr - k), (cc + k, cr + j), (cc + j, cr + k), (cc - k, cr + j)][side]
            ring.discard(cell)
        walls |= ring
        side = (side + rng.choice([1, 2, 3])) % 4
        k += rng.choice([3, 4])
        n += 1
    w.add_cells(walls, "Rings (1 cell thick), each with one opening.")
    ok = lambda L: True
    return ["%d nested square rings around the goal in the centre, openings on different sides" % n], ok


def build_spiral(w, rng):
    m = (w.cols + 1) // 3
    order = []
    x0, y0, x1, y1 = 0, 0, m - 1, m - 1
    while x0 <= x1 and y0 <= y1:  # spiral order, clockwise from the lower-left corner
        for y in range(y0, y1 + 1):
            order.append((x0, y))
        for x in range(x0 + 1, x1 + 1):
            order.append((x, y1))
        if x0 < x1:
            for y in range(y1 - 1, y0 - 1, -1):
                order.append((x1, y))
        if y0 < y1:
            for x in range(x1 - 1, x0, -1):
                order.append((x, y0))
        x0, y0, x1, y1 = x0 + 1, y0 + 1, x1 - 1, y1 - 1
    # Mirror at random (clockwise or counter-clockwise), keeping the lower-left start.
    if rng.random() < 0.5:
        order = [(y, x) for x, y in order]
    passages = {frozenset(p) for p in zip(order, order[1:])}
    w.add_cells(lattice_walls(w.cols, w.rows, m, m, passages), "Spiral wall.")
    end = order[-1]
    w.goal_cell = (3 * end[0], 3 * end[1])
    w.start_cell = (0, 0)
    ok = lambda L: True
    return ["a square spiral: a 2-cell corridor winds inward from the lower-left corner to the goal"], ok


# --------------------------------------------------------------------------------------
# The set
# --------------------------------------------------------------------------------------

# (family number, name, seed, cols, rows, cell m, builder, extra builder arguments)
FAMILIES = [
    (1, "rocks", 101, [(30, 30, 1.0), (40, 20, 0.5)], build_rocks, [(), ()]),
    (2, "orchard", 202, [(24, 36, 1.0), (20, 20, 1.5)], build_orchard, [(), ()]),
    (3, "maze", 303, [(26, 26, 1.0), (35, 35, 0.5)], build_maze, [(), ()]),
    (4, "rooms", 404, [(32, 32, 1.0), (36, 24, 1.5)], build_rooms, [(3, 3), (3, 2)]),
    (5, "u-traps", 505, [(40, 40, 0.5), (24, 24, 1.5)], build_u_traps, [(4,), (2,)]),
    (6, "serpentine", 606, [(20, 20, 1.0), (16, 24, 1.5)], build_serpentine, [(), ()]),
    (7, "corridor", 707, [(20, 20, 1.0), (29, 20, 0.5)], build_corridor, [(), ()]),
    (8, "open", 808, [(10, 10, 1.0), (50, 50, 0.5)], build_open, [(2,), (9,)]),
    (9, "dense", 909, [(25, 25, 1.0), (30, 30, 1.5)], build_dense, [(), ()]),
    (10, "slalom", 1010, [(40, 20, 1.0), (24, 36, 0.5)], build_slalom, [(), ()]),
    (11, "mixed", 1111, [(48, 16, 1.0), (16, 40, 1.5)], build_mixed, [(), ()]),
    (12, "rings", 1212, [(30, 30, 1.0), (17, 17, 1.5)], None, [(), ()]),
]


# A third variant "c" of the long families, added after the split and never reported on: a
# tuning set of paths over 110 moves, longer than any "a" or "b" tuning world
# (worlds/any-world/tune-long/, written with --long).
LONG_FAMILIES = [
    (6, "serpentine", 606, (24, 24, 1.0), build_serpentine, ()),
    (7, "corridor", 707, (26, 26, 1.0), build_corridor, ()),
    (10, "slalom", 1010, (60, 20, 1.0), build_slalom, ()),
    (12, "rings", 1212, (23, 23, 1.0), None, ()),
]


# Two fresh variants "d" and "e" of every family, added on 2026-12-21 after the last tuning
# round and before any run on them, so that the defaults are judged once more on worlds that
# nobody has seen a result of (the report set had by then been run after each of five tuning
# rounds). "d" takes the grid, cell and builder arguments of the family's report variant and
# "e" those of its tuning variant, each with its own seed (worlds/any-world/report-fresh/,
# written with --fresh).
FRESH_VARIANTS = "de"


def fresh_source(family_number, variant):
    """The variant ('a' or 'b') whose grid and builder arguments a fresh variant copies."""
    report_variant = next(v for v in "ab" if split_of(family_number, v) == "report")
    tune_variant = "ab".replace(report_variant, "")
    return report_variant if variant == "d" else tune_variant


def split_of(family_number, variant):
    """The fixed split: odd families send 'a' to tune, even families send 'b' to tune; every
    'c' is a long tuning world, every 'd' and 'e' a fresh report world."""
    if variant == "c":
        return "tune-long"
    if variant in FRESH_VARIANTS:
        return "report-fresh"
    a_to_tune = family_number % 2 == 1
    return "tune" if (variant == "a") == a_to_tune else "report"


def generate_world(number, family, seed, dims, builder, args, variant):
    cols, rows, cell = dims
    name = "%s-%s" % (family, variant)
    world_seed = seed * 10 + "abcde".index(variant) + 1
    if builder is None:  # rings: nested rings (a, and the fresh d and e) or a spiral (b, c)
        # A spiral's only freedom is its mirror image, so a fresh one would be a tuning
        # world's twin: the fresh variants are nested rings on either grid.
        builder = build_rings if variant in "a" + FRESH_VARIANTS else build_spiral
    for attempt in range(MAX_ATTEMPTS):
        rng = random.Random(world_seed * 1000 + attempt)
        w = World(name, cols, rows, cell, (1, 1), (cols - 2, rows - 2), small_rover=cell <= 0.5)
        lines, ok = builder(w, rng, *args)
        L = w.path_length()
        if L is None or not (cols <= L <= MAX_PATH) or not ok(L) or not w.rover_clear():
            continue
        if w.start_cell == w.goal_cell:
            continue
        w.comment = ["%s (%s set): %s." % (name, split_of(number, variant), lines[0]),
                     "%s x %s m on %d x %d cells of %s m, %d blocked (%.1f%%), A* %d moves;"
                     " from scripts/any-world-set.py, seed %d, attempt %d." % (
                         fmt(w.width), fmt(w.height), cols, rows, fmt(cell), len(w.blocked),
                         100.0 * w.ratio(), L, world_seed, attempt)]
        return w, L
    raise SystemExit("%s: no valid world in %d attempts" % (name, MAX_ATTEMPTS))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=None, help="output folder (default: worlds/any-world)")
    ap.add_argument("--check", metavar="BIN", help="validate every file with `BIN grid --world F --json`")
    ap.add_argument("--readme", action="store_true", help="with --check: write README.md with the table")
    ap.add_argument("--long", action="store_true",
                    help="also write the long tuning worlds (variant c) to tune-long/")
    ap.add_argument("--fresh", action="store_true",
                    help="also write the fresh report worlds (variants d and e) to report-fresh/")
    a = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out = a.out or os.path.join(root, "worlds", "any-world")
    if a.readme and not a.check:
        ap.error("--readme needs --check BIN (the table's numbers come from the simulator)")

    rows_out = []
    failed = False
    worlds = [(number, family, seed, builder, variant, dims, args)
              for number, family, seed, dims_list, builder, args_list in FAMILIES
              for variant, dims, args in zip("ab", dims_list, args_list)]
    if a.long:
        worlds += [(number, family, seed, builder, "c", dims, args)
                   for number, family, seed, dims, builder, args in LONG_FAMILIES]
    if a.fresh:
        for number, family, seed, dims_list, builder, args_list in FAMILIES:
            for variant in FRESH_VARIANTS:
                source = "ab".index(fresh_source(number, variant))
                worlds.append((number, family, seed, builder, variant, dims_list[source],
                               args_list[source]))
    for number, family, seed, builder, variant, dims, args in worlds:
        w, L = generate_world(number, family, seed, dims, builder, args, variant)
        split = split_of(number, variant)
        folder = os.path.join(out, split)
        os.makedirs(folder, exist_ok=True)
        path = os.path.join(folder, w.name + ".ron")
        with open(path, "w", newline="\n") as f:
            f.write(w.ron())
        line = "%-14s %-6s %3d x %-3d %s m  blocked %4d (%4.1f%%)  A* %3d" % (
            w.name, split, w.cols, w.rows, fmt(w.cell), len(w.blocked), 100 * w.ratio(), L)
        if a.check:
            p = subprocess.run([a.check, "grid", "--world", path, "--json"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
            if p.returncode != 0:
                print("%s: REJECTED (exit %d): %s" % (path, p.returncode, p.stderr.strip()))
                failed = True
                continue
            j = json.loads(p.stdout)
            if (j["cols"], j["rows"], j["blocked"], j["shortest_path"]) != (w.cols, w.rows, len(w.blocked), L):
                print("%s: MISMATCH simulator %s vs model blocked %d, A* %d" % (path, p.stdout.strip(), len(w.blocked), L))
                failed = True
            rows_out.append((w.name, split, j["cols"], j["rows"], w.cell, j["blocked"],
                             j["obstacle_ratio"], j["shortest_path"]))
            line += "  ok"
        print(line)
    if a.check and not failed:
        table = ["| world | set | grid (cols x rows) | cell (m) | blocked cells | A* length (moves) |",
                 "|---|---|---|---|---|---|"]
        for name, split, c, r, cell, b, ratio, L in rows_out:
            table.append("| `%s` | %s | %d x %d | %s | %d (%.1f%%) | %d |" % (
                name, split, c, r, "%.1f" % cell, b, 100.0 * b / (c * r), L))
        print("\n".join(table))
        if a.readme:
            write_readme(out, table)
    return 1 if failed else 0


def write_readme(out, table):
    text = """# any-world: 24 generated worlds, 4 long ones for tuning and 24 fresh ones for reporting

Twelve families of worlds (rocks, orchard, maze, rooms, U-traps, serpentine, corridor,
open field, dense clutter, slalom, a non-square mixed field, rings/spiral), two variants
each on different grids (10 x 10 to 50 x 50 cells, cells of 0.5, 1.0 and 1.5 m, some
non-square), built by `scripts/any-world-set.py` (deterministic: rerunning it gives the
same bytes). They are for tuning a planner's default training settings on one half and
reporting on the other.

**Split rule** (fixed in the script, never chosen from results): with the families numbered
1-12 in the order above, variant `a` of an odd-numbered family is in `tune/` and its
variant `b` in `report/`; for an even-numbered family it is the other way round. Each set
therefore holds one variant of every family.

**Long tuning worlds** (`--long`): a third variant `c` of serpentine, corridor, slalom and
the spiral, in `tune-long/`, with A* paths of 114 to 177 moves, longer than any tuning world
of the split. Added after the report set had been run, to tune for long paths without
looking at the report set's; they are never reported on.

**Fresh report worlds** (`--fresh`): two more variants of every family, `d` on the grid of the
family's report variant and `e` on that of its tuning variant, each from its own seed (the
rings family's are nested rings on both grids: a spiral's only freedom is its mirror image),
in `report-fresh/`. Added on 2026-12-21, after the last tuning round and before any run on
them: the report set had by then been run after each of five rounds, so these 24 are a second
held-out sample that no choice of the defaults has seen.

Worlds on 0.5 m cells use a smaller rover (`radius: 0.2, margin: 0.05`), so obstacles are
not grown (g = 0) and 2-cell corridors stay open; the others use the default rover.

Figures from `rover-sim grid --world FILE --json` (blocked cells include every blocked
cell; A* length is 4-connected moves from the start cell to the goal cell):

"""
    text += "\n".join(table) + "\n\n"
    text += "Regenerate and check: `python3 scripts/any-world-set.py --long --fresh --check BIN --readme`.\n"
    with open(os.path.join(out, "README.md"), "w", newline="\n") as f:
        f.write(text)


if __name__ == "__main__":
    sys.exit(main())
