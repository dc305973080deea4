#!/usr/bin/python3
"""Map of the pore pressure and the permeability of a breakout run (fields.h5) as a PNG.

Usage: python3 scripts/plot_fields.py OUTPUT_DIR   -> OUTPUT_DIR/fields.png
Reads the layout documented in docs/darcy.md (/geometry/vertices, /topology/cells,
/vertex_fields/p, /cell_fields/permeability)."""
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plotsave import save_png  # noqa: E402
import matplotlib.tri as mtri  # noqa: E402
import numpy as np  # noqa: E402


def main(out):
    with h5py.File(os.path.join(out, "fields.h5"), "r") as f:
        xy = f["/geometry/vertices"][:]
        cells = f["/topology/cells"][:]
        p = f["/vertex_fields/p"][:].ravel()
        k = f["/cell_fields/permeability"][:].ravel()
    tri = mtri.Triangulation(xy[:, 0], xy[:, 1], cells)
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2))
    a = axes[0].tripcolor(tri, p / 1e6, shading="gouraud", cmap="viridis")
    axes[0].tricontour(tri, p / 1e6, levels=10, colors="w", linewidths=0.6)
    fig.colorbar(a, ax=axes[0], label="pore pressure p [MPa]")
    b = axes[1].tripcolor(tri, facecolors=np.log10(k), cmap="magma")
    fig.colorbar(b, ax=axes[1], label="log10 k [m^2]")
    for ax, t in zip(axes, ("pressure (isobars every 10 %)", "permeability per cell")):
        ax.set_aspect("equal")
        ax.set_title(t)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    fig.suptitle(os.path.basename(os.path.normpath(out)))
    save_png(fig, out, "fields.png", 110)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
