#!/usr/bin/python3
"""The TWC's solids prediction on a mesh sequence, with ensembles: onset, first damage, production
and collapse per mesh size and fracture-zone variant, their means and Student-t 95 % intervals,
the wall time of each run, and a figure (solids against confinement, every member a line; the
onset's interval against the element size).

  python3 bench/twc_sequence.py --root /tmp/seq --run --jobs 2 --sizes 3e-3,2e-3,1.5e-3 --seeds 0-2 --variants growth
  python3 bench/twc_sequence.py --root /tmp/seq --csv docs/twc-sequence.csv --plot docs/img/twc-sequence.png \
      --speed-plot docs/img/twc-speed-error.png

Run folders are ROOT/<variant>-<h in mm>-<seed> (cases/twc/twc.yaml with -mesh_h_well h); one
whose summary.json exists is not run again, so an interrupted sequence resumes and seeds can be
added later. Folders made by hand under the same names are read as well. Variants:
  growth  -fdem_zone_growth 0.3 -fdem_fracture_radius 0 (the zone grows with the failure), with the
          report's removal circle (-fdem_produced circle -fdem_removal_diameter 16e-3)
  whole   -fdem_fracture_radius -1 (every element jointed from the start), the circle
  fixed   the earlier versions' fixed 25 mm zone, the circle
  transport  growth, with -fdem_produced transport (a fragment is produced once half of its area is
          in the hole; no removal circle)
The table's last columns: the first loose fragment in the hole (the transport onset, measured in
every run that has the census) and the fragments produced.
"""
import argparse
import csv
import json
import math
import os
import re
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "scripts"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stagger_ensemble import seeds_from, t_quantile_975  # noqa: E402

CIRCLE = ["-fdem_produced", "circle", "-fdem_removal_diameter", "16e-3"]  # the report's removal circle
VARIANTS = {
    "growth": ["-fdem_zone_growth", "0.3", "-fdem_fracture_radius", "0"] + CIRCLE,
    "whole": ["-fdem_fracture_radius", "-1"] + CIRCLE,
    "fixed": ["-fdem_zone_growth", "0", "-fdem_fracture_radius", "25e-3"] + CIRCLE,
    # the growing zone, with the transport definition of produced (physics/fdem/fragments.hpp)
    "transport": ["-fdem_zone_growth", "0.3", "-fdem_fracture_radius", "0", "-fdem_produced", "transport"],
}
STAGE_MAX = 11.5e6
# --thresholds: the produced shares [%] at which the onset is also read (solids@P)
THRESHOLDS = []
LABELS = {"growth": "removal circle (growing zone)", "transport": "transport (growing zone)", "whole": "circle, whole disc",
          "fixed": "circle, fixed 25 mm zone"}


def t975(df):
    """Student's t 0.975 quantile: the exact values for df <= 10 (the expansion is poor below 3)."""
    table = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262, 10: 2.228}
    return table.get(df) or t_quantile_975(df)


def folder(root, variant, h, seed):
    return os.path.join(root, f"{variant}-{h * 1e3:g}mm-{seed}")


def run_one(exe, root, variant, h, seed, extra=()):
    out = folder(root, variant, h, seed)
    if os.path.exists(os.path.join(out, "summary.json")):
        return out, 0.0
    cmd = [exe, "-options_file", os.path.join(REPO, "cases", "twc", "twc.yaml"), "-mesh_h_well", str(h),
           "-output_dir", out, "-output_series_every", "0", "-quiet"] + VARIANTS[variant] + list(extra)
    if seed > 0:
        cmd += ["-fdem_perturb_seed", str(seed)]
    t0 = time.time()
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), (r.stdout + r.stderr)[-3000:]))
    return out, time.time() - t0


def read(out):
    s = json.load(open(os.path.join(out, "summary.json")))
    f = s.get("mechanics", {}).get("fracture", {})
    m = s.get("mechanics", {})
    wall = None
    wt = s.get("wall_time_s", {})
    if isinstance(wt, dict):
        wall = wt.get("total")
    curve = []
    first_loose = f.get("first_loose_confinement_Pa")
    path = os.path.join(out, "solids.csv")
    if os.path.exists(path):
        with open(path) as fh:
            for row in csv.DictReader(fh):
                curve.append((float(row["confinement_Pa"]), float(row["solids_percent"])))
                # runs before summary.json kept it: the first row with a loose or produced fragment
                if first_loose is None and "loose_fragments" in row and (
                        int(row["loose_fragments"]) > 0 or int(row.get("produced_fragments") or 0) > 0):
                    first_loose = float(row["confinement_Pa"])
    return {
        "onset": f.get("onset_confinement_Pa"),
        "in_hole": f.get("first_in_hole_confinement_Pa"),
        "fragments": f.get("fragments_produced"),
        "loose": f.get("loose_fragments"),
        "first_damage": f.get("first_damage_load_factor"),
        "first_break": f.get("first_break_load_factor"),
        "first_loose": first_loose,
        "solids": f.get("solids_percent"),
        "collapse": f.get("collapse_confinement_Pa"),
        "triangles": s.get("mesh", {}).get("cells"),
        "steps": m.get("steps"),
        "wall": wall,
        "curve": curve,
        "solids_at": {p: next((c for c, v in curve if v >= p), None) for p in THRESHOLDS},
        "stopped_at_solids": f.get("stopped_at_solids"),
        "end_confinement": f.get("final_confinement_Pa"),
    }


def censored(m, key):
    """True if the member ended (the ramp's end, 11.5 MPa in the case) before its solids reached the
    share of `key`: solids@P is then only known to lie above its last confinement (right-censored).
    Dropping such a member would bias the mean low."""
    return (key.startswith("solids@") and quantity(m, key) is None and m["end_confinement"] is not None and
            not m["stopped_at_solids"])  # (a member stopped at a smaller share is unknown there, not censored)


def ranked(m, key):
    """The value for a rank test: a censored member ranks above every member that reached the share
    (all members share the ramp's end, so ties at the top are the censoring)."""
    return math.inf if censored(m, key) else quantity(m, key)


def rank_test(a, b, limit=200000):
    """Two-sided permutation test of the rank sums (Mann-Whitney with mid-ranks for ties, exact over
    every split of the pooled members up to `limit` splits): the p-value that the two samples come
    from one distribution. Censored values (inf) tie with each other at the top."""
    import itertools
    a = [x for x in a if x is not None]
    b = [x for x in b if x is not None]
    if len(a) < 2 or len(b) < 2:
        return None
    pooled = sorted(a + b)
    rank = {}
    i = 0
    while i < len(pooled):
        j = i
        while j < len(pooled) and pooled[j] == pooled[i]:
            j += 1
        rank[pooled[i]] = 0.5 * (i + j + 1)
        i = j
    r = [rank[x] for x in a + b]
    na, n = len(a), len(a) + len(b)
    expected = na * (n + 1) / 2
    observed = abs(sum(r[:na]) - expected)
    if math.comb(n, na) > limit:
        return None
    hits = total = 0
    for idx in itertools.combinations(range(n), na):
        total += 1
        hits += abs(sum(r[k] for k in idx) - expected) >= observed - 1e-12
    return hits / total


def quantity(m, key):
    """A member's value of a quantity: a summary field, or solids@P (the confinement at which the
    solids produced first reached P % of the sample, read off solids.csv)."""
    if key.startswith("solids@"):
        return m["solids_at"].get(float(key[7:]))
    return m[key]


def quantity_label(key):
    return f"solids reach {key[7:]} %" if key.startswith("solids@") else {
        "first_damage": "first damage", "first_break": "first broken joint", "first_loose": "first fragment loose",
        "onset": "onset"}[key]


def threshold_keys():
    return [f"solids@{p:g}" for p in THRESHOLDS]


def pooled_columns(ms):
    """Per resolution: the mean and 95 % interval [MPa] of the first damage, the first broken joint,
    their paired gap (member by member), the first loose fragment (detachment) and the onset."""
    scale = {"damage": 1, "break": 1, "gap": 1, "loose": 1e-6, "onset": 1e-6}
    values = {"damage": [m["first_damage"] for m in ms], "break": [m["first_break"] for m in ms],
              "gap": [None if m["first_break"] is None or m["first_damage"] is None else m["first_break"] - m["first_damage"]
                      for m in ms],
              "loose": [m["first_loose"] for m in ms], "onset": [m["onset"] for m in ms]}
    out = {}
    for k, v in values.items():
        mean, sd, ci, _ = stats(v)
        out[k + "_mean"] = None if mean is None else mean * scale[k]
        out[k + "_ci95"] = None if ci is None else ci * scale[k]
        if k == "onset":
            out["onset_sd"] = None if sd is None else sd * scale[k]
    return out


def welch(a, b):
    """(mean(a) - mean(b)) / mean(b) in %, its 95 % half-interval (Welch-Satterthwaite), and the sizes."""
    a = [x for x in a if x is not None]
    b = [x for x in b if x is not None]
    if len(a) < 2 or len(b) < 2:
        return None
    ma, sa, _, na = stats(a)
    mb, sb, _, nb = stats(b)
    va, vb = sa * sa / na, sb * sb / nb
    df = (va + vb) ** 2 / (va * va / (na - 1) + vb * vb / (nb - 1))
    half = t975(max(1, int(df))) * math.sqrt(va + vb)
    return 100 * (ma - mb) / mb, 100 * half / mb, na, nb


def stats(values):
    v = [x for x in values if x is not None]
    if not v:
        return None, None, None, 0
    n = len(v)
    mean = sum(v) / n
    if n < 2:
        return mean, None, None, n
    sd = math.sqrt(sum((x - mean) ** 2 for x in v) / (n - 1))
    return mean, sd, t975(n - 1) * sd / math.sqrt(n), n


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", required=True)
    ap.add_argument("--exe", default=os.path.join(REPO, "build", "breakout"))
    ap.add_argument("--sizes", default="3e-3,2e-3,1.5e-3")
    ap.add_argument("--seeds", default="0")
    ap.add_argument("--variants", default="growth")
    ap.add_argument("--run", action="store_true", help="run the members that are missing")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--extra", default="", help="more options for every run, e.g. '-fdem_stop_at_onset' (use a root of "
                    "its own: the table reads every run under the root alike)")
    ap.add_argument("--pool", help="nominal sizes, e.g. 3e-3,2e-3: each run's mesh counts as a member of the nearest "
                    "within 6 %% (meshes of h (1 +- 3 %%) are realizations of one resolution: their spread is the "
                    "mesh's own randomness, which seeds of 1e-9 of an edge do not sample)")
    ap.add_argument("--compare", help="two nominal sizes, e.g. 2e-3,1.5e-3: the difference of their means (first "
                    "damage, first broken joint, detachment, onset) with its 95 %% interval")
    ap.add_argument("--paired", help="another root with runs of the same meshes (e.g. at half the ramp rate): the "
                    "member-by-member change of the onset, detachment and first break from this root to it, with its "
                    "95 %% interval (the mesh's own scatter cancels)")
    ap.add_argument("--extrapolate", help="nominal sizes, e.g. 2e-3,1.5e-3,1e-3: per variant and quantity, the weighted "
                    "least-squares fit of the ensemble means to a + b h (first-order convergence), with the limit a's "
                    "95 %% interval, the error of the finest mesh against it, and the misfit (chi^2 on n - 2 degrees of "
                    "freedom) that says whether first order describes the sequence")
    ap.add_argument("--zero-rate", help="two more roots, the same meshes at 1/2 and 1/4 of this root's ramp rate: per "
                    "member, the first-order limit at zero rate from the two slowest, y(0) = 2 y(1/4) - y(1/2), its "
                    "mean and 95 %% interval, and the ratio of the two halvings' changes (0.5 if the lag is first "
                    "order in the rate)")
    ap.add_argument("--thresholds", help="produced shares [%%], e.g. 0.05,0.1,0.2: the onset also read where the "
                    "solids first reach each (solids@P, from solids.csv; members need -fdem_stop_at_solids at least "
                    "the largest), in the tables, --compare, --paired and --extrapolate beside the first removal's")
    ap.add_argument("--members-csv", help="one row per member (folder, mesh, milestones, thresholds, wall time): the "
                    "ensemble's raw data, to pool with later members")
    ap.add_argument("--threshold-plot", help="with --thresholds: the onset by each definition (the first removal, "
                    "solids@P) against the element size, mean and 95 %% interval per resolution")
    ap.add_argument("--csv")
    ap.add_argument("--plot")
    ap.add_argument("--speed-plot", help="the onset (mean and 95 %% interval) against the wall time per mesh and variant")
    a = ap.parse_args()
    if a.thresholds:
        THRESHOLDS.extend(float(x) for x in a.thresholds.split(","))
    sizes = [float(x) for x in a.sizes.split(",")]
    variants = a.variants.split(",")
    if a.run:
        todo = [(v, h, s) for v in variants for h in sizes for s in seeds_from(a.seeds)]
        with ThreadPoolExecutor(a.jobs) as pool:
            for out, dt in pool.map(lambda t: run_one(a.exe, a.root, *t, extra=a.extra.split()), todo):
                if dt:
                    print(f"ran {out} in {dt:.0f} s", flush=True)
    # Every folder under the root with the naming rule.
    members = {}
    pattern = re.compile(r"^(growth|whole|fixed|transport)-([0-9.]+)mm-([0-9]+)$")
    for name in sorted(os.listdir(a.root)) if os.path.isdir(a.root) else []:
        mt = pattern.match(name)
        if mt and os.path.exists(os.path.join(a.root, name, "summary.json")):
            h = float(mt.group(2))
            if a.pool:
                nominal = min((float(x) * 1e3 for x in a.pool.split(",")), key=lambda n: abs(n - h))
                if abs(nominal - h) > 0.06 * nominal:
                    continue
                h = nominal
            m = read(os.path.join(a.root, name))
            m["folder"], m["h_run_mm"] = name, float(mt.group(2))
            members.setdefault((mt.group(1), h), []).append(m)
    if not members:
        sys.exit(f"no runs under {a.root}")
    rows = []
    print("| variant | h [mm] | members | first damage [MPa] | onset [MPa] (mean ± 95 %) | solids at the end [%] | "
          "collapsed | wall time [s] | first fragment in the hole [MPa] | fragments produced / loose at the end |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for (variant, h), ms in sorted(members.items(), key=lambda kv: (kv[0][0], -kv[0][1])):
        on = stats([m["onset"] for m in ms])
        fd = stats([m["first_damage"] for m in ms])
        wall = stats([m["wall"] for m in ms])
        collapsed = sum(m["collapse"] is not None for m in ms)
        solids = ", ".join(f"{m['solids']:.2f}" for m in ms if m["solids"] is not None)
        fmt = lambda s, scale=1e-6: ("–" if s[0] is None else f"{s[0] * scale:.3f}" + (f" ± {s[2] * scale:.3f}" if s[2] else ""))
        hole = stats([m["in_hole"] for m in ms])
        census = ", ".join("–" if m["fragments"] is None else f"{m['fragments']}/{m['loose']}" for m in ms)
        print(f"| {variant} | {h:g} | {len(ms)} | {fmt(fd, 1)} | {fmt(on)} | {solids} | {collapsed}/{len(ms)} | "
              f"{'–' if wall[0] is None else f'{wall[0]:.0f}'} | {fmt(hole)} | {census} |")
        rows.append({"variant": variant, "h_mm": h, "members": len(ms), "first_damage_MPa": fd[0], "onset_MPa_mean":
                     None if on[0] is None else on[0] / 1e6, "onset_MPa_ci95": None if on[2] is None else on[2] / 1e6,
                     "solids_end_percent": solids, "collapsed": collapsed, "wall_s_mean": wall[0],
                     "in_hole_MPa_mean": None if hole[0] is None else hole[0] / 1e6,
                     "in_hole_MPa_ci95": None if hole[2] is None else hole[2] / 1e6, "fragments_produced_loose": census,
                     **pooled_columns(ms)})
    print("\n| variant | h [mm] | members | first damage [MPa] | first broken joint [MPa] | break - damage (paired) [MPa] | "
          "first fragment loose [MPa] | onset [MPa] | onset sd [MPa] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        ci = lambda k: "–" if r[k + "_mean"] is None else f"{r[k + '_mean']:.3f}" + (
            f" ± {r[k + '_ci95']:.3f}" if r[k + "_ci95"] else "")
        print(f"| {r['variant']} | {r['h_mm']:g} | {r['members']} | {ci('damage')} | {ci('break')} | {ci('gap')} | "
              f"{ci('loose')} | {ci('onset')} | {r['onset_sd']:.3f} |" if r["onset_sd"] is not None else "")
    if a.compare:
        coarse, fine = (float(x) * 1e3 for x in a.compare.split(","))
        print(f"\n{coarse:g} mm against {fine:g} mm (Welch's difference of the means, 95 % interval, in % of the "
              f"{fine:g} mm mean):")
        for variant in sorted({v for v, _ in members}):
            A, B = members.get((variant, coarse)), members.get((variant, fine))
            if not A or not B:
                continue
            for key in ["first_damage", "first_break", "first_loose", "onset"] + threshold_keys():
                d = welch([quantity(m, key) for m in A], [quantity(m, key) for m in B])
                cens = sum(censored(m, key) for m in A), sum(censored(m, key) for m in B)
                p = rank_test([ranked(m, key) for m in A], [ranked(m, key) for m in B])
                extra = "" if p is None else f"; rank test p = {p:.2f}"
                if any(cens):
                    extra += f"; censored (never reached by the ramp's end, left out of the means): {cens[0]} and {cens[1]}"
                if d:
                    print(f"  {variant} {quantity_label(key)}: {d[0]:+.1f} % ± {d[1]:.1f} % ({d[2]} and {d[3]} members{extra})")
    limits = {}
    if a.extrapolate:
        limits = extrapolate(members, [float(x) * 1e3 for x in a.extrapolate.split(",")])
    if a.paired:
        pattern2 = re.compile(r"^(transport|growth|whole|fixed)-([0-9.]+)mm-([0-9]+)$")
        pairs = []
        for name in sorted(os.listdir(a.paired)):
            if pattern2.match(name) and all(os.path.exists(os.path.join(r, name, "summary.json")) for r in (a.root, a.paired)):
                pairs.append((name, read(os.path.join(a.root, name)), read(os.path.join(a.paired, name))))
        print(f"\npaired members ({len(pairs)}): {a.root} -> {a.paired}, change in % of the first")
        for key in ["onset", "first_loose", "first_break"] + threshold_keys():
            label = quantity_label(key)
            d = [100 * (quantity(q, key) - quantity(p, key)) / quantity(p, key) for _, p, q in pairs
                 if quantity(p, key) is not None and quantity(q, key) is not None]
            mean, sd, ci, n = stats(d)
            if n >= 2:
                print(f"  {label}: {mean:+.2f} % ± {ci:.2f} % (sd {sd:.2f} %, {n} pairs)")
    if a.zero_rate:
        half, quarter = a.zero_rate.split(",")
        names = [n for n in sorted(os.listdir(quarter)) if pattern.match(n) and
                 all(os.path.exists(os.path.join(r, n, "summary.json")) for r in (a.root, half, quarter))]
        trios = [(read(os.path.join(a.root, n)), read(os.path.join(half, n)), read(os.path.join(quarter, n))) for n in names]
        print(f"\nzero-rate limit ({len(trios)} members at 1, 1/2, 1/4 of the rate), MPa:")
        for key, label, scale in (("onset", "onset", 1e-6), ("first_loose", "first fragment loose", 1e-6),
                                  ("first_break", "first broken joint", 1.0)):
            t = [(f[key] * scale, h[key] * scale, q[key] * scale) for f, h, q in trios
                 if None not in (f[key], h[key], q[key])]
            if len(t) < 2:
                continue
            cols = [stats([x[i] for x in t]) for i in range(3)]
            limit = stats([2 * q - h for _, h, q in t])
            d1 = stats([f - h for f, h, _ in t])
            d2 = stats([h - q for _, h, q in t])
            ratio = d2[0] / d1[0] if d1[0] else float("nan")
            print(f"  {label}: 1: {cols[0][0]:.3f} ± {cols[0][2]:.3f}, 1/2: {cols[1][0]:.3f} ± {cols[1][2]:.3f}, "
                  f"1/4: {cols[2][0]:.3f} ± {cols[2][2]:.3f}; limit {limit[0]:.3f} ± {limit[2]:.3f} "
                  f"(rule's rate against it {100 * (cols[0][0] - limit[0]) / limit[0]:+.1f} %); "
                  f"halvings' ratio {ratio:.2f}")
    if THRESHOLDS:
        print("\n| variant | h [mm] | members | onset, first removal [MPa] | " +
              " | ".join(f"solids reach {p:g} % [MPa] (members)" for p in THRESHOLDS) + " |")
        print("|---|---|---|---|" + "---|" * len(THRESHOLDS))
        for (variant, h), ms in sorted(members.items(), key=lambda kv: (kv[0][0], -kv[0][1])):
            cells = []
            for key in ["onset"] + threshold_keys():
                mean, sd, ci, n = stats([quantity(m, key) for m in ms])
                k = sum(censored(m, key) for m in ms)
                values = sorted(ranked(m, key) for m in ms if ranked(m, key) is not None)
                median = None
                if values:
                    mid = len(values) // 2
                    median = values[mid] if len(values) % 2 else 0.5 * (values[mid - 1] + values[mid])
                med = "" if median is None or key == "onset" else (
                    f", median {median / 1e6:.3f}" if median != math.inf else ", median above the ramp's end")
                cells.append("–" if mean is None else f"{mean / 1e6:.3f}" + (f" ± {ci / 1e6:.3f}" if ci else "") +
                             (f" ({n}" + (f", {k} censored" if k else "") + ")" if key != "onset" else "") +
                             (f", sd {sd / 1e6:.3f}" if sd else "") + med)
            print(f"| {variant} | {h:g} | {len(ms)} | " + " | ".join(cells) + " |")
    if a.members_csv:
        with open(a.members_csv, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["folder", "variant", "h_nominal_mm", "h_mm", "triangles", "steps", "wall_s", "first_damage_MPa",
                        "first_break_MPa", "first_loose_MPa", "onset_MPa", "solids_end_percent", "collapse_MPa",
                        "stopped_at_solids"] + [f"solids_{p:g}_percent_MPa" for p in THRESHOLDS] + ["end_confinement_MPa"])
            mpa = lambda v, scale=1e-6: "" if v is None else f"{v * scale:.6f}"
            for (variant, h), ms in sorted(members.items(), key=lambda kv: (kv[0][0], -kv[0][1])):
                for m in ms:
                    w.writerow([m["folder"], variant, f"{h:g}", f"{m['h_run_mm']:g}", m["triangles"], m["steps"],
                                "" if m["wall"] is None else f"{m['wall']:.1f}", mpa(m["first_damage"], 1),
                                mpa(m["first_break"], 1), mpa(m["first_loose"]), mpa(m["onset"]),
                                "" if m["solids"] is None else f"{m['solids']:.4f}", mpa(m["collapse"]),
                                m["stopped_at_solids"]] + [mpa(quantity(m, k)) for k in threshold_keys()] +
                               [mpa(m["end_confinement"])])
        print(f"wrote {a.members_csv}")
    if a.csv:
        with open(a.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
        print(f"wrote {a.csv}")
    if a.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from plotsave import save_png
        fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
        colours = {}
        for (variant, h), ms in sorted(members.items()):
            key = (variant, h)
            colour = colours.setdefault(key, f"C{len(colours) % 10}")
            for i, m in enumerate(ms):
                if m["curve"]:
                    x = [c / 1e6 for c, _ in m["curve"]]
                    y = [s for _, s in m["curve"]]
                    left.plot(x, y, color=colour, lw=1, alpha=0.8, label=f"{variant} {h:g} mm" if i == 0 else None)
            on = stats([m["onset"] for m in ms])
            if on[0] is not None:
                shift = {"growth": 1.0, "whole": 1.03, "fixed": 0.97, "transport": 1.06}.get(variant, 1.0)  # side by side
                right.errorbar([h * shift], [on[0] / 1e6], yerr=[[on[2] / 1e6 if on[2] else 0]], fmt="o" if variant == "growth" else "s",
                               color=colour, capsize=4, label=f"{variant} {h:g} mm ({len(ms)} members)")
        left.set_xlabel("confinement [MPa]")
        left.set_ylabel("solids produced [% of the area]")
        left.set_yscale("symlog", linthresh=0.1)
        left.legend(fontsize=8)
        left.set_title("solids against confinement (each member a line)")
        right.set_xlabel("element size at the hole h [mm]")
        right.set_ylabel("onset of solids [MPa]")
        right.invert_xaxis()
        right.legend(fontsize=8)
        right.set_title("onset: ensemble mean and 95 % interval")
        save_png(fig, os.path.dirname(os.path.abspath(a.plot)), os.path.basename(a.plot), 120)
    if a.speed_plot:
        speed_plot(members, a.speed_plot, limits)
    if a.threshold_plot:
        threshold_plot(members, a.threshold_plot)


def threshold_plot(members, path):
    """The onset by each definition against h: the first removal and solids@P, each resolution's
    mean with its 95 % interval (members in brackets), side by side."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from plotsave import save_png
    fig, ax = plt.subplots(figsize=(7, 4.5))
    keys = ["onset"] + threshold_keys()
    for i, key in enumerate(keys):
        pts = []
        for (variant, h), ms in sorted(members.items()):
            mean, _, ci, n = stats([quantity(m, key) for m in ms])
            if mean is not None:
                pts.append((h, mean / 1e6, (ci or 0) / 1e6, n))
        if not pts:
            continue
        shift = 1 + 0.012 * (i - (len(keys) - 1) / 2)  # side by side
        ax.errorbar([p[0] * shift for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts], fmt="o-", capsize=4,
                    color=f"C{i}", label="first removal (onset)" if key == "onset" else quantity_label(key))
        for h, y, _, n in pts:
            ax.annotate(f"({n})", (h * shift, y), textcoords="offset points", xytext=(4, -10), fontsize=7, color=f"C{i}")
    ax.set_xlabel("element size at the hole h [mm]")
    ax.set_ylabel("confinement [MPa]")
    ax.invert_xaxis()
    ax.set_title("TWC onset by definition: mean and 95 % interval (members)")
    ax.legend(fontsize=8)
    save_png(fig, os.path.dirname(os.path.abspath(path)), os.path.basename(path), 120)


CHI2_95 = {1: 3.841, 2: 5.991, 3: 7.815, 4: 9.488}  # the chi^2 distribution's 0.95 quantile


def first_order_fit(pts):
    """y = a + b h through points (h, mean, standard error, members) by weighted least squares
    (weights 1/se^2): a, b, the 95 % half-width of a (Student's t on the smallest ensemble's n - 1),
    chi^2 of the misfit on n - 2 degrees of freedom, and that verdict as text ("ok" at or below
    its 0.95 quantile, "poor" above)."""
    S = Sx = Sxx = Sy = Sxy = 0.0
    for h, y, se, _ in pts:
        w = 1 / (se * se)
        S, Sx, Sxx, Sy, Sxy = S + w, Sx + w * h, Sxx + w * h * h, Sy + w * y, Sxy + w * h * y
    det = S * Sxx - Sx * Sx
    A, B = (Sxx * Sy - Sx * Sxy) / det, (S * Sxy - Sx * Sy) / det
    chi2 = sum(((y - A - B * h) / se) ** 2 for h, y, se, _ in pts)
    df = len(pts) - 2
    half = t975(max(1, min(n for *_, n in pts) - 1)) * math.sqrt(Sxx / det)
    fit = f"{chi2:.2f} ({df})" + ("" if df == 0 else " ok" if chi2 <= CHI2_95.get(df, 2 * df + 3) else " poor")
    return A, B, half, chi2, df, fit


def extrapolate(members, sizes):  # returns {(variant, quantity): (a, 95 % half-width)}
    """Richardson's extrapolation on intervals: the ensemble means y_i at sizes h_i, with standard
    errors s_i = sd_i / sqrt(n_i), fitted to y = a + b h by weighted least squares (weights 1/s_i^2).
    The limit a (h -> 0) has the variance [(X^T W X)^-1]_00; its 95 % interval uses Student's t on
    the pooled members' degrees of freedom (conservative: the smallest ensemble's n - 1). The misfit
    chi^2 = sum ((y_i - a - b h_i) / s_i)^2 on n - 2 degrees of freedom tests the first-order model:
    above its 0.95 quantile the sequence is not (yet) in its asymptotic range."""
    print("\nfirst-order extrapolation y = a + b h over " + ", ".join(f"{h:g}" for h in sizes) + " mm (weighted by the "
          "ensembles' standard errors):")
    print("| variant | quantity | a (h -> 0) [MPa] ± 95 % | b [MPa/mm] | finest mesh against a [%] | chi^2 (df) |")
    print("|---|---|---|---|---|---|")
    limits = {}
    for variant in sorted({v for v, _ in members}):
        for key, label, scale in [("first_break", "first broken joint", 1.0), ("first_loose", "first fragment loose", 1e-6),
                                  ("onset", "onset", 1e-6)] + [(k, quantity_label(k), 1e-6) for k in threshold_keys()]:
            pts = []
            for h in sizes:
                ms = members.get((variant, h))
                if not ms:
                    continue
                mean, sd, _, n = stats([quantity(m, key) for m in ms])
                if mean is None or sd is None or n < 2:
                    continue
                pts.append((h, mean * scale, sd * scale / math.sqrt(n), n))
            if len(pts) < 2:
                continue
            A, B, half, chi2, df, fit = first_order_fit(pts)
            finest = min(pts)
            print(f"| {variant} | {label} | {A:.2f} ± {half:.2f} | {B:.2f} | {100 * (finest[1] - A) / A:+.1f} | {fit} |")
            limits[(variant, key)] = (A, half)
    return limits


def speed_plot(members, path, limits=None):
    """Speed against error for the main job: per variant, the onset's mean and 95 % interval against
    the mean wall time of its members, each point labelled with its mesh; the finest mesh's value
    of each variant a dotted line (the best estimate there is while the sequence has not converged).
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from plotsave import save_png
    fig, ax = plt.subplots(figsize=(7, 4.5))
    marks = {"growth": "o", "transport": "D", "whole": "s", "fixed": "^"}
    for i, variant in enumerate(sorted({v for v, _ in members})):
        pts = []
        for (v, h), ms in sorted(members.items()):
            if v != variant:
                continue
            on, wall = stats([m["onset"] for m in ms]), stats([m["wall"] for m in ms])
            if on[0] is None or wall[0] is None:
                continue
            pts.append((h, wall[0], on[0] / 1e6, (on[2] or 0) / 1e6, len(ms)))
        if not pts:
            continue
        colour = f"C{i}"
        pts.sort(key=lambda p: p[1])
        ax.errorbar([p[1] for p in pts], [p[2] for p in pts], yerr=[p[3] for p in pts], fmt=marks.get(variant, "o") + "-",
                    color=colour, capsize=4, label=LABELS.get(variant, variant))
        for h, w, on, _, n in pts:
            ax.annotate(f"{h:g} mm ({n})", (w, on), textcoords="offset points", xytext=(5, 5), fontsize=8, color=colour)
        finest = min(pts, key=lambda p: p[0])
        ax.axhline(finest[2], color=colour, ls=":", lw=1)
        if limits and (variant, "onset") in limits:  # --extrapolate: the first-order limit and its interval
            A, half = limits[(variant, "onset")]
            ax.axhspan(A - half, A + half, color=colour, alpha=0.12,  # [MPa]
                       label=f"first-order limit h -> 0: {A:.2f} ± {half:.2f} MPa")
    ax.set_xscale("log")
    ax.set_xlabel("wall time of one run [s] (one core)")
    ax.set_ylabel("onset of solids [MPa]")
    ax.set_title("TWC onset against cost (members in brackets; dotted: the finest mesh)")
    ax.legend(fontsize=8)
    save_png(fig, os.path.dirname(os.path.abspath(path)), os.path.basename(path), 120)


if __name__ == "__main__":
    main()
