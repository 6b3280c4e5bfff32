#!/usr/bin/env bash
# Scores every case under CASES with KITTI's own evaluate_object.cpp and copies its stats
# files into CASE/expected/. The devkit is not part of this repository: build it elsewhere from
# a public copy of devkit_object (README.md says how) and pass the binary.
#   run_devkit.sh DEVKIT_BINARY CASES_DIR [SHARED_KITTI_DIR]
set -euo pipefail
devkit=$1
cases=$2
shared=${3:-}
for dir in "$cases"/*/; do
  name=$(basename "$dir")
  labels="$dir/label_2"
  if [[ ! -d $labels ]]; then
    labels="$shared/label_2"  # a case over the real KITTI frames reads their labels there
  fi
  n=$(find "$labels" -name '*.txt' | wc -l)
  work=$(mktemp -d)
  cp -r "$dir/results/data" "$work/data"
  GT_DIR="$labels" N_IMAGES="$n" "$devkit" "$work" > "$work/log.txt" 2>&1 || true
  rm -rf "$dir/expected"
  mkdir -p "$dir/expected"
  cp "$work"/stats_*.txt "$dir/expected/" 2>/dev/null || true
  echo "$name: $n frames, $(ls "$dir/expected" | wc -l) stats files"
  rm -rf "$work"
done
