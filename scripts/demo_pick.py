#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Where `make demo` clicks instead of a person (scripts/demo). Reads DIR/lineage.json of a
`chimera evolve` run.

  demo_pick.py select DIR   ids to select in the newest generation, comma-separated
  demo_pick.py final DIR    files (relative to DIR) of the newest generation, best first

The rule (docs/DEMO.md): a person exploring for surprising creatures clicks the most composite
ones. So in each generation the demo selects the centaur-like suggestion (tool "combine") and the
one with the most duplicated parts (tool "increase"), each the fittest of its tool (ties: lowest
id), falling back to the fittest suggestions when a tool is absent. The final creature is tried
in the same order - combine first, then increase, insert, replace, each by fitness - and the
first one that fabricates and stands in every pose is kept.
"""
import json
import sys

ORDER = {"combine": 0, "increase": 1, "insert": 2, "replace": 3}


def newest(run_dir):
    with open(f"{run_dir}/lineage.json") as f:
        lineage = json.load(f)
    shapes = [s for s in lineage["shapes"] if s["tool"] != "input"]
    last = max(s["generation"] for s in shapes)
    return [s for s in shapes if s["generation"] == last]


def ranked(shapes):
    return sorted(shapes, key=lambda s: (ORDER.get(s["tool"], 9), -s["fitness"], s["id"]))


def main():
    if len(sys.argv) != 3 or sys.argv[1] not in ("select", "final"):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    gen = newest(sys.argv[2])
    if sys.argv[1] == "final":
        for s in ranked(gen):
            print(s["file"])
        return 0
    picks = []
    for tool in ("combine", "increase"):
        of_tool = [s for s in ranked(gen) if s["tool"] == tool]
        if of_tool:
            picks.append(of_tool[0]["id"])
    for s in sorted(gen, key=lambda s: (-s["fitness"], s["id"])):
        if len(picks) >= 2:
            break
        if s["id"] not in picks:
            picks.append(s["id"])
    print(",".join(str(i) for i in picks))
    return 0


if __name__ == "__main__":
    sys.exit(main())
