#!/usr/bin/env python3
"""The fracture pattern of an FDEM run: joint damage per element on the deformed FDEM mesh (the
last snapshot of series.h5 unless --step is given), removed elements greyed, the removal circle
drawn if summary.json names one.

Usage: python3 scripts/plot_fracture.py OUTPUT_DIR [--step K] [--zoom R_m] [--out FILE.png]
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.tri as mtri  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plotsave import save_png  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir")
    ap.add_argument("--step", type=int, default=-1, help="snapshot index (default: the last)")
    ap.add_argument("--zoom", type=float, default=0.0, help="half width of the view around the centre [m]")
    ap.add_argument("--out", default="", help="PNG path (default OUTPUT_DIR/fracture.png)")
    a = ap.parse_args()
    try:
        import h5py
    except ImportError:
        sys.exit("plot_fracture: needs h5py (apt install python3-h5py)")
    path = os.path.join(a.out_dir, "series.h5")
    if not os.path.isfile(path):
        sys.exit("plot_fracture: %s not found (an FDEM run with -output_series_every > 0 writes it)" % path)
    with h5py.File(path, "r") as f:
        steps = sorted(int(k) for k in f["steps"].keys())
        k = steps[a.step]
        xy = f["geometry/vertices"][()]
        cells = f["topology/cells"][()]
        g = f["steps/%d" % k]
        if "damage" not in g["cell_fields"]:
            sys.exit("plot_fracture: snapshot %d has no 'damage' field: not a fracture run (-fdem_joint_law)" % k)
        u = g["vertex_fields/displacement"][()][:, :2]
        damage = g["cell_fields/damage"][()]
        removed = g["cell_fields/removed"][()]
        broken = g["cell_fields/broken"][()]
    summary = {}
    sp = os.path.join(a.out_dir, "summary.json")
    if os.path.isfile(sp):
        with open(sp) as s:
            summary = json.load(s)
    fracture = summary.get("mechanics", {}).get("fracture", {})
    x = xy + u
    keep = removed < 0.5
    tri = mtri.Triangulation(x[:, 0], x[:, 1], cells[keep])
    fig, ax = plt.subplots(figsize=(7, 6))
    pc = ax.tripcolor(tri, facecolors=damage[keep], cmap="inferno_r", vmin=0, vmax=1, edgecolors="none")
    fig.colorbar(pc, ax=ax, label="joint damage D (max over the element's joints; 1 = broken)")
    if (~keep).any():
        ax.tripcolor(mtri.Triangulation(x[:, 0], x[:, 1], cells[~keep]), facecolors=0 * damage[~keep],
                     cmap="Greys", vmin=-1, vmax=1, alpha=0.4)
    d_r = fracture.get("removal_diameter_m", 0)
    if d_r:
        ax.add_patch(plt.Circle((0, 0), d_r / 2, fill=False, ls="--", color="tab:blue", label="removal circle d_r"))
        ax.legend(loc="upper right")
    if a.zoom > 0:
        ax.set_xlim(-a.zoom, a.zoom)
        ax.set_ylim(-a.zoom, a.zoom)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    title = "%s: fracture pattern, snapshot %d" % (summary.get("case", os.path.basename(a.out_dir.rstrip("/"))), k)
    if fracture:
        title += "\n%d joints broken, %d elements removed (solids %.3g %%)" % (
            fracture.get("broken_joints", 0), fracture.get("removed_elements", 0), fracture.get("solids_percent", 0))
        if fracture.get("final_confinement_Pa", 0) > 0:
            title += ", confinement %.3g MPa" % (fracture["final_confinement_Pa"] / 1e6)
        if "breakout_azimuth_deg" in fracture:
            title += "\nbreakout: azimuth %.1f deg (mod 180, from +x), spread %.1f deg" % (
                fracture["breakout_azimuth_deg"], fracture["breakout_spread_deg"])
    ax.set_title(title, fontsize=10)
    print("plot_fracture: snapshot %d, %d elements with damage > 0, %d next to a broken joint, %d removed"
          % (k, int((damage > 0).sum()), int((broken > 0).sum()), int((removed > 0).sum())))
    out = a.out if a.out else os.path.join(a.out_dir, "fracture.png")
    save_png(fig, os.path.dirname(os.path.abspath(out)), os.path.basename(out), 150)


if __name__ == "__main__":
    main()
