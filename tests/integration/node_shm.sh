#!/usr/bin/env bash
# Shared memory: with runtime/node/config/cyclonedds-shm.xml and iceoryx's RouDi running, the
# clouds of a replay reach the node through iceoryx, not UDP, and every one is served
# (sanitized builds: every one accounted for).
# Evidence, both needed: Cyclone's own trace says the replay's writer and the node's reader
# took the shared-memory path, and the loopback interface carried less than a tenth of the
# clouds' bytes during the replay (over UDP it carries all of them, ~1.9 MB a cloud). Runs alone
# (RUN_SERIAL), so the interface's counter is this test's. Skipped (77) where iceoryx is not installed.
source "$(dirname "$0")/lib.sh"
command -v iox-roudi > /dev/null || { echo "SKIP: iox-roudi not found (toolchain/install-deps installs iceoryx)"; exit 77; }
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
# RouDi reserves ~210 MiB of /dev/shm with runtime/node/config/roudi.toml (a container's
# default /dev/shm is 64 MiB).
shm_free_kib=$(df --output=avail -k /dev/shm | tail -1)
[ "$shm_free_kib" -ge $((256 * 1024)) ] || { echo "SKIP: /dev/shm has $((shm_free_kib / 1024)) MiB free, RouDi needs ~210"; exit 77; }
# RouDi is one per host. One that another process started (a second build tree's test run, a
# developer's node) may stop under this test, and the node then aborts: skip instead.
if pgrep -x iox-roudi > /dev/null; then
  echo "SKIP: a RouDi of another process runs on this host (its lifetime is not this test's)"
  exit 77
fi
iox-roudi -c "$source_dir/runtime/node/config/roudi.toml" > "$WORK/roudi.log" 2>&1 &
roudi_pid=$!
pids+=("$roudi_pid")
wait_for "$WORK/roudi.log" 'RouDi is ready for clients' 30
# The shipped file plus Cyclone's shared-memory trace, one file per process.
sed "s|</Domain>|<Tracing><Category>shm</Category><OutputFile>$WORK/cyclone_\${CYCLONEDDS_PID}.log</OutputFile></Tracing></Domain>|" \
  "$source_dir/runtime/node/config/cyclonedds-shm.xml" > "$WORK/cyclonedds-shm-trace.xml"
export CYCLONEDDS_URI="file://$WORK/cyclonedds-shm-trace.xml"
clouds=10
make_data 5
start_node
start_listen
lo_bytes() { awk -F'[: ]+' '$2 == "lo" { print $11 }' /proc/net/dev; }  # transmitted bytes
before=$(lo_bytes)
"$MIXSUP" replay --data "$WORK/data" --domain "$DOMAIN" --rate 5 --loop --count "$clouds" \
  --wait-subscribers 20 --quiet > "$WORK/replay.out"
sleep 1.5
after=$(lo_bytes)
stop_and_wait "$listen_pid" 20
stop_and_wait "$node_pid" 20
totals=$(grep '^node totals:' "$WORK/node.out")
echo "$totals"
taken=$(field "$totals" taken)
published=$(field "$totals" published)
dropped=$(field "$totals" dropped)
[ "$taken" -eq "$clouds" ] || fail "the node took $taken of $clouds clouds"
# Sanitized builds serve slower than the replay's rate and drop (latest wins): the accounting
# must still hold, and at least one cloud must make it through.
[ "$((published + dropped))" -eq "$taken" ] || fail "published $published + dropped $dropped != taken $taken"
[ "$published" -ge 1 ] || fail "nothing published"
[ "${SANITIZED:-0}" = 1 ] || [ "$published" -eq "$clouds" ] || fail "published $published of $clouds"
grep -q "^listen: received $published DetectedObjects" "$WORK/listen.out" ||
  fail "the listener did not receive the $published messages: $(grep '^listen: received' "$WORK/listen.out")"
grep -lq "Writer's topic name will be DDS:Cyclone:rt/sensing/lidar/pointcloud" "$WORK"/cyclone_*.log ||
  fail "no writer of the clouds took the shared-memory path: $(cat "$WORK"/cyclone_*.log | head -20)"
grep -lq "Reader's topic name will be DDS:Cyclone:rt/sensing/lidar/pointcloud" "$WORK"/cyclone_*.log ||
  fail "no reader of the clouds took the shared-memory path"
sent=$((after - before))
cloud_bytes=$(( $(cat "$WORK"/data/velodyne/*.bin | wc -c) * clouds / 5 ))  # the replay loops over 5 frames
echo "loopback bytes during the replay: $sent; the clouds' points alone: $cloud_bytes"
[ "$sent" -lt $((cloud_bytes / 10)) ] || fail "$sent bytes on lo: the clouds went over UDP"
if [ -n "${roudi_pid:-}" ]; then
  kill -INT "$roudi_pid" && wait "$roudi_pid" || true  # leaves no stale segments behind
fi
echo "PASS: $clouds clouds through iceoryx ($published served), $sent bytes on lo"
