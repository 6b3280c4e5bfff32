#!/usr/bin/env python3
"""Writes the constructed oracle cases (label_2/ and results/data/ per case) of README.md.

Each case aims at rules of KITTI's evaluate_object.cpp; the devkit itself, built outside this
repository, then scores them and its stats files become expected/ (README.md has the command).
Deterministic: the same command writes the same bytes.

    python3 make_cases.py OUT_DIR
"""
import math
import os
import random
import sys

PLACEHOLDER_3D = "-1 -1 -1 -1000 -1000 -1000 -10"
DIGITS = [2]  # decimals of the numbers written; the boundary case needs more than KITTI's 2


def row(kind, trunc, occ, alpha, box2d, size, loc, ry, score=None, occ_text=None):
    h, w, l = size
    x, y, z = loc
    fmt = "%%.%df" % DIGITS[0]
    cols = [kind, "%.2f" % trunc, occ_text if occ_text is not None else "%d" % occ, fmt % alpha]
    cols += [fmt % v for v in box2d]
    cols += [fmt % v for v in (h, w, l, x, y, z, ry)]
    if score is not None:
        cols.append("%.4f" % score)
    return " ".join(cols)


def dont_care(box2d):
    return "DontCare -1 -1 -10 " + " ".join("%.2f" % v for v in box2d) + " " + PLACEHOLDER_3D


def image_box(x, z, h, rng):
    # A plausible 2-D box for an object at lateral x, depth z (focal length 720 px).
    cx = 610 + 720 * x / z
    height = 720 * h / z
    width = height * rng.uniform(0.6, 1.8)
    top = 180 - 0.5 * height + rng.uniform(-5, 5)
    return [cx - width / 2, top, cx + width / 2, top + height]


def jitter(loc, size, ry, rng, s):
    x, y, z = loc
    h, w, l = size
    return ((x + rng.gauss(0, s), y + rng.gauss(0, s / 3), z + rng.gauss(0, s)),
            (h * (1 + rng.gauss(0, s / 4)), w * (1 + rng.gauss(0, s / 4)), l * (1 + rng.gauss(0, s / 4))),
            ry + rng.gauss(0, 0.2))


SIZES = {"Car": (1.5, 1.6, 3.9), "Pedestrian": (1.75, 0.6, 0.8), "Cyclist": (1.7, 0.6, 1.8),
         "Van": (2.2, 1.9, 5.0), "Person_sitting": (1.2, 0.6, 0.8), "Truck": (3.2, 2.5, 9.0)}


def scene(rng, kinds, n):
    objs = []
    for _ in range(n):
        kind = rng.choice(kinds)
        size = SIZES[kind]
        loc = (rng.uniform(-15, 15), rng.uniform(1.5, 1.8), rng.uniform(6, 50))
        ry = rng.uniform(-math.pi, math.pi)
        box = image_box(loc[0], loc[2], size[0], rng)
        objs.append(dict(kind=kind, size=size, loc=loc, ry=ry, box=box,
                         trunc=rng.choice([0.0, 0.0, 0.1, 0.2, 0.4, 0.6]),
                         occ=rng.choice([0, 0, 1, 2, 3])))
    return objs


def write_case(out, name, frames):
    for sub in ("label_2", "results/data"):
        os.makedirs(os.path.join(out, name, sub), exist_ok=True)
    for i, (gt, det) in enumerate(frames):
        for sub, rows in (("label_2", gt), ("results/data", det)):
            with open(os.path.join(out, name, sub, "%06d.txt" % i), "w") as f:
                f.write("".join(r + "\n" for r in rows))


def detections_of(objs, rng, kinds_as=None, miss=0.15, noise=0.25):
    det = []
    for o in objs:
        if rng.random() < miss:
            continue
        kind = (kinds_as or {}).get(o["kind"], o["kind"])
        loc, size, ry = jitter(o["loc"], o["size"], o["ry"], rng, noise)
        box = [v + rng.gauss(0, 3) for v in o["box"]]
        alpha = ry - math.atan2(loc[0], loc[2])
        det.append(row(kind, 0, 0, alpha, box, size, loc, ry, score=rng.uniform(0.05, 1.0)))
    return det


def gt_rows(objs):
    return [row(o["kind"], o["trunc"], o["occ"], o["ry"] - math.atan2(o["loc"][0], o["loc"][2]),
                o["box"], o["size"], o["loc"], o["ry"]) for o in objs]


def case_dontcare(rng):
    frames = []
    for _ in range(6):
        objs = scene(rng, ["Car", "Pedestrian", "Cyclist"], 10)
        gt = gt_rows(objs)
        det = detections_of(objs, rng)
        for _ in range(3):
            region = [rng.uniform(100, 900), rng.uniform(150, 200)]
            region += [region[0] + rng.uniform(60, 200), region[1] + rng.uniform(40, 120)]
            gt.append(dont_care(region))
            # False positives inside the region (share 0.6 .. 1.0 of their 2-D box).
            for _ in range(2):
                w = (region[2] - region[0]) * rng.uniform(0.4, 0.9)
                hgt = (region[3] - region[1]) * rng.uniform(0.5, 0.9)
                x1 = region[0] + rng.uniform(-0.3 * w, region[2] - region[0] - 0.7 * w)
                box = [x1, region[1] + 2, x1 + w, region[1] + 2 + hgt]
                kind = rng.choice(["Car", "Pedestrian", "Cyclist"])
                loc = (rng.uniform(-10, 10), 1.6, rng.uniform(8, 40))
                det.append(row(kind, 0, 0, 0.3, box, SIZES[kind], loc, rng.uniform(-3, 3),
                               score=rng.uniform(0.1, 1.0)))
        # A DontCare row with a real 3-D box, and a car detection inside it.
        gt.append("DontCare -1 -1 -10 500.00 170.00 560.00 210.00 1.50 1.60 3.90 2.00 1.60 30.00 0.10")
        det.append(row("Car", 0, 0, 0.1, [505, 172, 540, 208], (1.5, 1.6, 3.9), (2.1, 1.6, 30.2), 0.1,
                       score=0.95))
        frames.append((gt, det))
    return frames


def case_boundaries(rng):
    DIGITS[0] = 4
    frames = []
    # Cars 4 m long (camera x at ry = 0), 2 m wide: a shift d along x gives BEV (and 3-D)
    # IoU (8 - 2d) / (8 + 2d), 0.7 at d = 12/17.
    d07 = 12.0 / 17.0
    for f in range(4):
        gt, det = [], []
        for k, (height, det_height) in enumerate([(25.00, 25.00), (25.01, 24.999), (40.00, 40.00),
                                                  (40.01, 39.999), (60, 25.00), (60, 60)]):
            z = 10 + 6 * k + f
            x = -6 + 2.5 * k
            top = 150.0
            gt.append(row("Car", 0, 0, 0.0, [300 + 60 * k, top, 350 + 60 * k, top + height],
                          (1.5, 2.0, 4.0), (x, 1.6, z), 0.0))
            shift = d07 + (-1e-3 if (k + f) % 2 else 1e-3)
            det.append(row("Car", 0, 0, 0.0, [300 + 60 * k, top, 350 + 60 * k, top + det_height],
                           (1.5, 2.0, 4.0), (x + shift, 1.6, z), 0.0, score=0.5 + 0.05 * k + 0.01 * f))
        # Pedestrians 1 m x 1 m: shift d gives (1 - d) / (1 + d), 0.5 at d = 1/3.
        for k in range(4):
            z = 12 + 5 * k
            gt.append(row("Pedestrian", 0, 0, 0.0, [700 + 30 * k, 140, 720 + 30 * k, 200],
                          (1.7, 1.0, 1.0), (3 + k, 1.6, z), 0.0))
            shift = 1.0 / 3.0 + (-1e-3 if k % 2 else 1e-3)
            det.append(row("Pedestrian", 0, 0, 0.0, [700 + 30 * k, 140, 720 + 30 * k, 200],
                           (1.7, 1.0, 1.0), (3 + k + shift, 1.6, z), 0.0, score=0.3 + 0.1 * k))
        # Rotated boxes near the threshold, and truncation / occlusion at each level's limit.
        for k in range(3):
            ry = 0.3 + 0.4 * k
            gt.append(row("Car", [0.15, 0.30, 0.50][k], k, ry, [100 + 50 * k, 160, 140 + 50 * k, 230],
                          (1.5, 1.7, 4.2), (-8 - k, 1.6, 20 + 3 * k), ry))
            det.append(row("Car", 0, 0, ry + 0.1, [100 + 50 * k, 160, 140 + 50 * k, 230],
                           (1.5, 1.7, 4.2), (-8 - k + 0.35 * math.cos(ry), 1.6,
                                             20 + 3 * k - 0.35 * math.sin(ry)), ry + 0.05,
                           score=0.9 - 0.1 * k))
        frames.append((gt, det))
    DIGITS[0] = 2
    return frames


def case_neighbours(rng):
    frames = []
    for _ in range(6):
        objs = scene(rng, ["Car", "Van", "Pedestrian", "Person_sitting", "Cyclist", "Truck"], 12)
        gt = gt_rows(objs)
        # Vans detected as cars, sitting persons as pedestrians, trucks as cars.
        det = detections_of(objs, rng, kinds_as={"Van": "Car", "Person_sitting": "Pedestrian",
                                                  "Truck": "Car"})
        # A low (< 25 px) truck detection on a car: ignored whatever its class, it may take
        # the car out of the count.
        for o in objs:
            if o["kind"] == "Car":
                box = [o["box"][0], o["box"][1], o["box"][2], o["box"][1] + 20]
                det.append(row("Truck", 0, 0, 0.0, box, o["size"], o["loc"], o["ry"], score=0.99))
                break
        frames.append((gt, det))
    return frames


def case_reading(rng):
    frames = []
    for f in range(5):
        objs = scene(rng, ["Car", "Pedestrian", "Cyclist"], 8)
        gt = gt_rows(objs)
        det = detections_of(objs, rng)
        det = [r.replace("Car ", "car ", 1) if i % 3 == 0 else r for i, r in enumerate(det)]
        det = [r.replace("Pedestrian ", "PEDESTRIAN ", 1) for r in det]
        if det:
            det.append(" ".join(det[0].split()[:15]))  # no score: the devkit skips the line
        if f == 2:
            # An occlusion written as 0.00: fscanf's %d reads "0" and the fields shift.
            o = objs[0]
            gt.insert(1, row(o["kind"], 0.0, 0, 0.1, o["box"], o["size"], o["loc"], o["ry"],
                             occ_text="0.00"))
        frames.append((gt, det))
    return frames


def case_no_aos(rng):
    frames = case_reading(random.Random(7))
    gt, det = frames[0]
    if det:
        parts = det[0].split()
        parts[3] = "-10"
        det[0] = " ".join(parts)
    frames[0] = (gt, det)
    return frames


def main():
    out = sys.argv[1]
    for name, make, seed in (("dontcare", case_dontcare, 1), ("boundaries", case_boundaries, 2),
                             ("neighbours", case_neighbours, 3), ("reading", case_reading, 4),
                             ("no_aos", case_no_aos, 5)):
        write_case(out, name, make(random.Random(seed)))


if __name__ == "__main__":
    main()
