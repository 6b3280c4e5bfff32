#!/usr/bin/env bash
# The installed package works for another project: install this build into a scratch prefix,
# build examples/embed_runtime against it twice (find_package(mixsup), then pkg-config's flags
# alone), run both on the installed weights and a frame of the installed `mixsup sim`, and
# compare with what the installed `mixsup detect` finds. Environment: BUILD, SRC, WORK,
# CXX_COMPILER.
set -euo pipefail
rm -rf "$WORK" && mkdir -p "$WORK"
prefix=$WORK/prefix
cmake --install "$BUILD" --prefix "$prefix" > "$WORK/install.log"
for f in bin/mixsup bin/mixsup-node lib/cmake/mixsup/mixsupConfig.cmake \
         lib/cmake/mixsup/mixsupConfigVersion.cmake lib/pkgconfig/mixsup.pc \
         include/mixsup/runtime/pipeline.hpp share/mixsup/weights/centerpoint_pillar_mixsup.mixsupw \
         share/mixsup/config/cyclonedds-loopback.xml; do
  [ -e "$prefix/$f" ] || { echo "not installed: $f"; exit 1; }
done
if grep -rq "$SRC" "$prefix/lib/cmake/mixsup"; then
  echo "the installed package points back into the source tree:"
  grep -rn "$SRC" "$prefix/lib/cmake/mixsup" | head -5
  exit 1
fi
weights=$prefix/share/mixsup/weights/centerpoint_pillar_mixsup.mixsupw
# A frame made by the installed tool.
"$prefix/bin/mixsup" sim --out "$WORK/frames" --frames 1 --seed 7 > "$WORK/sim.log"
frame=$WORK/frames/velodyne/000000.bin

cmake -S "$SRC/examples/embed_runtime" -B "$WORK/cmake" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_CXX_COMPILER="$CXX_COMPILER" -DCMAKE_PREFIX_PATH="$prefix" > "$WORK/configure.log"
cmake --build "$WORK/cmake" > "$WORK/build.log"
"$WORK/cmake/embed_runtime" "$weights" "$frame" > "$WORK/find_package.out"
head -1 "$WORK/find_package.out"

export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
# shellcheck disable=SC2046  # pkg-config's output is a list of flags
"$CXX_COMPILER" -std=c++20 -O2 "$SRC/examples/embed_runtime/main.cpp" -o "$WORK/embed_pc" \
  $(pkg-config --cflags --libs mixsup)
"$WORK/embed_pc" "$weights" "$frame" > "$WORK/pkg_config.out"
cmp "$WORK/find_package.out" "$WORK/pkg_config.out" || { echo "the pkg-config build differs"; exit 1; }

# The embedded runtime finds what the installed tool finds: class and score of every detection
# scoring 0.3 or more, in the tool's KITTI result file and in the example's output.
"$prefix/bin/mixsup" detect --weights "$weights" --data "$WORK/frames" --out "$WORK/results" \
  > "$WORK/detect.log"
awk '$16 >= 0.3 { printf "%s %.3f\n", tolower($1), $16 }' "$WORK/results/000000.txt" |
  sort > "$WORK/tool.txt"
awk '$3 >= 0.3 && $2 == "score" { printf "%s %.3f\n", $1, $3 }' "$WORK/find_package.out" |
  sort > "$WORK/embedded.txt"
[ -s "$WORK/tool.txt" ] || { echo "the tool found nothing scoring 0.3 on the frame"; exit 1; }
diff "$WORK/tool.txt" "$WORK/embedded.txt" || { echo "the embedded runtime and mixsup detect differ"; exit 1; }
echo "$(wc -l < "$WORK/tool.txt") detections >= 0.3, the same in mixsup detect and the embedded runtime"
