"""The rolling-resistance study's tables from its runs (sim sweep
data/sweeps/rolling.toml) and the `analyze report` of each view
(docs/study/rolling/views.sh, docs/study/rolling/report.sh).

For every shape, drag and a, and every μ_r, the mean over seeds (± half
the spread of the two seeds) of R∞/R0 (farthest grain), front/R0, H∞/R0,
the failure angle and the time to rest, and the late creep: the share of
the collapse after the kinetic energy first fell below 10⁻³ of its peak,
and how much R∞ grew in it. Ratios are to μ_r = 0 of the same shape, drag
and a. Lengths in L, times in T. (The runs' wall times are in the reports'
runs.csv, but the sweep shared the machine with other work and was paused
at times: the cost is measured by bench/rolling-cost.sh instead.)

Usage: python3 docs/study/rolling/tables.py SWEEP_FOLDER REPORTS_FOLDER
"""

import csv
import math
import os
import sys

import h5py
import numpy as np

LOW = 1e-3


def late_creep(path):
    """(share of the collapse's time after KE < LOW·peak, R∞ growth in it)."""
    with h5py.File(path, "r") as f:
        t = f["observables/kinetic_energy_translation/time"][:]
        ke = f["observables/kinetic_energy_translation/value"][:] + f["observables/kinetic_energy_rotation/value"][:]
        x = f["particles/discs/position/value"]
        r = f["particles/discs/radius"][:]
        collapse = np.nonzero(t >= 0.0)[0]
        # The first collapse frame is the last of those at t = 0.
        first = collapse[np.searchsorted(t[collapse], 0.0, side="right") - 1] if len(collapse) else 0
        k = np.arange(first, len(t))
        peak = int(k[np.argmax(ke[k])])
        below = [j for j in range(peak, len(t)) if ke[j] < LOW * ke[peak]]
        if not below:
            return math.nan, math.nan
        low = below[0]
        end = len(t) - 1
        reach = lambda j: float(np.max(np.abs(x[j, :, 0]) + r))
        share = (t[end] - t[low]) / t[end] if t[end] > 0 else math.nan
        return share, reach(end) / reach(low) - 1.0


def read_runs(reports):
    """runs.csv rows of every view, by file name, with the front at t = 30
    (from the view's summary-at-30.csv, when there is one) as "front30"."""
    rows = {}
    for view in sorted(os.listdir(reports)):
        path = os.path.join(reports, view, "runs.csv")
        if not os.path.exists(path):
            continue
        early = {}
        at30 = os.path.join(reports, view, "summary-at-30.csv")
        if os.path.exists(at30):
            early = {os.path.basename(r["file"]): r for r in csv.DictReader(open(at30))}
        for row in csv.DictReader(open(path)):
            row["view"] = view
            row["front30"] = early[row["file"]]["front/R0"] if row["file"] in early else "nan"
            rows[row["file"]] = row
    return rows


def col(row, name):
    for key, value in row.items():
        if key == name or key.startswith(name + " ["):
            return float(value)
    raise KeyError(name)


def mean_half_spread(values):
    values = [v for v in values if not math.isnan(v)]
    if not values:
        return math.nan, math.nan
    return sum(values) / len(values), (max(values) - min(values)) / 2


def fmt(m, s, digits=3):
    if math.isnan(m):
        return "–"
    return f"{m:.{digits}g} ± {s:.1g}" if s > 0 else f"{m:.{digits}g}"


def main():
    sweep, reports = sys.argv[1], sys.argv[2]
    runs = read_runs(reports)
    groups = {}
    for row in runs.values():
        key = (row["view"], float(row["R0 [L]"]), col(row, "mu_r"))
        groups.setdefault(key, []).append(row)
    measures = {}
    for name, row in runs.items():
        measures[name] = late_creep(os.path.join(sweep, name))
    for view in sorted({k[0] for k in groups}):
        drag = not view.endswith("no-drag")
        print(f"\n## {view}\n")
        if drag:
            print("| a | μ_r | runs | R∞/R0 | front/R0 | H∞/R0 | failure angle [deg] | rest time [T] | "
                  "late share of the time | R∞ growth late | R∞ ratio | rest-time ratio |")
            print("|---|---|---|---|---|---|---|---|---|---|---|---|")
        else:
            print("| a | μ_r | runs | R∞/R0 at t = 60 | front/R0 | front change from t = 30 | H∞/R0 | "
                  "failure angle [deg] | front ratio |")
            print("|---|---|---|---|---|---|---|---|---|")
        for r0 in sorted({k[1] for k in groups if k[0] == view}, reverse=True):
            base = groups.get((view, r0, 0.0), [])
            base_of = lambda f: mean_half_spread([f(r) for r in base])[0]
            for mu_r in sorted({k[2] for k in groups if k[0] == view and k[1] == r0}):
                rows = groups[(view, r0, mu_r)]
                get = lambda f: mean_half_spread([f(r) for r in rows])
                a = get(lambda r: col(r, "a"))[0]
                reach = get(lambda r: col(r, "R_inf/R0"))
                front = get(lambda r: col(r, "front/R0"))
                height = get(lambda r: col(r, "H_inf/R0"))
                angle = get(lambda r: col(r, "failure_angle"))
                rest = get(lambda r: col(r, "rest_time"))
                share = get(lambda r: measures[r["file"]][0])
                moved = get(lambda r: col(r, "front/R0") / float(r["front30"]) - 1.0)
                growth = get(lambda r: measures[r["file"]][1])
                ratio = lambda m, f: m / base_of(f) if base else math.nan
                if drag:
                    print(f"| {a:.2f} | {mu_r:g} | {len(rows)} | {fmt(*reach)} | {fmt(*front)} | {fmt(*height)} | "
                          f"{fmt(*angle)} | {fmt(*rest)} | {fmt(share[0], share[1], 2)} | "
                          f"{fmt(100 * growth[0], 100 * growth[1], 2)} % | "
                          f"{ratio(reach[0], lambda r: col(r, 'R_inf/R0')):.3f} | "
                          f"{ratio(rest[0], lambda r: col(r, 'rest_time')):.2f} |")
                else:
                    print(f"| {a:.2f} | {mu_r:g} | {len(rows)} | {fmt(*reach)} | {fmt(*front)} | "
                          f"{fmt(100 * moved[0], 100 * moved[1], 2)} % | {fmt(*height)} | {fmt(*angle)} | "
                          f"{ratio(front[0], lambda r: col(r, 'front/R0')):.3f} |")
    fits(groups)


def fits(groups):
    """Power laws (X − 1) = λ·a^p fitted by least squares on log–log axes
    over every run of a view and μ_r, X = R∞/R0 and X = front/R0."""
    print("\n## Power laws (X − 1) = λ·a^p over the three a (all runs)\n")
    print("| view | μ_r | runs | p (R∞) | λ (R∞) | p (front) | λ (front) |")
    print("|---|---|---|---|---|---|---|")
    for view, mu_r in sorted({(k[0], k[2]) for k in groups}):
        rows = [r for k, rs in groups.items() if k[0] == view and k[2] == mu_r for r in rs]
        a = np.log([col(r, "a") for r in rows])
        out = []
        for name in ["R_inf/R0", "front/R0"]:
            y = np.log([col(r, name) - 1.0 for r in rows])
            if len(set(np.round(a, 2))) < 3:
                out += ["–", "–"]
                continue
            p, c = np.polyfit(a, y, 1)
            out += [f"{p:.3f}", f"{math.exp(c):.3g}"]
        print(f"| {view} | {mu_r:g} | {len(rows)} | " + " | ".join(out) + " |")


if __name__ == "__main__":
    main()
