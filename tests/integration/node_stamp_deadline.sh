#!/usr/bin/env bash
# --deadline-ms applies to the cloud's own header.stamp: clouds stamped 5 s before they are
# sent are dropped on arrival (counted stale_stamp), fresh ones are served; the stamp reaches
# the published objects and the report times stamp -> publish.
source "$(dirname "$0")/lib.sh"
make_data 3
rate=5
[ "${SANITIZED:-0}" = 1 ] && rate=1  # sanitized builds serve slower than 5 Hz
start_node --deadline-ms 2000
start_listen
for age in 5000 0; do
  "$MIXSUP" replay --data "$WORK/data" --domain "$DOMAIN" --rate "$rate" --count 6 --loop \
    --stamp-age-ms "$age" --wait-subscribers 20 --quiet > "$WORK/replay$age.out"
done
sleep 1
stop_and_wait "$listen_pid" 20
stop_and_wait "$node_pid" 20
totals=$(grep '^node totals:' "$WORK/node.out") || fail "no totals line from the node"
echo "$totals"
grep 'drops by reason' "$WORK/node.out"
grep 'header.stamp -> publish' "$WORK/node.out"
[ "$(field "$totals" taken)" -eq 12 ] || fail "the node took $(field "$totals" taken) of 12 clouds"
grep -q 'drops by reason:.*stale_stamp=6' "$WORK/node.out" || fail "the 6 late clouds were not counted stale_stamp"
published=$(field "$totals" published)
[ "$published" -ge 5 ] && [ "$published" -le 6 ] || fail "published $published of the 6 fresh clouds"
grep -Eq 'header.stamp -> publish p50 [0-9.]+ ms, p99 [0-9.]+ ms \([56] sets' "$WORK/node.out" ||
  fail "no stamp -> publish latency for the served clouds"
echo "PASS: 6 late clouds dropped by their stamp, $published fresh ones served"
