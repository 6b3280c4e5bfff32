#!/usr/bin/env bash
# The same frames replayed in the point layouts of Autoware (PointXYZIRC, PointXYZIRCAEDT),
# Velodyne, Ouster and PCL (mixsup replay --layout) through mixsup-node, each with the options
# runtime/node/README.md documents for it, give the detections of the float reference layout
# (float8: the same 8-bit reflectance as float32). Without the Velodyne scale the intensities
# are clamped and counted.
source "$(dirname "$0")/lib.sh"
make_data 6

# Every frame must be detected, so the replay leaves the node time for each: 500 ms, ten times
# the dev build's network, since ctest runs other tests beside this one (at 5 Hz a loaded host
# dropped a frame); a sanitized build runs the network several times slower still.
rate=2
[ "${SANITIZED:-0}" = 1 ] && rate=1

# run TAG LAYOUT NODE-OPTIONS...: one node, listen and replay; results in $WORK/TAG.
run() {
  local tag=$1 layout=$2
  shift 2
  start_node --quiet "$@"
  start_listen --out "$WORK/$tag" --manifest "$WORK/$tag.manifest" --data "$WORK/data"
  "$MIXSUP" replay --data "$WORK/data" --domain "$DOMAIN" --rate "$rate" --layout "$layout" \
    --manifest "$WORK/$tag.manifest" --wait-subscribers 20 --quiet > "$WORK/$tag.replay"
  sleep 1.5
  stop_and_wait "$listen_pid" 20
  stop_and_wait "$node_pid" 20
  cp "$WORK/node.out" "$WORK/$tag.node"
  local totals
  totals=$(grep '^node totals:' "$WORK/$tag.node") || fail "$tag: no totals line"
  [ "$(field "$totals" published)" -eq 6 ] || fail "$tag: $totals (not 6 published)"
  [ "$(ls "$WORK/$tag" | wc -l)" -eq 6 ] || fail "$tag: $(ls "$WORK/$tag" | wc -l) result files"
}

# same_within A B TOL: the result files of A and B have the same lines, numbers within TOL.
same_within() {
  local f
  for f in "$WORK/$1"/*.txt; do
    local g="$WORK/$2/$(basename "$f")"
    [ -f "$g" ] || fail "$2 lacks $(basename "$f")"
    [ "$(wc -l < "$f")" -eq "$(wc -l < "$g")" ] || fail "$2/$(basename "$f"): another count"
    paste -d '\n' "$f" "$g" | awk -v tol="$3" -v name="$2/$(basename "$f")" '
      NR % 2 == 1 { n = split($0, a, " "); next }
      { split($0, b, " ");
        if (a[1] != b[1]) { print name ": class " a[1] " vs " b[1]; exit 1 }
        for (i = 2; i <= n; ++i) {
          d = a[i] - b[i]; if (d < 0) d = -d;
          if (d > tol) { print name ": field " i " " a[i] " vs " b[i]; exit 1 }
        } }' || fail "$2 differs from $1"
  done
}

run float8 float8
objects=$(cat "$WORK"/float8/*.txt | wc -l)
[ "$objects" -gt 10 ] || fail "the reference found only $objects objects"
run autoware autoware
run aedt autoware-aedt --intensity-missing refuse
run velodyne velodyne --intensity-scale 0.00392156862745098
run ouster ouster --intensity-field reflectivity
run pcl pcl
for t in autoware aedt velodyne pcl; do
  diff -r "$WORK/float8" "$WORK/$t" > /dev/null || fail "$t: detections differ from float8"
  grep -q 'node: intensity: 0 points clamped' "$WORK/$t.node" || fail "$t: intensities clamped"
done
# Ouster's k * 257 / 65535 differs from k / 255 in the last float bits: every field of every
# object within 1e-4 (measured: scores 2.4e-7, 3D box 2e-6, image box 4e-5 pixels).
same_within float8 ouster 0.0001
# The documented options matter: Velodyne's 0..255 float without the scale clamps to 1.
run velodyne_raw velodyne
grep -Eq 'node: intensity: [1-9][0-9]* points clamped' "$WORK/velodyne_raw.node" ||
  fail "velodyne without --intensity-scale: no clamped intensities counted"
echo "PASS: $objects objects in 6 frames, the same in every layout"
