#!/usr/bin/env python3
"""Keyframe interval vs disk vs replay time, measured on one run.

    tools/keyframe_tradeoff.py RUN_DIR [INTERVAL ...]   (default intervals: 100 500 1000 0)

RUN_DIR must have been run with a small `output.checkpoint_every` (e.g. 100) and
`keyframe_seconds = 0`. For each interval (a multiple of it; 0 = step 0, phase ends and the
end only) a copy of the run keeps only those keyframes in its index, and `wetgran replay` of
three events drawn with a fixed seed plus the last event is timed. Needs the release binary
(CARGO_TARGET_DIR honoured).
"""
import json, os, random, shutil, subprocess, sys, tempfile, time

wetgran = os.path.join(os.environ.get("CARGO_TARGET_DIR", "target"), "release", "wetgran")
src = sys.argv[1]
intervals = [int(x) for x in sys.argv[2:]] or [100, 500, 1000, 0]
index = json.load(open(os.path.join(src, "checkpoints", "index.json")))
rows = subprocess.run([wetgran, "events", src], capture_output=True, text=True, check=True)
events = [line.split(",") for line in rows.stdout.strip().split("\n")[1:]]
random.seed(7)
pick = sorted(random.sample([int(e[0]) for e in events], 3)) + [int(events[-1][0])]
print("events", pick, "at steps", [events[i][1] for i in pick])
for k in intervals:
    d = tempfile.mkdtemp(prefix=f"wetgran-kf{k}-")
    os.makedirs(os.path.join(d, "checkpoints"))
    keep = [e for e in index["keyframes"] if e["reason"] != "every" or (k and e["step"] % k == 0)]
    for e in keep:
        shutil.copy(os.path.join(src, "checkpoints", e["file"]), os.path.join(d, "checkpoints"))
    json.dump({"format": 1, "keyframes": keep}, open(os.path.join(d, "checkpoints", "index.json"), "w"))
    shutil.copy(os.path.join(src, "events.wge"), d)
    times = []
    for i in pick:
        t = time.time()
        subprocess.run([wetgran, "replay", d, "--event", str(i)], capture_output=True, check=True)
        times.append(time.time() - t)
    kb = sum(e["bytes"] for e in keep) / 1e3
    print(f"interval {k or 'phase ends'}: {len(keep)} keyframes, {kb:.0f} kB; replay s:",
          ", ".join(f"{x:.1f}" for x in times))
    shutil.rmtree(d)
