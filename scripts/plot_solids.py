#!/usr/bin/python3
"""Cumulative solids production of a TWC run against the confinement, beside the laboratory tests.

Usage: python3 scripts/plot_solids.py OUTPUT_DIR [--lab cases/twc/lab.csv] [--out OUTPUT_DIR/solids.png]
                                     [--members MEMBER_DIR ...]

Reads OUTPUT_DIR/solids.csv (columns, by name: t_s, confinement_Pa, removed_elements,
removed_area_m2, solids_percent, broken_joints; more may follow), OUTPUT_DIR/summary.json if it
exists (onset_confinement_Pa, collapse_confinement_Pa, solids_percent; looked up at the top level,
then one level down), and the laboratory table (cases/twc/lab.csv, documented in its header and in
docs/twc-lab.md). Simulated solids are removed area / intact area (report 5.2.4); the laboratory
ones are produced mass / dry mass (report 4.5.3). Prints the simulated onset (first removal) and
collapse beside the laboratory ranges. Exits non-zero if a file or a column is missing.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plotsave import save_png  # noqa: E402

SIM_COLUMNS = ("t_s", "confinement_Pa", "removed_elements", "removed_area_m2", "solids_percent", "broken_joints")
LAB_COLUMNS = ("record", "sample", "onset_Pa", "failure_Pa", "confinement_Pa", "cumulative_percent")
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def fail(msg):
    sys.exit("plot_solids: error: " + msg)


def read_table(path, required, what):
    """Rows of a CSV (lines starting with '#' skipped) as dicts; every required column must exist."""
    if not os.path.isfile(path):
        fail("%s file not found: %s" % (what, path))
    with open(path, newline="") as f:
        rows = list(csv.DictReader(line for line in f if not line.lstrip().startswith("#")))
        f.seek(0)
        header = next(csv.reader(line for line in f if not line.lstrip().startswith("#")), [])
    missing = [c for c in required if c not in header]
    if missing:
        fail("%s %s lacks column(s) %s (has: %s)" % (what, path, ", ".join(missing), ", ".join(header) or "no header"))
    return rows


def num(row, col, path, lineno, empty_ok=False):
    v = (row.get(col) or "").strip()
    if v == "":
        if empty_ok:
            return None
        fail("%s: data row %d: column %s is empty" % (path, lineno, col))
    try:
        return float(v)
    except ValueError:
        fail("%s: data row %d: column %s is not a number: %r" % (path, lineno, col, v))


def find_key(d, key):
    """d[key] at the top level, else in the first nested dict (at any depth) that has it; None if absent."""
    if key in d:
        return d[key]
    for v in d.values():
        if isinstance(v, dict):
            found = find_key(v, key)
            if found is not None:
                return found
    return None


def mpa(x):
    return "—" if x is None else "%.3f MPa" % (x / 1e6)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("output_dir")
    ap.add_argument("--lab", default=os.path.join(REPO, "cases", "twc", "lab.csv"))
    ap.add_argument("--out", default=None, help="PNG path (default OUTPUT_DIR/solids.png)")
    ap.add_argument("--members", nargs="*", default=[],
                    help="output folders of other ensemble members of the same case (-fdem_perturb_seed): drawn as "
                         "thin lines with the band they span, and the onset's mean and spread")
    a = ap.parse_args()
    out = a.output_dir
    if not os.path.isdir(out):
        fail("output directory not found: %s" % out)
    png = a.out or os.path.join(out, "solids.png")

    # simulation
    sim_path = os.path.join(out, "solids.csv")
    rows = read_table(sim_path, SIM_COLUMNS, "simulation")
    if not rows:
        fail("%s has a header but no data rows" % sim_path)
    t = [num(r, "t_s", sim_path, i + 1) for i, r in enumerate(rows)]
    conf = [num(r, "confinement_Pa", sim_path, i + 1) for i, r in enumerate(rows)]
    removed = [num(r, "removed_elements", sim_path, i + 1) for i, r in enumerate(rows)]
    solids = [num(r, "solids_percent", sim_path, i + 1) for i, r in enumerate(rows)]
    joints = [num(r, "broken_joints", sim_path, i + 1) for i, r in enumerate(rows)]
    first = next((i for i, n in enumerate(removed) if n > 0), None)
    onset_csv = conf[first] if first is not None else None

    summary, summary_path = {}, os.path.join(out, "summary.json")
    if os.path.isfile(summary_path):
        try:
            with open(summary_path) as f:
                summary = json.load(f)
        except ValueError as e:
            fail("%s is not valid JSON: %s" % (summary_path, e))
    onset_sum = find_key(summary, "onset_confinement_Pa")
    collapse = find_key(summary, "collapse_confinement_Pa")
    solids_sum = find_key(summary, "solids_percent")
    case = summary.get("case") or os.path.basename(os.path.normpath(out))

    # laboratory
    lab_rows = read_table(a.lab, LAB_COLUMNS, "laboratory")
    samples, cumulative = [], {}
    for i, r in enumerate(lab_rows):
        kind = (r["record"] or "").strip()
        if kind == "sample":
            on = num(r, "onset_Pa", a.lab, i + 1, empty_ok=True)
            fa = num(r, "failure_Pa", a.lab, i + 1, empty_ok=True)
            if on is not None or fa is not None:
                dp = num(r, "differential_pressure_Pa", a.lab, i + 1, empty_ok=True) \
                    if "differential_pressure_Pa" in r else None
                samples.append((r["sample"], on, fa, dp))
        elif kind == "cumulative":
            c = num(r, "confinement_Pa", a.lab, i + 1)
            p = num(r, "cumulative_percent", a.lab, i + 1)
            cumulative.setdefault(r["sample"], []).append((c, p))
    if not samples:
        fail("%s has no sample with an onset or failure confinement" % a.lab)

    # report
    ons = [s[1] for s in samples if s[1] is not None]
    fas = [s[2] for s in samples if s[2] is not None]
    print("case '%s'  (%s, %d rows, t up to %.4g s)" % (case, sim_path, len(rows), t[-1]))
    if first is None:
        print("  simulated onset   : no element removed (max confinement %s)" % mpa(max(conf)))
    else:
        print("  simulated onset   : %s  (first removal, t = %.4g s, %d broken joints)" % (
            mpa(onset_csv), t[first], joints[first]))
    if onset_sum is not None:
        print("  summary onset     : %s%s" % (mpa(onset_sum), "" if onset_csv is None or
              math.isclose(onset_sum, onset_csv, rel_tol=1e-6) else "  (differs from solids.csv!)"))
    print("  simulated collapse: %s" % (mpa(collapse) if collapse is not None else
                                        "— (collapse_confinement_Pa absent or null in summary.json)"))
    print("  simulated solids  : %.4g %% at the end of solids.csv%s" % (
        solids[-1], "" if solids_sum is None else ", %.4g %% in summary.json" % solids_sum))
    print("  lab onset range   : %s – %s  (%d samples)" % (mpa(min(ons)), mpa(max(ons)), len(ons)))
    print("  lab collapse range: %s – %s  (%d samples)" % (mpa(min(fas)), mpa(max(fas)), len(fas)))
    for name, on, fa, dp in samples:
        print("    sample %-3s onset %-12s collapse %-12s P_b %s" % (name, mpa(on), mpa(fa), mpa(dp)))

    # plot: top, the cumulative curves; bottom, one bar per sample from onset to collapse
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"][1:]
    fig, (ax, axl) = plt.subplots(2, 1, figsize=(8, 7), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 0.22 * (len(samples) + 1) + 0.3]})
    ax.plot([c / 1e6 for c in conf], solids, "-", color="k", lw=1.5, label="simulation (removed area / intact area)")
    for k, (name, on, fa, dp) in enumerate(samples):
        col = colours[k % len(colours)]
        if on is not None:
            ax.axvline(on / 1e6, color=col, ls="--", lw=1,
                       label="lab sample %s: onset (dashed), collapse (dotted)" % name)
        if fa is not None:
            ax.axvline(fa / 1e6, color=col, ls=":", lw=1.4, label=None if on is not None else
                       "lab sample %s: collapse (dotted)" % name)
        if name in cumulative:
            pts = sorted(cumulative[name])
            ax.plot([c / 1e6 for c, _ in pts], [p for _, p in pts], "o", color=col, ms=5,
                    label="lab sample %s (mass / dry mass)" % name)
    members_top = 0.0
    if a.members:
        # The ensemble: each member's curve, and the band between the least and the most produced at
        # every confinement (a member's solids at c: the most it had produced up to c).
        curves = [(conf, solids)]
        onsets = [onset_csv] if onset_csv is not None else []
        for m in a.members:
            mp = os.path.join(m, "solids.csv")
            mr = read_table(mp, SIM_COLUMNS, "ensemble member")
            mc = [num(r, "confinement_Pa", mp, i + 1) for i, r in enumerate(mr)]
            ms = [num(r, "solids_percent", mp, i + 1) for i, r in enumerate(mr)]
            me = [num(r, "removed_elements", mp, i + 1) for i, r in enumerate(mr)]
            curves.append((mc, ms))
            members_top = max([members_top] + [x for x in ms if not math.isnan(x)])
            k = next((i for i, n in enumerate(me) if n > 0), None)
            if k is not None:
                onsets.append(mc[k])
            ax.plot([c / 1e6 for c in mc], ms, "-", color="0.55", lw=0.8)
        hi_c = max(max(c) for c, _ in curves)
        grid = [hi_c * i / 400 for i in range(401)]

        def at(c_list, s_list, c):
            best = 0.0
            for ci, si in zip(c_list, s_list):
                if ci <= c:
                    best = max(best, si)
            return best
        lo = [min(at(c, s_, g) for c, s_ in curves) for g in grid]
        hi = [max(at(c, s_, g) for c, s_ in curves) for g in grid]
        ax.fill_between([g / 1e6 for g in grid], lo, hi, color="0.8", alpha=0.6,
                        label="ensemble of %d members: the band they span" % len(curves))
        if onsets:
            mean = sum(onsets) / len(onsets)
            sd = math.sqrt(sum((x - mean) ** 2 for x in onsets) / (len(onsets) - 1)) if len(onsets) > 1 else 0.0
            print("  ensemble onset    : %s mean, sd %s (%d of %d members produced)" % (
                mpa(mean), mpa(sd), len(onsets), len(curves)))
    if onset_csv is not None:
        ax.plot(onset_csv / 1e6, solids[first], "v", color="k", ms=7, label="simulated onset (first removal)")
    if collapse is not None:
        ax.axvline(collapse / 1e6, color="k", ls="-.", lw=1, label="simulated collapse")
    ax.set_ylabel("cumulative solids [%]")
    top = max([x for x in solids if not math.isnan(x)] + [p for v in cumulative.values() for _, p in v] + [members_top])
    ax.set_ylim(0, 1.6 * top if top > 0 else 1.0)  # headroom for the legend
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    title = "case '%s': TWC (report 5.2), cumulative solids against confinement" % case
    if first is not None:
        title += "\nsimulated onset %.2f MPa" % (onset_csv / 1e6)
        title += ", collapse %.2f MPa" % (collapse / 1e6) if collapse is not None else ""
    title += "; lab onset %.2f–%.2f MPa, collapse %.2f–%.2f MPa" % (
        min(ons) / 1e6, max(ons) / 1e6, min(fas) / 1e6, max(fas) / 1e6)
    ax.set_title(title, fontsize=9)

    labels = []
    for k, (name, on, fa, dp) in enumerate(samples):
        col, y = colours[k % len(colours)], k
        if on is not None and fa is not None:
            axl.plot([on / 1e6, fa / 1e6], [y, y], "-", color=col, lw=5, alpha=0.4, solid_capstyle="butt")
        if on is not None:
            axl.plot(on / 1e6, y, ">", color=col, ms=7)
        if fa is not None:
            axl.plot(fa / 1e6, y, "X", color=col, ms=8)
        labels.append("sample %s" % name + ("" if dp is None else "\nP_b %.3g MPa" % (dp / 1e6)))
    y = len(samples)
    if onset_csv is not None:
        axl.plot(onset_csv / 1e6, y, ">", color="k", ms=7)
    if collapse is not None:
        axl.plot(collapse / 1e6, y, "X", color="k", ms=8)
    if onset_csv is not None and collapse is not None:
        axl.plot([onset_csv / 1e6, collapse / 1e6], [y, y], "-", color="k", lw=5, alpha=0.3, solid_capstyle="butt")
    labels.append("simulation")
    axl.plot([], [], ">", color="gray", label="onset of solids")
    axl.plot([], [], "X", color="gray", label="failure / collapse")
    axl.set_yticks(range(len(labels)))
    axl.set_yticklabels(labels, fontsize=7)
    axl.set_ylim(-0.6, len(labels) - 0.4)
    axl.invert_yaxis()
    axl.grid(alpha=0.3, axis="x")
    axl.legend(fontsize=7, loc="lower right")
    axl.set_xlabel("hydrostatic confinement [MPa]")
    axl.set_xlim(left=0)

    d = os.path.dirname(os.path.abspath(png))
    if not os.path.isdir(d):
        fail("directory for --out not found: %s" % d)
    save_png(fig, d, os.path.basename(png), 120)


if __name__ == "__main__":
    main()
