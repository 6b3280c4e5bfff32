#!/usr/bin/env python3
"""Mean and standard deviation over training seeds of label_efficiency's tables.

usage: offline/experiments/seed_table.py RESULTS.json [RESULTS.json ...] [--markdown OUT.md]

Each RESULTS.json is the results.json (or results_test.json) of one label_efficiency work
directory, all trained with a different --seed on the same splits. Rows are the runs (a, b, c,
...) in the order of the first file; a row's cells are mean +- sample sd over the files that hold
that run, with the seed count n. "% of a" is the mean of the row over the mean of run a. A run
found in one file only is marked single-seed (no sd).
"""
import argparse
import json
import statistics
import sys

METRICS = [
    ("Car 3D", lambda r: r["ap_3d_moderate_r40"]["Car"]),
    ("Ped 3D", lambda r: r["ap_3d_moderate_r40"]["Pedestrian"]),
    ("Cyc 3D", lambda r: r["ap_3d_moderate_r40"]["Cyclist"]),
    ("mAP 3D", lambda r: r["map_3d_moderate_r40"]),
    ("mAP BEV", lambda r: r["map_bev_moderate_r40"]),
]


def cell(values):
    mean = statistics.fmean(values)
    if len(values) < 2:
        return mean, f"{mean:.2f} (1 seed)"
    return mean, f"{mean:.2f} +- {statistics.stdev(values):.2f}"


def car_flips(rows):
    rates = [r["heading_flips"]["Car"]["rate_20_points"] for r in rows if "heading_flips" in r]
    if not rates:
        return "-"
    return f"{100.0 * statistics.fmean(rates):.1f} %"


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", nargs="+", help="results.json of one training seed each")
    parser.add_argument("--markdown", help="also write the table to this file")
    args = parser.parse_args(argv)
    runs = {}
    order = []
    for path in args.results:
        try:
            with open(path, encoding="utf-8") as f:
                table = json.load(f)
        except (OSError, json.JSONDecodeError) as e:
            sys.exit(f"seed_table: cannot read {path}: {e}")
        if not isinstance(table, list):
            table = [table]
        for row in table:
            name = row.get("run") if isinstance(row, dict) else None
            if name is None or "map_3d_moderate_r40" not in row:
                sys.exit(f"seed_table: {path} is not a results.json of mixsup compare")
            if name not in runs:
                runs[name] = []
                order.append(name)
            runs[name].append(row)
    base = statistics.fmean(METRICS[3][1](r) for r in runs[order[0]])
    head = ["run", "n"] + [m for m, _ in METRICS] + [f"% of {order[0]} (mAP 3D)", "Car flips"]
    lines = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * (len(head) - 1)]
    for name in order:
        rows = runs[name]
        cells = [name, str(len(rows))]
        for metric, get in METRICS:
            mean, text = cell([get(r) for r in rows])
            cells.append(text)
            if metric == "mAP 3D":
                share = 100.0 * mean / base if base > 0 else 0.0
        cells += [f"{share:.1f} %", car_flips(rows)]
        lines.append("| " + " | ".join(cells) + " |")
    text = "\n".join(lines) + "\n"
    sys.stdout.write(text)
    if args.markdown:
        with open(args.markdown, "w", encoding="utf-8") as f:
            f.write(text)


if __name__ == "__main__":
    main(sys.argv[1:])
