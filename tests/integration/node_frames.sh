#!/usr/bin/env bash
# Frames: the same scene sent in the sensor frame (velodyne, the default mount at 1.73 m) and
# in the vehicle frame (base_link, every point 1.73 m higher) gives the same objects, published
# in base_link with the ground at z = 0; a cloud in a frame with no mount is refused, counted
# and logged once by name.
source "$(dirname "$0")/lib.sh"
make_data 3
rate=5
[ "${SANITIZED:-0}" = 1 ] && rate=1  # sanitized builds serve slower than 5 Hz
start_node
serve() {  # serve NAME REPLAY-ARGS...: 3 clouds to a fresh listener that writes KITTI results
  local name=$1
  shift
  start_listen --out "$WORK/$name" --manifest "$WORK/$name.manifest"
  "$MIXSUP" replay --data "$WORK/data" --domain "$DOMAIN" --rate "$rate" --count 3 \
    --manifest "$WORK/$name.manifest" --wait-subscribers 20 --quiet "$@" > "$WORK/replay_$name.out"
  sleep 1.5
  stop_and_wait "$listen_pid" 20
}
serve sensor --frame-id velodyne
serve vehicle --frame-id base_link --translate-z 1.73
# At 10 Hz whatever the build: refused clouds skip the network, and all three arrive within the
# log line's one-second rate limit, so exactly one line names the frame.
"$MIXSUP" replay --data "$WORK/data" --domain "$DOMAIN" --rate 10 --count 3 \
  --frame-id lidar_nowhere --wait-subscribers 20 --quiet > "$WORK/replay_unknown.out"
sleep 1
stop_and_wait "$node_pid" 20
totals=$(grep '^node totals:' "$WORK/node.out")
echo "$totals"
[ "$(field "$totals" taken)" -eq 9 ] || fail "the node took $(field "$totals" taken) of 9 clouds"
[ "$(field "$totals" refused)" -eq 3 ] || fail "refused $(field "$totals" refused), not the 3 in lidar_nowhere"
grep -q 'drops by reason:.*unknown_frame=3' "$WORK/node.out" || fail "unknown_frame not counted"
[ "$(grep -c 'frame_id "lidar_nowhere" has no sensor mount' "$WORK/node.err")" -eq 1 ] ||
  fail "expected one log line naming lidar_nowhere: $(cat "$WORK/node.err")"
ls "$WORK/sensor" "$WORK/vehicle" > /dev/null || fail "no results written"
# The same objects (class, box, score) in both, to the float rounding of the z shift.
python3 - "$WORK/sensor" "$WORK/vehicle" <<'PY'
import os, sys
a, b = sys.argv[1], sys.argv[2]
files = sorted(os.listdir(a))
assert files == sorted(os.listdir(b)) and files, (files, os.listdir(b))
objects = 0
for f in files:
    ra = [l.split() for l in open(os.path.join(a, f)) if l.strip()]
    rb = [l.split() for l in open(os.path.join(b, f)) if l.strip()]
    assert len(ra) == len(rb), (f, len(ra), len(rb))
    for x, y in zip(ra, rb):
        assert x[0] == y[0], (f, x[0], y[0])
        for u, v in zip(x[1:], y[1:]):
            assert abs(float(u) - float(v)) <= 2e-3, (f, x, y)
    objects += len(ra)
assert objects > 0, "no objects"
print(f"same {objects} objects in {len(files)} frames, sensor frame and vehicle frame")
PY
echo "PASS"
