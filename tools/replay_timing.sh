#!/bin/sh
# Time `wetgran replay` of randomly drawn events at the default keyframe schedule.
#
#   tools/replay_timing.sh N STEPS EVENTS [DIR]
#
# Runs the wet dense packing of benches/events.rs (N grains) for STEPS steps with the default
# keyframes (step 0, every keyframe_seconds of wall time, the end), then replays EVENTS events
# drawn with a fixed seed and the last event, and prints the wall time of each replay. Needs a release build
# (CARGO_TARGET_DIR honoured).
set -eu
n=$1 steps=$2 count=$3 dir=${4:-/tmp/wetgran-replay-timing}
target=${CARGO_TARGET_DIR:-target}
cargo build --release --quiet
cargo bench --quiet --bench events -- scenario "$n" > "$dir.toml"
rm -rf "$dir"
"$target/release/wetgran" run "$dir.toml" --out "$dir" --until-step "$steps" --quiet
echo "keyframes:"; grep -E '"(step|file|bytes)"' "$dir/checkpoints/index.json" | paste - - -
total=$("$target/release/wetgran" events "$dir" | tail -n +2 | wc -l)
echo "$total events"
# The drawn events, then the last one (its keyframe is the farthest back: the end keyframe
# comes after its step).
for id in $(awk -v n="$total" -v k="$count" 'BEGIN { srand(7); for (i = 0; i < k; i++) print int(rand() * n); print n - 1 }'); do
    /usr/bin/time -f "event $id: %e s wall, %M kB max RSS" \
        "$target/release/wetgran" replay "$dir" --event "$id" --out "$dir/replay_$id" > /dev/null
done
