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
# The options file is read: its weights entry is the file refused.
printf 'weights = "%s"\ndomain = %s\n' "$WORK/from_config.mixsupw" "$DOMAIN" > "$WORK/node.toml"
rc=0; "$NODE" --config "$WORK/node.toml" > /dev/null 2> "$WORK/err" || rc=$?
[ "$rc" -ne 0 ] && grep -q 'from_config.mixsupw' "$WORK/err" || fail "--config: $(cat "$WORK/err")"
rc=0; "$NODE" > /dev/null 2>&1 || rc=$?
[ "$rc" -ne 0 ] || fail "no --weights: exit status 0"
"$NODE" --help | grep -q -- '--weights' || fail "--help does not list --weights"
echo "PASS"
