#!/usr/bin/env python3
"""Writes a world at the edge of every documented limit on movers and obstacles, to time how
long validation takes: 10,000 round obstacles on a 10 m lattice of a 1,000 m arena, and 256
movers, each patrolling 1,024 points along a lane between the lattice's rows (5.1 MB).

Usage: python3 scripts/many-movers-world.py OUT.ron
       time rover-sim grid --world OUT.ron > /dev/null
"""
import sys

obstacles = [f"Circle(center: ({10 * i + 5}.0, {10 * j + 5}.0), radius: 0.5)"
             for i in range(100) for j in range(100)]
movers = []
for m in range(256):
    y = 10 * (m % 99 + 1)
    points = ", ".join(f"({1 + k * 997 / 1023:.3f}, {y}.0)" for k in range(1024))
    movers.append("Mover(shape: Circle(radius: 0.3), behaviour: Patrol("
                  f"points: [{points}], speed: 0.8, cycle: PingPong))")
with open(sys.argv[1], "w") as f:
    f.write(f"""World(
    name: "many-movers",
    size: (1000.0, 1000.0),
    grid: (cols: 500, rows: 500),
    start: (2.0, 2.0),
    goal: (998.0, 2.0),
    obstacles: [{", ".join(obstacles)}],
    movers: [{", ".join(movers)}],
)
""")
