#!/usr/bin/env bash
# The replay publisher stops and restarts; the node resumes without restarting.
source "$(dirname "$0")/lib.sh"
make_data 5
start_node
start_listen
for run in 1 2; do
  "$MIXSUP" replay --data "$WORK/data" --domain "$DOMAIN" --rate 10 --count 15 --loop \
    --wait-subscribers 20 --quiet > "$WORK/replay$run.out"
  cat "$WORK/replay$run.out"
  sleep 2  # the publisher is gone: the node idles
done
kill -0 "$node_pid" || fail "the node died"
stop_and_wait "$node_pid" 20
stop_and_wait "$listen_pid" 20
totals=$(grep '^node totals:' "$WORK/node.out")
echo "$totals"
received=$(sed -nE 's/^listen: received ([0-9]+) .*/\1/p' "$WORK/listen.out")
dropped=$(field "$totals" dropped)
[ "$(field "$totals" taken)" -eq 30 ] || fail "the node took $(field "$totals" taken) of 30 clouds"
[ "$received" -eq $((30 - dropped)) ] || fail "received $received, expected 30 - $dropped"
echo "PASS: two publisher sessions, $received of 30 served by one node"
