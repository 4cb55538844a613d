#!/usr/bin/env python3
"""Runs the whole Delaunay bench several times and summarizes the minima per case.

Why: on a shared machine one run's minima move by 5 % within an hour and by 2x between hours
(benches/delaunay.md, "Method"), so a single run says little about the goals (5 000
points built in under 20 ms, the 5 000-grain network refreshed in under 2 ms on one core).
This prints, per case, the smallest and the largest of the runs' minima and, for the cases a
goal applies to, in how many runs the minimum was under it. Every run's full output is kept.

Usage:
    tools/delaunay_runs.py [--runs N] [--pause SECONDS] [--binary PATH] [--keep DIR]
    tools/delaunay_runs.py --from FILE...

Without --binary it builds the bench with `cargo bench --bench delaunay --no-run` and runs
the executable cargo names. Run it on an otherwise idle machine; it does nothing else at the
same time. With --from it summarizes saved outputs of `<bench binary> --bench` (for example
those --keep wrote) instead of running anything.
"""

import argparse
import os
import re
import subprocess
import sys
import time

GOAL_BUILD_MS = 20.0
GOAL_REFRESH_MS = 2.0

BUILD = re.compile(r"^delaunay build\s+n=\s*(\d+) (.+?)\s+\d+ cells\s+min ([\d.]+) ms")
REFRESH = re.compile(
    r"^pore refresh\s+n=\s*(\d+) (.+?)\s+\d+ cells .*?min ([\d.]+) ms .*\(([^,)]+) build"
)
REGION = re.compile(r"^pore refresh\s+n=\s*(\d+) (.+?)\s{2,}min ([\d.]+) ms")


def parse(text):
    """(case, n, minimum in ms, goal in ms or None) for each timed line of one run. A timed
    line that none of the patterns reads is an error, so a change of the bench's output
    format cannot drop a case from the summary unnoticed."""
    rows = []
    for line in text.splitlines():
        if not (line.startswith(("delaunay build", "pore refresh")) and " min " in line):
            continue
        before = len(rows)
        parse_line(line, rows)
        if len(rows) == before:
            sys.exit(f"unrecognized timing line in the bench's output:\n{line}")
    return rows


def parse_line(line, rows):
    """Appends the row of one timed line to `rows`, if a pattern reads it."""
    m = BUILD.match(line)
    if m:
        n, what, t = int(m[1]), " ".join(m[2].split()), float(m[3])
        rows.append((f"build   n={n:>6} {what}", n, t, GOAL_BUILD_MS if n == 5000 else None))
        return
    m = REFRESH.match(line)
    if m:
        n, what, t, isa = int(m[1]), " ".join(m[2].split()), float(m[3]), m[4]
        rows.append((f"refresh n={n:>6} {what} [{isa}]", n, t, GOAL_REFRESH_MS))
        return
    m = REGION.match(line)
    if m:
        n, what, t = int(m[1]), " ".join(m[2].split()), float(m[3])
        rows.append((f"refresh n={n:>6} {what}", n, t, GOAL_REFRESH_MS))


def bench_binary():
    """Builds the bench and returns the path of the executable cargo reports."""
    out = subprocess.run(
        ["cargo", "bench", "--bench", "delaunay", "--no-run"],
        capture_output=True,
        text=True,
    )
    if out.returncode != 0:
        sys.exit(f"cargo bench --no-run failed:\n{out.stderr}")
    m = re.search(r"Executable .*\((.+)\)", out.stderr + out.stdout)
    if not m:
        sys.exit("could not find the bench executable in cargo's output")
    return m[1]


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


def run_once(exe, r, a):
    """Runs the bench once (after the pause, from the second run on); (label, output)."""
    if r and a.pause:
        time.sleep(a.pause)
    stamp = time.strftime("%Y-%m-%d %H:%M:%S")
    out = subprocess.run([exe, "--bench"], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"run {r + 1} failed (rc {out.returncode}):\n{out.stdout}\n{out.stderr}")
    if a.keep:
        with open(os.path.join(a.keep, f"run{r + 1}.txt"), "w") as f:
            f.write(f"{stamp}\n{out.stdout}")
    return f"at {stamp}", out.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=4)
    ap.add_argument("--pause", type=float, default=0.0, help="seconds between runs")
    ap.add_argument("--binary", help="bench executable (default: build it with cargo)")
    ap.add_argument("--keep", help="directory for each run's full output")
    ap.add_argument("--from", dest="saved", nargs="+", metavar="FILE",
                    help="summarize these saved bench outputs instead of running the bench")
    a = ap.parse_args()
    if a.runs < 1:
        sys.exit("--runs must be at least 1")
    table = {}
    order = []
    if a.saved:
        runs = []
        for path in a.saved:
            try:
                with open(path) as f:
                    runs.append((path, f.read()))
            except OSError as e:
                sys.exit(f"{path}: {e}")
    else:
        exe = a.binary or bench_binary()
        if a.keep:
            os.makedirs(a.keep, exist_ok=True)
        print(f"# {cpu_model()}; bench {exe}; {a.runs} runs")
        runs = (run_once(exe, r, a) for r in range(a.runs))
    for r, (label, text) in enumerate(runs):
        rows = parse(text)
        if not rows:
            sys.exit(f"run {r + 1} ({label}): no timing lines recognized in the bench's output")
        print(f"# run {r + 1}, {label}: {len(rows)} cases")
        for case, _, t, goal in rows:
            if case not in table:
                table[case] = (goal, [])
                order.append(case)
            table[case][1].append(t)
    width = max(len(c) for c in order)
    print(f"{'case':<{width}}  {'min':>9}  {'max of minima':>13}  goal")
    for case in order:
        goal, ts = table[case]
        unit = lambda t: f"{t:.3f} ms" if t < 10 else f"{t:.2f} ms"
        g = ""
        if goal is not None:
            under = sum(t < goal for t in ts)
            g = f"< {goal:g} ms in {under}/{len(ts)} runs"
        print(f"{case:<{width}}  {unit(min(ts)):>9}  {unit(max(ts)):>13}  {g}")


if __name__ == "__main__":
    main()
