#!/usr/bin/env python3
"""Box geometry errors of KITTI result files against label_2 ground truth.

AP says how many boxes pass an IoU threshold; this says why the others do not. Each ground-truth
object of the class is matched to the nearest prediction of that class (BEV centre distance
below --max-distance, score at least --score); for the matched pairs it prints the median centre
error, each size's median error next to that of always guessing the mean size, the correlation
of predicted and true size, the yaw error modulo pi (what box IoU sees) and the share of
matches whose heading is reversed (yaw error above 160 degrees).

usage: offline/experiments/box_errors.py --results DIR --labels DIR [--class Car]
"""
import argparse
import math
import os
import statistics as st
import sys


def read(path):
    with open(path) as f:
        return [line.split() for line in f if line.strip()]


def corr(a, b):
    ma, mb = st.mean(a), st.mean(b)
    sa = math.sqrt(sum((x - ma) ** 2 for x in a))
    sb = math.sqrt(sum((y - mb) ** 2 for y in b))
    return sum((x - ma) * (y - mb) for x, y in zip(a, b)) / (sa * sb) if sa > 0 and sb > 0 else 0.0


def angle(a):
    """a wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--results", required=True, help="folder of NNNNNN.txt result files")
    p.add_argument("--labels", required=True, help="folder of NNNNNN.txt label_2 files")
    p.add_argument("--class", dest="cls", default="Car", help="KITTI class (default Car)")
    p.add_argument("--score", type=float, default=0.3, help="least score of a match (0.3)")
    p.add_argument("--max-distance", type=float, default=1.0, help="BEV metres (1.0)")
    a = p.parse_args()
    if not os.path.isdir(a.results) or not os.path.isdir(a.labels):
        sys.exit("box_errors: --results and --labels must be folders")

    pred, true, dist = [], [], []
    for name in sorted(os.listdir(a.results)):
        gt_path = os.path.join(a.labels, name)
        if not name.endswith(".txt") or not os.path.isfile(gt_path):
            continue
        results = [r for r in read(os.path.join(a.results, name))
                   if r[0] == a.cls and float(r[15]) >= a.score]
        for g in read(gt_path):
            if g[0] != a.cls:
                continue
            gx, gz = float(g[11]), float(g[13])  # camera x and z span the ground plane
            best, best_d = None, a.max_distance
            for r in results:
                d = math.hypot(float(r[11]) - gx, float(r[13]) - gz)
                if d < best_d:
                    best, best_d = r, d
            if best is not None:
                pred.append([float(v) for v in best[8:15]])
                true.append([float(v) for v in g[8:15]])
                dist.append(best_d)
    if len(pred) < 2:
        sys.exit("box_errors: fewer than 2 matched %s objects" % a.cls)

    print("%s: %d matched (score >= %.2f, within %.1f m)" % (a.cls, len(pred), a.score,
                                                              a.max_distance))
    q = st.quantiles(dist, n=4)
    print("  centre (BEV)  median %.3f m, p75 %.3f m" % (st.median(dist), q[2]))
    for i, label in [(0, "height"), (1, "width"), (2, "length"), (4, "bottom")]:
        ps, ts = [v[i] for v in pred], [v[i] for v in true]
        mean = st.mean(ts)
        print("  %-6s median error %.3f m (mean-size guess %.3f), correlation %.2f" %
              (label, st.median(abs(x - y) for x, y in zip(ps, ts)),
               st.median(abs(y - mean) for y in ts), corr(ps, ts)))
    full = [abs(angle(v[6] - t[6])) * 180.0 / math.pi for v, t in zip(pred, true)]
    mod_pi = [min(e, 180.0 - e) for e in full]
    q = st.quantiles(mod_pi, n=10)
    print("  yaw mod pi    median %.1f deg, p90 %.1f deg" % (st.median(mod_pi), q[8]))
    reversed_share = sum(1 for e in full if e > 160.0) / len(full)
    print("  heading reversed (error > 160 deg): %.1f %%" % (100.0 * reversed_share))


if __name__ == "__main__":
    main()
