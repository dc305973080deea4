"""Shared by the plot scripts: write a matplotlib figure atomically (temporary file, rename)."""
import os


def save_png(fig, out, name, dpi):
    tmp = os.path.join(out, "." + name + ".tmp")
    fig.tight_layout()
    fig.savefig(tmp, dpi=dpi, format="png")
    os.replace(tmp, os.path.join(out, name))
    print("plot: %s" % os.path.join(out, name))
