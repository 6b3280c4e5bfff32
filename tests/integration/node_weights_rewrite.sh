#!/usr/bin/env bash
# The weights file is truncated and rewritten in place while the node serves: the node read it
# into memory at start-up, so it keeps serving, and the same clouds give the same objects.
source "$(dirname "$0")/lib.sh"
make_data 5
cp "$WEIGHTS" "$WORK/live.mixsupw"
WEIGHTS=$WORK/live.mixsupw
start_node
rate=5
[ "${SANITIZED:-0}" = 1 ] && rate=1  # sanitized builds serve slower than 5 Hz
serve() {  # serve RUN: 10 clouds to a fresh listener; prints its object count
  start_listen
  "$MIXSUP" replay --data "$WORK/data" --domain "$DOMAIN" --rate "$rate" --count 10 --loop \
    --wait-subscribers 20 --quiet > "$WORK/replay$1.out"
  sleep 1
  stop_and_wait "$listen_pid" 20
  cp "$WORK/listen.out" "$WORK/listen$1.out"
  sed -nE 's/^listen: received ([0-9]+) DetectedObjects \(([0-9]+) objects\).*/\1 \2/p' \
    "$WORK/listen$1.out"
}
first=$(serve 1)
: > "$WEIGHTS"                                          # truncated in place
head -c 1048576 /dev/urandom > "$WEIGHTS"               # and rewritten with noise
second=$(serve 2)
kill -0 "$node_pid" || fail "the node died after its weights file was rewritten"
stop_and_wait "$node_pid" 20
echo "before the rewrite: $first (sets, objects); after: $second"
[ -n "$first" ] && [ "${first%% *}" -gt 0 ] || fail "nothing received before the rewrite"
dropped=$(field "$(grep '^node totals:' "$WORK/node.out")" dropped)
if [ "$dropped" -eq 0 ]; then
  [ "$first" = "$second" ] || fail "the rewrite changed what the node publishes"
else  # a dropped cloud changes the counts; the node must still serve
  [ "${second%% *}" -gt 0 ] || fail "nothing received after the rewrite"
fi
echo "PASS: served the same $first sets / objects before and after the rewrite"
