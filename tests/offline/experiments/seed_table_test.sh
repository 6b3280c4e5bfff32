#!/usr/bin/env bash
# seed_table.py over two made-up training seeds: the mean, the sample sd, the seed count, the
# share of run a and a run found in one file only.
set -euo pipefail
tool=$1
command -v python3 >/dev/null || { echo "no python3: skipped"; exit 77; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
row() {  # run car ped cyc map3d mapbev flip-rate
  printf '{"run": "%s", "ap_3d_moderate_r40": {"Car": %s, "Pedestrian": %s, "Cyclist": %s},
  "map_3d_moderate_r40": %s, "map_bev_moderate_r40": %s,
  "heading_flips": {"Car": {"rate_20_points": %s}}}' "$@"
}
echo "[$(row a 80 50 70 66 70 0.10), $(row c 70 40 60 57 60 0.2)]" >"$dir/s1.json"
echo "[$(row a 82 52 72 68 72 0.20)]" >"$dir/s2.json"
out=$(python3 "$tool" "$dir/s1.json" "$dir/s2.json" --markdown "$dir/t.md")
echo "$out"
grep -q '^| a | 2 | 81.00 +- 1.41 | 51.00 +- 1.41 | 71.00 +- 1.41 | 67.00 +- 1.41 | 71.00 +- 1.41 | 100.0 % | 15.0 % |$' <<<"$out"
grep -q '^| c | 1 | 70.00 (1 seed) | .* | 57.00 (1 seed) | 60.00 (1 seed) | 85.1 % | 20.0 % |$' <<<"$out"
cmp -s <(echo "$out") "$dir/t.md"
echo '{"not": "a table"}' >"$dir/bad.json"
if python3 "$tool" "$dir/bad.json" 2>"$dir/err"; then
  echo "a bad file was accepted"; exit 1
fi
grep -q "is not a results.json" "$dir/err"
echo "seed_table: ok"
