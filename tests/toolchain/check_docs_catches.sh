#!/usr/bin/env bash
# toolchain/check-docs must fail on docs_fixture/docs/planted.md, report each planted name
# (file:line and token) and nothing that exists.
set -u
here=$(cd "$(dirname "$0")" && pwd)
out=$(python3 "$here/../../toolchain/check-docs" --root "$here/docs_fixture" 2>&1)
rc=$?
echo "$out"
fail=0
if [ "$rc" -ne 1 ]; then
  echo "FAIL: exit status $rc, expected 1"
  fail=1
fi
for expected in \
  'docs/planted.md:9: src/missing_planted.hpp: no such path' \
  'docs/planted.md:10: absent_planted.hpp: no file of that name' \
  'docs/planted.md:11: ../src/gone_planted.md: link to a path that does not exist' \
  'docs/planted.md:12: nosuch-planted: no such CMake preset' \
  'docs/planted.md:13: nosuch_planted_target: no such CMake target' \
  'docs/planted.md:14: ../shared/DESIGN.md: a document outside the repository' \
  'docs/planted.md:17: src/missing_tool_planted: no such path'; do
  if ! grep -qF -- "$expected" <<<"$out"; then
    echo "FAIL: not reported: $expected"
    fail=1
  fi
done
count=$(grep -c '^docs/planted.md:' <<<"$out")
if [ "$count" -ne 7 ]; then
  echo "FAIL: $count problems reported, expected exactly the 7 planted ones"
  fail=1
fi
[ "$fail" -eq 0 ] && echo "check-docs caught every planted name and nothing else"
exit "$fail"
