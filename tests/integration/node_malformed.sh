#!/usr/bin/env bash
# Malformed PointCloud2 messages are counted by reason and the node keeps serving valid ones.
source "$(dirname "$0")/lib.sh"
make_data 6
start_node
start_listen
# Every 3rd cloud spoilt, six ways in turn: 36 clouds = 24 valid + 12 malformed (each way twice).
"$MIXSUP" replay --data "$WORK/data" --domain "$DOMAIN" --rate 10 --loop --count 36 \
  --malformed-every 3 --wait-subscribers 20 --quiet > "$WORK/replay.out"
cat "$WORK/replay.out"
sleep 1.5
stop_and_wait "$node_pid" 20
stop_and_wait "$listen_pid" 20
totals=$(grep '^node totals:' "$WORK/node.out") || fail "no totals line from the node"
echo "$totals"; grep 'drops by reason' "$WORK/node.out"
received=$(sed -nE 's/^listen: received ([0-9]+) .*/\1/p' "$WORK/listen.out")
[ "$(field "$totals" taken)" -eq 36 ] || fail "the node took $(field "$totals" taken) of 36 clouds"
[ "$(field "$totals" refused)" -eq 12 ] || fail "refused $(field "$totals" refused), not 12"
dropped=$(field "$totals" dropped)
[ "$received" -eq $((24 - dropped)) ] || fail "received $received, expected 24 - $dropped"
[ "$received" -gt 0 ] || fail "no detections after malformed clouds"
for reason in zero_point_step row_step_short bad_xyz_type fields_overlap data_short missing_xyz; do
  grep 'drops by reason' "$WORK/node.out" | grep -q "$reason=2" || fail "reason $reason not counted twice"
done
grep -q 'refused a cloud' "$WORK/node.err" || fail "no log line for a refused cloud"
[ "$(grep -c 'refused a cloud' "$WORK/node.err")" -le 6 ] || fail "the refusal log is not rate-limited"
echo "PASS: 12 malformed refused by reason, $received valid served"
