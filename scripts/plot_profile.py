#!/usr/bin/python3
"""Plot a breakout radial profile (profile.csv) against the Thiem solution.

Usage: python3 scripts/plot_profile.py OUTPUT_DIR   -> writes OUTPUT_DIR/profile.png

Thiem (report eq. 1.2.1.10): p(r) = P_o - (P_o - P_w) ln(r/R_o) / ln(R_w/R_o). For a
heterogeneous permeability the curve is the homogeneous reference, not an exact solution.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plotsave import save_png  # noqa: E402


def main(out):
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    rows = list(csv.DictReader(open(os.path.join(out, "profile.csv"))))
    r = [float(x["r"]) for x in rows]
    p = [float(x["p"]) for x in rows]
    d, m = s["darcy"], s["mesh"]
    Pw, Po, Rw = d["P_w_Pa"], d["P_o_Pa"], m["R_w_m"]
    Ro = r[-1] if m["geometry"] not in ("disc", "quarter_disc") else m["R_o_m"]
    rr = [Rw + (Ro - Rw) * i / 400 for i in range(401)]
    thiem = [Po - (Po - Pw) * math.log(x / Ro) / math.log(Rw / Ro) for x in rr]
    exact = "thiem" in s
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(7, 7), sharex=True, gridspec_kw={"height_ratios": [3, 1.3]})
    ax.plot(rr, [t / 1e6 for t in thiem], "k-", lw=1.2, label="Thiem" + ("" if exact else " (homogeneous reference)"))
    ax.plot(r, [x / 1e6 for x in p], "o", ms=3.5, mfc="none", color="tab:blue",
            label="breakout P%d (%d cells)" % (d["degree"], m["cells"]))
    ax.set_ylabel("pore pressure p [MPa]")
    title = "case '%s': %s, k %s" % (s["case"], m["geometry"], d["permeability"])
    if exact:
        title += "\nrelative L2 error %.2e, flow-rate error %.2e" % (
            s["thiem"]["l2_relative_error"], s["thiem"]["flow_rate_relative_error"])
    ax.set_title(title, fontsize=10)
    ax.legend()
    ax.grid(alpha=0.3)
    diff = [pi - (Po - (Po - Pw) * math.log(ri / Ro) / math.log(Rw / Ro)) for ri, pi in zip(r, p)]
    ax2.plot(r, [x / abs(Po - Pw) for x in diff], ".-", color="tab:red", ms=3)
    ax2.set_ylabel("(p - Thiem) / (P_o - P_w)")
    ax2.set_xlabel("r [m]  (ray at %s deg)" % s["options"].get("output_profile_angle", "0"))
    ax2.grid(alpha=0.3)
    save_png(fig, out, "profile.png", 120)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
