#!/usr/bin/env bash
# The status topic (mixsup_msgs/NodeStatus on rt/mixsup/status) carries the node's own counts:
# its last sample agrees with the end-of-run totals, refusals are counted by reason, and
# frames in = out + dropped + refused.
source "$(dirname "$0")/lib.sh"
make_data 6
STATUS_PERIOD=0.5 start_node
start_listen --status
# /diagnostics (diagnostic_msgs/DiagnosticArray) read back by a second subscriber.
"$MIXSUP" listen --diagnostics --domain "$DOMAIN" --wait-publishers 20 \
  > "$WORK/diagnostics.out" 2> "$WORK/diagnostics.err" &
diagnostics_pid=$!
pids+=("$diagnostics_pid")
wait_for "$WORK/diagnostics.err" 'publisher\(s\) matched' 30
# 18 clouds, every 3rd spoilt: 12 valid + 6 refused.
"$MIXSUP" replay --data "$WORK/data" --domain "$DOMAIN" --rate 10 --loop --count 18 \
  --malformed-every 3 --wait-subscribers 20 --quiet > "$WORK/replay.out"
cat "$WORK/replay.out"
sleep 2.5  # the last frame through the network, then at least two status periods
stop_and_wait "$listen_pid" 20
stop_and_wait "$diagnostics_pid" 20
stop_and_wait "$node_pid" 20
totals=$(grep '^node totals:' "$WORK/node.out") || fail "no totals line from the node"
echo "$totals"
last=$(grep '^listen: last status' "$WORK/listen.out") || fail "no status sample received"
echo "$last"
samples=$(sed -nE 's/^listen: received ([0-9]+) NodeStatus$/\1/p' "$WORK/listen.out")
[ "$samples" -ge 3 ] || fail "only $samples status samples in about 4 s at a 0.5 s period"
num() { sed -E "s/.* $2 ([0-9]+).*/\1/" <<< "$1"; }
in=$(num "$last" frames_in)
out=$(num "$last" frames_out)
dropped=$(num "$last" frames_dropped)
rejected=$(num "$last" clouds_rejected)
[ "$in" -eq 18 ] || fail "status frames_in $in, not 18"
[ "$rejected" -eq 6 ] || fail "status clouds_rejected $rejected, not 6"
[ "$in" -eq $((out + dropped + rejected)) ] || fail "in $in != out $out + dropped $dropped + refused $rejected"
[ "$in" -eq "$(field "$totals" taken)" ] || fail "status frames_in $in, totals taken $(field "$totals" taken)"
[ "$out" -eq "$(field "$totals" published)" ] || fail "status frames_out $out, totals published $(field "$totals" published)"
[ "$dropped" -eq "$(field "$totals" dropped)" ] || fail "status frames_dropped $dropped, totals $(field "$totals" dropped)"
[ "$out" -gt 0 ] || fail "no DetectedObjects published"
grep -q 'drops "[^"]*zero_point_step=1' <<< "$last" || fail "the drops text does not count the refusals by reason"
# After the last cloud the input rate falls to 0 while the node keeps reporting.
grep -q 'input_hz 0.0 ' <<< "$last" || fail "the last sample's input rate is not 0 after the stream ended"
# Diagnostics: the refusals made some period WARN; the last period (no cloud) is WARN too, and
# its key-values carry the same totals as the status topic.
grep -q '^listen: diagnostics WARN "mixsup-node: detector" hardware_id "centerpoint_pillar_mixsup.mixsupw": [0-9]* clouds refused' "$WORK/diagnostics.out" ||
  fail "no WARN diagnostics for the refused clouds: $(head -3 "$WORK/diagnostics.out")"
diag=$(grep '^listen: last diagnostics' "$WORK/diagnostics.out") || fail "no diagnostics received"
echo "$diag"
grep -q "WARN .*no cloud this period; frames_in=$in frames_out=$out frames_dropped=$dropped clouds_refused=$rejected " <<< "$diag" ||
  fail "the last diagnostics do not agree with the status"
echo "PASS: $samples status samples; the last: $in in = $out out + $dropped dropped + $rejected refused"
