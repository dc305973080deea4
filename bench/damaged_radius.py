#!/usr/bin/python3
"""The TWC's damaged zone against the elastic-brittle-plastic ground response (issue 18, item 5).

  python3 bench/damaged_radius.py OUTPUT_DIR [OUTPUT_DIR ...] [--levels 6,8,10,11.5] [--csv F] [--plot F.png]

For each run folder (a TWC run with a time series: -output_series_every > 0, as cases/twc/twc.yaml
writes it) and each confinement level, the first snapshot of series.h5 at which the staged
confinement (solids.csv) has reached the level, and in it, by the elements' reference centroids:
  r_failed  the outer radius of the failed zone: the outermost 0.5 mm ring, counted outward from
            the wall without a gap, in which at least half of the elements are past their peak
            (damage > 0) or removed: the continuum notion of a failed zone that Brown et al. use;
  r_broken  the largest radius of an element with a fully broken joint or removed (the breakout's
            depth, the run's "breakout" line);
  r_damaged the largest radius of an element past its peak.
Beside them, the ground response of Brown, Bray, Ladanyi & Hoek (1983) for the hole in an infinite
medium under p0 = the confinement, the report's peak strength (c 3.5 MPa, tan phi 0.39) and a
residual of friction only (the joints' tan phi_r 0.39, c_r = 0): its failed-zone radius is
unbounded as soon as the wall fails (sigma_rr = 0 through a cohesionless failed zone with nothing
in the hole). So the script also gives the residual cohesion c_r that would bound the failed zone
at the FDEM's r_failed (physics/analytic/ground_response.hpp, the same closed form), the residual
strength the FDEM's broken rock behaves as if it had: constant over the levels if the FDEM's
failed zone is an elastic-brittle-plastic one.
"""
import argparse
import csv
import math
import os
import re
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts"))

A = 9.5e-3  # hole radius [m]
C, TAN_PHI = 3.5e6, 0.39
RING = 0.5e-3


def mohr(c, tan_phi):
    s = tan_phi / math.sqrt(1 + tan_phi * tan_phi)
    N = (1 + s) / (1 - s)
    return N, 2 * c * math.sqrt(1 - s * s) / (1 - s)


def plastic_radius(p0, c_r, pi=0.0):
    """Brown et al. (1983), Mohr-Coulomb peak (C, TAN_PHI), residual (c_r, TAN_PHI)."""
    N, sc = mohr(C, TAN_PHI)
    sre = (2 * p0 - sc) / (N + 1)
    if pi >= sre:
        return A
    Nr, scr = mohr(c_r, TAN_PHI)
    k = scr / (Nr - 1)
    if pi + k <= 0:
        return math.inf
    return A * ((sre + k) / (pi + k)) ** (1 / (Nr - 1))


def residual_cohesion_for(p0, radius):
    """The c_r whose failed zone ends at `radius` (bisection: R falls as c_r grows)."""
    if radius <= A or plastic_radius(p0, 1e9) > radius:
        return None
    lo, hi = 0.0, 1e9
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if plastic_radius(p0, mid) > radius:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def snapshot_times(xmf):
    return [float(t) for t in re.findall(r'<Time Value="([^"]+)"', open(xmf).read())]


def confinement_at(solids, t):
    ts, ps = solids
    i = np.searchsorted(ts, t, side="right") - 1
    return ps[max(i, 0)]


def measure(out, levels):
    h5 = h5py.File(os.path.join(out, "series.h5"), "r")
    cells = h5["topology/cells"][:]
    xy = h5["geometry/vertices"][:]
    centre = xy[cells].mean(axis=1)
    r = np.hypot(centre[:, 0], centre[:, 1])
    times = snapshot_times(os.path.join(out, "series.xmf"))
    steps = sorted(h5["steps"].keys(), key=int)
    with open(os.path.join(out, "solids.csv")) as f:
        rows = list(csv.DictReader(f))
    solids = (np.array([float(x["t_s"]) for x in rows]), np.array([float(x["confinement_Pa"]) for x in rows]))
    rings = np.arange(A, r.max() + RING, RING)
    result = []
    for level in levels:
        pick = None
        for k, t in zip(steps, times):
            if confinement_at(solids, t) >= level * (1 - 1e-9):
                pick = (k, t)
                break
        if pick is None:
            continue
        g = h5["steps"][pick[0]]["cell_fields"]
        damage, broken, removed = g["damage"][:], g["broken"][:], g["removed"][:]
        failed = (damage > 0) | (removed > 0)
        gone = (broken > 0) | (removed > 0)
        r_failed = A
        for lo in rings:
            inside = (r >= lo) & (r < lo + RING)
            if inside.sum() == 0:
                continue
            if failed[inside].mean() < 0.5:
                break
            r_failed = lo + RING
        result.append({
            "run": os.path.basename(os.path.normpath(out)), "level_MPa": level / 1e6, "t_s": pick[1],
            "confinement_MPa": confinement_at(solids, pick[1]) / 1e6,
            "r_failed_mm": r_failed * 1e3,
            "r_broken_mm": (r[gone].max() if gone.any() else A) * 1e3,
            "r_damaged_mm": (r[failed].max() if failed.any() else A) * 1e3,
            "failed_elements": int(failed.sum()), "broken_elements": int(gone.sum()),
        })
    return result


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--levels", default="6,8,10,11.5", help="confinements [MPa]")
    ap.add_argument("--csv")
    ap.add_argument("--plot")
    a = ap.parse_args()
    levels = [float(x) * 1e6 for x in a.levels.split(",")]
    N, sc = mohr(C, TAN_PHI)
    print(f"peak: UCS {sc / 1e6:.3f} MPa, N {N:.4f}; the wall of the infinite medium fails at p0 = {sc / 2e6:.3f} MPa; "
          f"residual c_r = 0: failed zone unbounded above it (Brown et al. 1983)")
    rows = []
    for out in a.runs:
        rows += measure(out, levels)
    print("| run | confinement [MPa] | r_failed [mm] (R/a) | r_broken [mm] | r_damaged [mm] | failed / broken elements | "
          "Brown, c_r = 0 | c_r bounding R at r_failed [MPa] |")
    print("|---|---|---|---|---|---|---|---|")
    for x in rows:
        p0 = x["confinement_MPa"] * 1e6
        R0 = plastic_radius(p0, 0.0)
        cr = residual_cohesion_for(p0, x["r_failed_mm"] * 1e-3)
        x["brown_R_cr0_mm"] = R0 * 1e3
        x["cr_MPa"] = cr / 1e6 if cr is not None else None
        print(f"| {x['run']} | {x['confinement_MPa']:.3f} | {x['r_failed_mm']:.2f} ({x['r_failed_mm'] / (A * 1e3):.3f}) | "
              f"{x['r_broken_mm']:.2f} | {x['r_damaged_mm']:.2f} | {x['failed_elements']} / {x['broken_elements']} | "
              f"{'unbounded' if math.isinf(R0) else f'{R0 * 1e3:.2f} mm'} | "
              f"{'–' if cr is None else f'{cr / 1e6:.3f}'} |")
    if a.csv and rows:
        with open(a.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
        print(f"wrote {a.csv}")
    if a.plot and rows:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from plotsave import save_png
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for i, run in enumerate(sorted({x["run"] for x in rows})):
            mine = [x for x in rows if x["run"] == run]
            p = [x["confinement_MPa"] for x in mine]
            ax.plot(p, [x["r_failed_mm"] / (A * 1e3) for x in mine], "o-", color=f"C{i}", label=f"{run}: r_failed")
            ax.plot(p, [x["r_broken_mm"] / (A * 1e3) for x in mine], "s--", color=f"C{i}", alpha=0.6, label=f"{run}: r_broken")
        ps = np.linspace(sc / 2 * 1.0001, max(x["confinement_MPa"] for x in rows) * 1e6, 100)
        for cr in (0.1e6, 0.3e6, 1.0e6):
            curve = [min(plastic_radius(p, cr) / A, 5.0) for p in ps]
            ax.plot(ps / 1e6, curve, ":", color="k", lw=1)
            end = next((i for i, y in enumerate(curve) if y >= 5.0), len(ps) - 1)  # where it leaves the plot
            ax.annotate(f"Brown, c_r {cr / 1e6:g} MPa", (ps[end] / 1e6, curve[end]), fontsize=7, ha="right", va="bottom")
        ax.axvline(sc / 2e6, color="grey", lw=0.8)
        ax.set_ylim(0.9, 5.2)
        ax.set_xlabel("confinement p0 [MPa]")
        ax.set_ylabel("radius / hole radius")
        ax.set_title("failed zone: FDEM against Brown et al. (1983) (c_r = 0: unbounded)")
        ax.legend(fontsize=7)
        save_png(fig, os.path.dirname(os.path.abspath(a.plot)), os.path.basename(a.plot), 120)


if __name__ == "__main__":
    main()
