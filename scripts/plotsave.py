"""Shared by the plot scripts: write a matplotlib figure atomically (temporary file, rename).
In a breakout output folder the figure's name is added to the folder's manifest
(.breakout-manifest, see include/breakout/output_stage.hpp), so that the next run into that
folder knows the figure is breakout's and may replace it."""
import os

MANIFEST = ".breakout-manifest"


def save_png(fig, out, name, dpi):
    # Registered first: a save interrupted between the two steps leaves only files of a listed name.
    manifest = os.path.join(out, MANIFEST)
    if os.path.isfile(manifest):
        with open(manifest) as f:
            listed = set(line.strip() for line in f if not line.startswith("#"))
        if name not in listed:
            with open(manifest, "a") as f:
                f.write(name + "\n")
    tmp = os.path.join(out, "." + name + ".tmp")
    fig.tight_layout()
    fig.savefig(tmp, dpi=dpi, format="png")
    os.replace(tmp, os.path.join(out, name))
    print("plot: %s" % os.path.join(out, name))
