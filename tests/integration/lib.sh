# Shared by the integration tests: processes on loopback DDS, started and stopped by the test.
# The test's CMake entry sets MIXSUP (the tool), NODE (mixsup-node), WEIGHTS, CYCLONEDDS_URI,
# WORK (a scratch folder of this test) and DOMAIN (a DDS domain of this test alone, so tests
# running side by side do not hear each other).
set -euo pipefail
: "${MIXSUP:?}" "${NODE:?}" "${WEIGHTS:?}" "${WORK:?}" "${DOMAIN:?}" "${CYCLONEDDS_URI:?}"
export CYCLONEDDS_URI
rm -rf "$WORK" && mkdir -p "$WORK"
pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
}
trap cleanup EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

# wait_for FILE PATTERN SECONDS: until a line of FILE matches (grep -E) or the time is up.
wait_for() {
  local file=$1 pattern=$2 seconds=$3 i
  for ((i = 0; i < seconds * 10; i++)); do
    grep -Eq "$pattern" "$file" 2>/dev/null && return 0
    sleep 0.1
  done
  echo "--- $file:" >&2; cat "$file" >&2 || true
  fail "no line matching '$pattern' in $file after $seconds s"
}

# stop_and_wait PID SECONDS: SIGINT, then the exit status (fails when it does not exit).
stop_and_wait() {
  local pid=$1 seconds=$2 i
  kill -INT "$pid" 2>/dev/null || true
  for ((i = 0; i < seconds * 10; i++)); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  kill -0 "$pid" 2>/dev/null && fail "process $pid ignored SIGINT for $seconds s"
  wait "$pid"
}

# A small synthetic data set (deterministic seed) to replay.
make_data() { "$MIXSUP" sim --out "$WORK/data" --frames "${1:-10}" --seed 4242 > "$WORK/sim.log"; }

start_node() {
  "$NODE" --weights "$WEIGHTS" --domain "$DOMAIN" --status-period "${STATUS_PERIOD:-5}" "$@" \
    > "$WORK/node.out" 2> "$WORK/node.err" &
  node_pid=$!
  pids+=("$node_pid")
  wait_for "$WORK/node.out" '^mixsup-node: serving' 60
}

start_listen() {
  "$MIXSUP" listen --domain "$DOMAIN" --quiet --wait-publishers 20 "$@" \
    > "$WORK/listen.out" 2> "$WORK/listen.err" &
  listen_pid=$!
  pids+=("$listen_pid")
  wait_for "$WORK/listen.err" 'publisher\(s\) matched' 30
  grep -q '^listen: 0 publisher' "$WORK/listen.err" && fail "listen found no publisher"
  return 0
}

# field LINE KEY: the number after KEY= in LINE.
field() { sed -E "s/.*[ :]$2=([0-9]+).*/\1/" <<< "$1"; }
