#!/usr/bin/env bash
# Every valid frame published at 10 Hz for 30 s yields one DetectedObjects:
# received = published - counted drops, and drops = 0 at this rate.
source "$(dirname "$0")/lib.sh"
seconds=${RATE_TEST_SECONDS:-30}
make_data 10
start_node
start_listen
"$MIXSUP" replay --data "$WORK/data" --domain "$DOMAIN" --rate 10 --loop \
  --count $((seconds * 10)) --wait-subscribers 20 --quiet > "$WORK/replay.out"
cat "$WORK/replay.out"
sleep 1.5  # the last frame through the network and the writer
stop_and_wait "$node_pid" 20
stop_and_wait "$listen_pid" 20
totals=$(grep '^node totals:' "$WORK/node.out") || fail "no totals line from the node"
echo "$totals"; grep '^listen: received' "$WORK/listen.out"
published=$(sed -E 's/^replay: published ([0-9]+) .*/\1/' "$WORK/replay.out")
received=$(sed -nE 's/^listen: received ([0-9]+) .*/\1/p' "$WORK/listen.out")
dropped=$(field "$totals" dropped)
refused=$(field "$totals" refused)
[ "$published" -eq $((seconds * 10)) ] || fail "replay published $published, not $((seconds * 10))"
[ "$refused" -eq 0 ] || fail "the node refused $refused valid clouds"
taken=$(field "$totals" taken)
[ "$taken" -eq "$published" ] || fail "the node took $taken of $published clouds (lost on loopback)"
[ "$received" -eq $((published - dropped - refused)) ] ||
  fail "received $received != published $published - dropped $dropped - refused $refused"
if [ "${SANITIZED:-0}" = 1 ]; then
  echo "sanitized build: $dropped dropped ($(grep 'drops by reason' "$WORK/node.out")), not required to be 0"
else
  [ "$dropped" -eq 0 ] || fail "$dropped frames dropped at 10 Hz ($(grep 'drops by reason' "$WORK/node.out"))"
fi
grep -E '^(end_to_end|network) ' "$WORK/node.out" || true
echo "PASS: $published published, $received received, $dropped dropped"
