#!/usr/bin/env python3
"""Two-way coupled FDEM runs side by side: for each run (a row), the pore pressure, the
permeability and the joint damage of its last snapshot (series.h5, FDEM mesh, deformed), removed
elements left out, the breakout azimuth of summary.json in the title.

Usage: python3 scripts/plot_coupling.py OUT.png RUN_DIR [RUN_DIR ...] [--zoom R_m]
(runs of -couple_flow darcy or darcy_tight, which write the 'permeability' cell field)."""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.tri as mtri  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plotsave import save_png  # noqa: E402


def last_snapshot(run):
    import h5py
    path = os.path.join(run, "series.h5")
    if not os.path.isfile(path):
        sys.exit("plot_coupling: %s not found (an FDEM run writes it unless -output_series_every is negative)" % path)
    with h5py.File(path, "r") as f:
        k = max(int(s) for s in f["steps"].keys())
        g = f["steps/%d" % k]
        cf = g["cell_fields"]
        for name in ("damage", "permeability", "p_cell"):
            if name not in cf:
                sys.exit("plot_coupling: %s: the last snapshot has no '%s' field (a -couple_flow darcy run with "
                         "-fdem_joint_law munjiza-mixed writes it)" % (path, name))
        return dict(xy=f["geometry/vertices"][()] + g["vertex_fields/displacement"][()][:, :2],
                    cells=f["topology/cells"][()], damage=cf["damage"][()], k=cf["permeability"][()],
                    p=cf["p_cell"][()], removed=cf["removed"][()])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("png")
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--zoom", type=float, default=0.025, help="half width of the view [m]")
    a = ap.parse_args()
    try:
        import h5py  # noqa: F401
    except ImportError:
        sys.exit("plot_coupling: needs h5py (apt install python3-h5py)")
    snaps = [last_snapshot(r) for r in a.runs]
    pmax = max(s["p"].max() for s in snaps)
    kmin = min(np.log10(s["k"]).min() for s in snaps)
    kmax = max(np.log10(s["k"]).max() for s in snaps)
    fig, axes = plt.subplots(len(snaps), 3, figsize=(14, 4.3 * len(snaps)), squeeze=False)
    for row, (run, s) in enumerate(zip(a.runs, snaps)):
        keep = s["removed"] < 0.5
        tri = mtri.Triangulation(s["xy"][:, 0], s["xy"][:, 1], s["cells"][keep])
        summary = {}
        sp = os.path.join(run, "summary.json")
        if os.path.isfile(sp):
            with open(sp) as f:
                summary = json.load(f)
        mech = summary.get("mechanics", {})
        fr = mech.get("fracture", {})
        name = summary.get("case", os.path.basename(run.rstrip("/")))
        panels = [(s["p"][keep] / 1e6, "viridis", 0, pmax / 1e6, "pore pressure p [MPa]"),
                  (np.log10(s["k"][keep]), "magma", kmin, kmax, "log10 permeability [m^2] (largest eigenvalue)"),
                  (s["damage"][keep], "inferno_r", 0, 1, "joint damage D (1 = broken)")]
        for col, (values, cmap, lo, hi, label) in enumerate(panels):
            ax = axes[row][col]
            pc = ax.tripcolor(tri, facecolors=values, cmap=cmap, vmin=lo, vmax=hi, edgecolors="none")
            fig.colorbar(pc, ax=ax, label=label, shrink=0.85)
            ax.set_xlim(-a.zoom, a.zoom)
            ax.set_ylim(-a.zoom, a.zoom)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
        title = name
        if "onset_confinement_Pa" in fr:
            title += ": onset %.3g MPa" % (fr["onset_confinement_Pa"] / 1e6)
        if fr:
            title += ", %d joints broken, solids %.3g %%" % (fr.get("broken_joints", 0), fr.get("solids_percent", 0))
        if "breakout_azimuth_deg" in fr:
            title += ", breakout azimuth %.0f deg" % fr["breakout_azimuth_deg"]
        axes[row][0].set_title(title, fontsize=10, loc="left")
    save_png(fig, os.path.dirname(os.path.abspath(a.png)), os.path.basename(a.png), 110)


if __name__ == "__main__":
    main()
