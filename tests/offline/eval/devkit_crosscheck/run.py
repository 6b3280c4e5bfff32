#!/usr/bin/env python3
"""Compares mixsup's evaluator with devkit_port.py on random scenes of 30 frames (all three
classes, Van, Person_sitting, Truck, DontCare regions, near misses, duplicates, false positives
inside DontCare boxes), in both protocols.

usage: run.py BUILD_DIR/tests/offline/eval/eval_devkit_crosscheck [SEEDS]
prints every mismatch and the count; exits 1 if there is one.
"""
import json
import os
import subprocess
import sys
import tempfile

binary = sys.argv[1]
seeds = int(sys.argv[2]) if len(sys.argv) > 2 else 40
here = os.path.dirname(os.path.abspath(__file__))
bad = 0
total = 0
with tempfile.TemporaryDirectory() as tmp:
    for seed in range(1, seeds + 1):
        for mode in ("kitti", "synthetic"):
            subprocess.run([sys.executable, os.path.join(here, "devkit_port.py"), str(seed), mode,
                            tmp], check=True)
            with open(os.path.join(tmp, "ref.json")) as fh:
                ref = json.load(fh)
            out = subprocess.run([binary, os.path.join(tmp, "scene.txt"), mode],
                                 capture_output=True, text=True, check=True).stdout
            for line in out.splitlines():
                cls, metric, level, r40, r11, n, nt = line.split()
                key = f"{cls} {metric} {level}"
                want = ref[key]
                total += 1
                if want is None:
                    ok = int(n) == 0
                else:
                    ok = (abs(want[0] - float(r40)) < 1e-6 and abs(want[1] - float(r11)) < 1e-6
                          and want[2] == int(n) and want[3] == int(nt))
                if not ok:
                    bad += 1
                    print(f"seed {seed} {mode} {key}: devkit port {want}, mixsup {r40} {r11} {n} {nt}")
print(f"compared {total} curves, {bad} mismatches")
sys.exit(1 if bad else 0)
