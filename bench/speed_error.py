#!/usr/bin/python3
"""Speed against error for the poroelastic cylinder, case c (report 3.5, cases/poro-cylinder/c.yaml):
which method buys a given accuracy cheapest? Runs breakout over mesh refinements with
  * bonded FDEM (shared nodes, dynamic relaxation with local damping and the stop rule),
  * FDEM with intact joints everywhere (the report's fracture-capable mesh, its penalties),
  * static FE P1 and P2 (SNES, MUMPS),
and reads each run's summary.json: wall time of the mechanics stage, the relative L2 error of u and
the relative error of the hoop stress at the wall (from the wall's stretch, the same measure for
every method). Writes docs/benchmarks-mechanics.csv, docs/img/speed_error.png and the table in
docs/benchmarks.md between the mechanics markers.
Usage: python3 bench/speed_error.py build/breakout"""
import csv
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "scripts"))
from plotsave import save_png  # noqa: E402

exe = sys.argv[1] if len(sys.argv) > 1 else "build/breakout"
root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
case = os.path.join(root, "cases", "poro-cylinder", "c.yaml")
methods = {
    "FDEM bonded": (["-mech", "fdem", "-fdem_fracture_radius", "0"], [0.3, 0.15, 0.075, 0.0375, 0.01875]),
    "FDEM jointed (p_n 50E, p_t 500E)": (["-mech", "fdem", "-fdem_fracture_radius", "-1"], [0.3, 0.15, 0.075]),
    "FE P1": (["-mech", "fe", "-mech_fe_degree", "1"], [0.3, 0.15, 0.075, 0.0375, 0.01875]),
    "FE P2": (["-mech", "fe", "-mech_fe_degree", "2"], [0.3, 0.15, 0.075, 0.0375]),
}
rows = []
with tempfile.TemporaryDirectory() as tmp:
    for name, (args, sizes) in methods.items():
        for h in sizes:
            out = os.path.join(tmp, "run")
            cmd = [exe, "-options_file", case, "-mesh_h_well", str(h), "-mesh_h_outer", str(h), "-output_dir", out,
                   "-output_fields", "0", "-fdem_monitor_seconds", "0"] + args
            r = subprocess.run(cmd, capture_output=True, text=True)
            if r.returncode != 0:
                sys.exit("failed: %s\n%s" % (" ".join(cmd), r.stdout + r.stderr))
            s = json.load(open(os.path.join(out, "summary.json")))
            m, e = s["mechanics"], s["mechanics"]["errors"]
            rows.append({"method": name, "h_m": h, "cells": s["mesh"]["cells"],
                         "wall_s": s["wall_time_s"]["mechanics"],
                         "u_error": e["u_l2_relative_error"],
                         "wall_hoop_error": e["wall_hoop_stress_relative_error"],
                         "steps": m.get("steps", ""), "unknowns": m.get("unknowns", 2 * s["mesh"]["vertices"])})
            print("%-34s h %.5f: %6d cells, %8.3f s, u error %.3e, wall hoop error %.3e" % (
                name, h, rows[-1]["cells"], rows[-1]["wall_s"], rows[-1]["u_error"], rows[-1]["wall_hoop_error"]),
                flush=True)

with open(os.path.join(root, "docs", "benchmarks-mechanics.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
    w.writeheader()
    w.writerows(rows)

import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
for name in methods:
    pts = [r for r in rows if r["method"] == name]
    for a, key, label in ((ax[0], "u_error", "relative L2 error of u"),
                          (ax[1], "wall_hoop_error", "relative error of the hoop stress at the wall")):
        a.loglog([p["wall_s"] for p in pts], [p[key] for p in pts], "o-", label=name)
        a.set_xlabel("wall time of the mechanics [s], one core")
        a.set_ylabel(label)
        a.grid(True, which="both", alpha=0.3)
ax[0].legend(fontsize=8)
fig.suptitle("Poroelastic cylinder, case c (report 3.5): accuracy against cost")
fig.tight_layout()
save_png(fig, os.path.join(root, "docs", "img"), "speed_error.png", 120)

table = ["| method | h [m] | cells | wall [s] | u error | wall hoop error | FDEM steps |", "|---|---|---|---|---|---|---|"]
for r in rows:
    table.append("| %s | %g | %d | %.3g | %.2e | %.2e | %s |" % (r["method"], r["h_m"], r["cells"], r["wall_s"],
                                                           r["u_error"], r["wall_hoop_error"], r["steps"]))
doc = os.path.join(root, "docs", "benchmarks.md")
text = open(doc).read()
begin, end = "<!-- mechanics speed-error begin -->", "<!-- mechanics speed-error end -->"
block = begin + "\n" + "\n".join(table) + "\n" + end
if begin in text:
    text = text[:text.index(begin)] + block + text[text.index(end) + len(end):]
else:
    text += ("\n## Mechanics: accuracy against cost (case c)\n\n`python3 bench/speed_error.py build/breakout` "
             "(also run by the `bench` target) runs `cases/poro-cylinder/c.yaml` over refinements with each method "
             "and writes this table, `docs/benchmarks-mechanics.csv` and `docs/img/speed_error.png`.\n\n"
             "![speed against error](img/speed_error.png)\n\n" + block + "\n")
open(doc, "w").write(text)
