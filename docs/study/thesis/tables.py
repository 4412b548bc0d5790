#!/usr/bin/env python3
"""Mean ± sd over seeds of `analyze summary --csv` tables, grouped by the
values a sweep varied (its index.csv), as Markdown; with --against, each
group's change against the group of the same R0 whose varied values are
those given (e.g. none: MODEL.md's reading).

    python3 docs/study/thesis/tables.py INDEX.csv SUMMARY.csv [--against ""] [--at-time] [--label TEXT] [--fit]

Only the standard library; every run of SUMMARY.csv (matched by file name)
must be in INDEX.csv.
Runs whose status is not "completed" are listed, never averaged; with
--at-time (a summary made with `analyze summary --at T`) runs that failed
only by not coming to rest by collapse.max_time are averaged too, since
they were measured at T, and the time-to-rest column is left out. --label
names the group without varied values (by default "MODEL.md's reading").
--fit adds, per reading, least-squares fits of log(y) = log c + p·log a
over all its runs (every seed) for y = front/R0 and R_centre/R0: p ± its
standard error, and c.
"""

import csv
import os
import statistics
import sys

COLUMNS = [
    ("a", "a"),
    ("R_centre/R0", "R_centre/R0"),
    ("R_inf/R0", "R_edge/R0"),
    ("front/R0", "front/R0"),
    ("H_inf/R0", "H∞/R0"),
    ("rest_time [T]", "time to rest"),
]


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def fmt(x, digits=4):
    return f"{x:.{digits}g}"


def fit(points):
    """(p, standard error of p, c) of log y = log c + p log a."""
    import math
    xs = [math.log(a) for a, _ in points]
    ys = [math.log(y) for _, y in points]
    n = len(xs)
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    p = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    c = my - p * mx
    residual = sum((y - c - p * x) ** 2 for x, y in zip(xs, ys))
    se = math.sqrt(residual / (n - 2) / sxx) if n > 2 else float("nan")
    return p, se, math.exp(c)


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    index = {row["file"]: row for row in read(argv[1])}
    summary = read(argv[2])
    against = None
    at_time = "--at-time" in argv
    label = argv[argv.index("--label") + 1] if "--label" in argv else "MODEL.md's reading"
    columns = [c for c in COLUMNS if not (at_time and c[0] == "rest_time [T]")]
    if "--against" in argv:
        against = argv[argv.index("--against") + 1]
    varied = [k for k in read(argv[1])[0] if k not in ("index", "file", "seed", "column.half_width")]
    groups, failed = {}, []
    for row in summary:
        run = index[os.path.basename(row["file"])]
        late = at_time and "not at rest after max_time" in row["status"]
        if row["status"] != "completed" and not late:
            failed.append((row["file"], run, row["status"]))
            continue
        if late:
            failed.append((row["file"], run, row["status"] + " (measured at the given time all the same)"))
        variant = ", ".join(f"{k} = {run[k]}" for k in varied if run[k] != "")
        key = (variant, float(run["column.half_width"]))
        groups.setdefault(key, []).append(row)
    means = {}
    head = "| reading | R0 | seeds | " + " | ".join(name for _, name in columns) + " |"
    print(head)
    print("|" + "---|" * (3 + len(columns)))
    for (variant, r0), rows in sorted(groups.items(), key=lambda g: (g[0][0] != "", g[0][0], -g[0][1])):
        cells, m = [], {}
        for col, _ in columns:
            values = [float(r[col]) for r in rows if r.get(col, "") not in ("", "NaN")]
            if not values:
                cells.append("–")
                continue
            mean = statistics.fmean(values)
            m[col] = mean
            sd = statistics.stdev(values) if len(values) > 1 else float("nan")
            cells.append(f"{fmt(mean)} ± {fmt(sd, 2)}" if len(values) > 1 else fmt(mean))
        means[(variant, r0)] = m
        name = variant or label
        print(f"| {name} | {fmt(r0)} | {len(rows)} | " + " | ".join(cells) + " |")
    if against is not None:
        print()
        print("| reading | R0 | " + " | ".join(f"Δ {name}" for _, name in columns) + " |")
        print("|" + "---|" * (2 + len(columns)))
        for (variant, r0), m in sorted(means.items(), key=lambda g: (g[0][0], -g[0][1])):
            base = means.get((against, r0))
            if variant == against or base is None:
                continue
            cells = []
            for col, _ in columns:
                if col in m and col in base and base[col] != 0:
                    cells.append(f"{100 * (m[col] / base[col] - 1):+.1f} %")
                else:
                    cells.append("–")
            print(f"| {variant} | {fmt(r0)} | " + " | ".join(cells) + " |")
    if "--fit" in argv:
        print()
        print("| reading | runs | p (front) | c (front) | p (R_centre) | c (R_centre) |")
        print("|---|---|---|---|---|---|")
        by_variant = {}
        for (variant, _), rows in groups.items():
            by_variant.setdefault(variant, []).extend(rows)
        for variant, rows in sorted(by_variant.items()):
            cells = []
            for col in ("front/R0", "R_centre/R0"):
                p, se, c = fit([(float(r["a"]), float(r[col])) for r in rows])
                cells += [f"{p:.3f} ± {se:.3f}", f"{c:.3g}"]
            print(f"| {variant or label} | {len(rows)} | " + " | ".join(cells) + " |")
    for file, run, status in failed:
        values = ", ".join(f"{k} = {v}" for k, v in run.items() if k not in ("index", "file") and v != "")
        print(f"\nnot completed: {file} ({values}): {status}")


if __name__ == "__main__":
    main(sys.argv)
