#!/usr/bin/env python3
"""Import cycles in src/: prints every cycle among the top-level modules (src/X.rs or
src/X/) and among the entries (files and folders) of every module folder at any depth, with
the lines that close them.

An import is any path `crate::a::b` (in a `use` or inline) or `super::x` in a file, outside
comments and `#[cfg(test)]` modules. Exit status 1 if a cycle was found.

    python3 scripts/check-imports.py [SRC]
"""

from __future__ import annotations

import os
import re
import sys
from collections import defaultdict

SRC = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "src")
PATH = re.compile(r"\b(crate|super)((?:::[A-Za-z_][A-Za-z0-9_]*)+|::\{)")
USE_GROUP = re.compile(r"\buse\s+(crate|super)::\{([^;]*)\};", re.S)


def module_of(rel: str) -> list[str]:
    """src-relative file -> module path: env.rs -> [env], eval/mod.rs -> [eval]."""
    parts = rel[:-3].split(os.sep)
    if parts[-1] in ("mod", "lib", "main"):
        parts = parts[:-1]
    return parts


def code_lines(text: str):
    """(line number, line) outside comments and test modules."""
    depth_test, depth = None, 0
    pending_test = False
    for no, line in enumerate(text.splitlines(), 1):
        stripped = line.split("//", 1)[0]
        if "#[cfg(test)]" in stripped:
            pending_test = True
            continue
        opened, closed = stripped.count("{"), stripped.count("}")
        if pending_test and re.search(r"\bmod\b", stripped):
            depth_test, pending_test = depth, False
        elif pending_test and stripped.strip():
            pending_test = False
        depth += opened - closed
        if depth_test is not None:
            if depth <= depth_test:
                depth_test = None
            continue
        yield no, stripped


def targets(module: list[str], is_dir_root: bool, line: str):
    """The module paths a line refers to."""
    found = []
    for m in USE_GROUP.finditer(line):
        base = m.group(1)
        for item in m.group(2).split(","):
            item = item.strip().split("::")[0].strip("{} ")
            if item and item != "self":
                found.append((base, [item]))
    for m in PATH.finditer(line):
        rest = [p for p in m.group(2).split("::") if p and p != "{"]
        found.append((m.group(1), rest))
    for base, rest in found:
        if base == "crate":
            yield rest
        else:
            parent = module if is_dir_root else module[:-1]
            ups = 1
            while rest and rest[0] == "super":
                rest, ups = rest[1:], ups + 1
            yield (parent[: len(parent) - (ups - 1)] if ups > 1 else parent) + rest


def main() -> int:
    files = {}
    for root, _, names in os.walk(SRC):
        for name in names:
            if name.endswith(".rs"):
                path = os.path.join(root, name)
                files[os.path.relpath(path, SRC)] = open(path, encoding="utf-8").read()
    modules = {tuple(module_of(rel)) for rel in files}
    edges = defaultdict(list)  # (level, a, b) -> [where]
    for rel, text in files.items():
        module = module_of(rel)
        is_dir_root = os.path.basename(rel) in ("mod.rs", "lib.rs", "main.rs")
        if not module:
            continue
        for no, line in code_lines(text):
            for target in targets(module, is_dir_root, line):
                # The longest existing module the path names.
                while target and tuple(target) not in modules:
                    target = target[:-1]
                if not target:
                    continue
                # The folder both lie in: an edge between their entries there.
                common = 0
                while common < min(len(module), len(target)) and module[common] == target[common]:
                    common += 1
                if common < len(module) and common < len(target):
                    level = "/".join(module[:common]) or "src"
                    edges[(level, module[common], target[common])].append(f"{rel}:{no}")
    graphs = defaultdict(lambda: defaultdict(set))
    for level, a, b in edges:
        graphs[level][a].add(b)
    found = 0
    for level, graph in sorted(graphs.items()):
        for scc in strongly_connected(graph):
            if len(scc) < 2:
                continue
            found += 1
            where = "src/" if level == "src" else f"src/{level}/"
            print(f"cycle in {where}: {' <-> '.join(sorted(scc))}")
            for a in sorted(scc):
                for b in sorted(graph[a] & scc):
                    sites = edges[(level, a, b)]
                    more = f" (+{len(sites) - 3} more)" if len(sites) > 3 else ""
                    print(f"  {a} -> {b}: {', '.join(sites[:3])}{more}")
    if not found:
        print("no import cycles")
    return 1 if found else 0


def strongly_connected(graph):
    """Tarjan's strongly connected components."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]
    nodes = set(graph) | {b for bs in graph.values() for b in bs}

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            scc = set()
            while True:
                w = stack.pop()
                on.discard(w)
                scc.add(w)
                if w == v:
                    break
            out.append(scc)

    sys.setrecursionlimit(10000)
    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return out


if __name__ == "__main__":
    sys.exit(main())
