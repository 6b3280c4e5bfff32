#!/usr/bin/env bash
# The node refuses bad weights with a clear message and a non-zero exit.
source "$(dirname "$0")/lib.sh"
check_refusal() {  # check_refusal FILE PATTERN
  local rc=0
  "$NODE" --weights "$1" --domain "$DOMAIN" > "$WORK/out" 2> "$WORK/err" || rc=$?
  [ "$rc" -ne 0 ] || fail "exit status 0 for $1"
  grep -Eq "$2" "$WORK/err" || { cat "$WORK/err" >&2; fail "no message matching '$2' for $1"; }
  echo "refused $1 (exit $rc): $(head -1 "$WORK/err")"
}
check_refusal "$WORK/missing.mixsupw" 'cannot load weights: .*missing.mixsupw'
head -c 100 /dev/urandom > "$WORK/noise.mixsupw"
check_refusal "$WORK/noise.mixsupw" 'cannot load weights'
head -c 4096 "$WEIGHTS" > "$WORK/truncated.mixsupw"
check_refusal "$WORK/truncated.mixsupw" 'cannot load weights'
# Start-up checks before anything is served: an arena budget below the model's plan (with the
# sizes), real-time priorities that leave no room for the reader above and the writer below,
# a deadline whose nanoseconds would overflow.
check_option_refusal() {  # check_option_refusal PATTERN ARGS...
  local pattern=$1 rc=0
  shift
  "$NODE" --weights "$WEIGHTS" --domain "$DOMAIN" "$@" > "$WORK/out" 2> "$WORK/err" || rc=$?
  [ "$rc" -ne 0 ] || fail "exit status 0 for $*"
  grep -Eq "$pattern" "$WORK/err" || { cat "$WORK/err" >&2; fail "no message matching '$pattern' for $*"; }
  echo "refused $* (exit $rc): $(head -1 "$WORK/err")"
}
check_option_refusal 'arena would need [0-9]+ bytes, over max_arena_bytes 100000' \
  --max-arena-bytes 100000
check_option_refusal 'priority 99 with --realtime must lie in \[2, 98\]' --realtime --priority 99
check_option_refusal 'deadline-ms' --deadline-ms 10000000000
# The options file is read: its weights entry is the file refused.
printf 'weights = "%s"\ndomain = %s\n' "$WORK/from_config.mixsupw" "$DOMAIN" > "$WORK/node.toml"
rc=0; "$NODE" --config "$WORK/node.toml" > /dev/null 2> "$WORK/err" || rc=$?
[ "$rc" -ne 0 ] && grep -q 'from_config.mixsupw' "$WORK/err" || fail "--config: $(cat "$WORK/err")"
rc=0; "$NODE" > /dev/null 2>&1 || rc=$?
[ "$rc" -ne 0 ] || fail "no --weights: exit status 0"
"$NODE" --help > "$WORK/help" || fail "--help failed"
grep -q -- '--weights' "$WORK/help" || fail "--help does not list --weights"
echo "PASS"
