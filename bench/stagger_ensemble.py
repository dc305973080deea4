#!/usr/bin/env python3
"""Ensembles of the TWC onset: is the stagger converged on a mesh where one run is one draw?

On the case's 1.5 mm mesh a rounding-level change moves the onset of solids production by a few
per cent (docs/coupling.md), so two single runs cannot show that halving the flow re-solve
interval moves it by less than 2 %. This script runs ensemble members (-fdem_perturb_seed: every
node displaced by 1e-9 of the shortest edge at t = 0) of several coupling settings, each to its
onset (-fdem_stop_at_onset), and compares the settings' mean onsets with their standard errors
and Welch 95 % intervals.

  python3 bench/stagger_ensemble.py --seeds 1-20 --settings darcy:50 darcy:25 --jobs 2
  python3 bench/stagger_ensemble.py --report-only --plot docs/img/stagger-ensemble.png

Runs whose summary.json exists are not run again, so an interrupted ensemble resumes, and more
seeds can be added later. Settings: thiem, darcy:<interval>, darcy_tight.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor


def setting_args(setting):
    if setting == "thiem":
        return ["-couple_flow", "thiem"]
    if setting == "darcy_tight":
        # A solve after every step that moved a crack: CG preconditioned by an LU refreshed every
        # 25 solves (the operator moves little from one step to the next), to rtol 1e-10, costs
        # a quarter of a fresh MUMPS factorization per step on the 1.5 mm mesh.
        return ["-couple_flow", "darcy_tight", "-darcy_ksp_type", "cg", "-darcy_ksp_rtol", "1e-10",
                "-darcy_pc_type", "lu", "-darcy_pc_factor_mat_solver_type", "petsc",
                "-darcy_pc_factor_mat_ordering_type", "nd", "-darcy_snes_lag_preconditioner", "25",
                "-darcy_snes_lag_preconditioner_persists"]
    if setting.startswith("darcy:"):
        return ["-couple_flow", "darcy", "-couple_interval", setting.split(":", 1)[1]]
    sys.exit(f"unknown setting '{setting}' (thiem, darcy:<interval>, darcy_tight)")


def label(setting):
    return setting.replace("darcy:", "darcy-i")


def seeds_from(text):
    out = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b or a) + 1))
    return out


def t_quantile_975(df):
    """Student's t 0.975 quantile, Cornish-Fisher expansion about the normal (error < 1e-3 for df >= 3)."""
    z = 1.959963984540054
    return z + (z**3 + z) / (4 * df) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * df**2) + \
        (3 * z**7 + 19 * z**5 + 17 * z**3 - 15 * z) / (384 * df**3)


def stats(values):
    n = len(values)
    mean = sum(values) / n
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1)) if n > 1 else float("nan")
    return n, mean, sd, sd / math.sqrt(n) if n > 1 else float("nan")


def run_member(args, setting, seed):
    out = os.path.join(args.out, f"{label(setting)}-s{seed}")
    if os.path.exists(os.path.join(out, "summary.json")):
        return out, 0.0
    cmd = [args.breakout, "-options_file", args.case, "-fdem_stop_at_onset", "-fdem_perturb_seed", str(seed),
           "-fdem_max_time", str(args.max_time), "-output_series_every", "0", "-fdem_monitor_seconds", "0",
           "-output_dir", out] + setting_args(setting) + args.extra
    t0 = time.time()
    with open(out + ".log", "w") as log:
        rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT)
    if rc != 0:
        print(f"  {label(setting)} seed {seed}: exit {rc}, see {out}.log", flush=True)
    return out, time.time() - t0


def collect(args):
    rows = []
    for name in sorted(os.listdir(args.out)):
        path = os.path.join(args.out, name, "summary.json")
        if not os.path.isfile(path):
            continue
        with open(path) as f:
            s = json.load(f)
        m = s["mechanics"]
        fr = m.get("fracture", {})
        opts = s["options"]
        flow = opts.get("couple_flow", "thiem")
        setting = flow if flow != "darcy" else "darcy:" + opts.get("couple_interval", "50")
        cpl = m.get("coupling", {})
        rows.append({"setting": setting, "seed": int(m.get("perturb_seed", 0)),
                     "onset_MPa": fr["onset_confinement_Pa"] / 1e6 if "onset_confinement_Pa" in fr else float("nan"),
                     "onset_time_s": fr.get("onset_time_s", float("nan")),
                     "first_break_MPa": fr.get("first_break_load_factor", float("nan")) * float(opts.get("load_confinement", 1e6)) / 1e6,
                     "broken_joints": fr.get("broken_joints", 0), "resolves": cpl.get("resolves", 0),
                     "coupling_share": cpl.get("share_of_run", 0.0), "run_s": m["run_s"], "steps": m["steps"]})
    return rows


def report(args, rows):
    settings = args.settings or sorted({r["setting"] for r in rows})
    by = {s: [r for r in rows if r["setting"] == s] for s in settings}
    print(f"\nTWC onset ensembles ({args.case} {' '.join(args.extra)}; members: -fdem_perturb_seed, "
          f"to the onset or {args.max_time} s)")
    print("| setting | members | no onset | mean onset | sd | SE of the mean | range | run s (mean) | re-solves (mean) |")
    print("|---|---|---|---|---|---|---|---|---|")
    summary = {}
    for s in settings:
        on = [r["onset_MPa"] for r in by[s] if not math.isnan(r["onset_MPa"])]
        if not on:
            continue
        n, mean, sd, se = stats(on)
        summary[s] = (n, mean, sd, se, on)
        runs = by[s]
        print(f"| {s} | {n} | {len(runs) - n} | {mean:.3f} MPa | {sd:.3f} MPa ({100 * sd / mean:.2f} %) | "
              f"{se:.3f} MPa ({100 * se / mean:.2f} %) | {min(on):.2f}-{max(on):.2f} | "
              f"{sum(r['run_s'] for r in runs) / len(runs):.0f} | {sum(r['resolves'] for r in runs) / len(runs):.0f} |")
    base = settings[0]
    if base in summary:
        print(f"\nAgainst {base} (difference of the means, Welch):")
        print("| setting | difference | SE | 95 % interval |")
        print("|---|---|---|---|")
        n0, m0, sd0, se0, _ = summary[base]
        for s in settings[1:]:
            if s not in summary:
                continue
            n1, m1, sd1, se1, _ = summary[s]
            if min(n0, n1) < 2:
                print(f"| {s} | {100 * (m1 - m0) / m0:+.2f} % | (needs 2 members of each) | |")
                continue
            se = math.sqrt(se0**2 + se1**2)
            df = se**4 / (se0**4 / (n0 - 1) + se1**4 / (n1 - 1))
            half = t_quantile_975(df) * se
            d = m1 - m0
            print(f"| {s} | {100 * d / m0:+.2f} % | {100 * se / m0:.2f} % | "
                  f"[{100 * (d - half) / m0:+.2f}, {100 * (d + half) / m0:+.2f}] % (df {df:.0f}) |")
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            for r in sorted(rows, key=lambda r: (r["setting"], r["seed"])):
                w.writerow(r)
        print(f"\nmembers: {args.csv}")
    if args.plot and summary:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6.5, 3.8))
        for i, s in enumerate(settings):
            if s not in summary:
                continue
            n, mean, sd, se, on = summary[s]
            xs = [i + 0.25 * ((k * 0.618034) % 1 - 0.5) for k in range(n)]
            ax.plot(xs, on, "o", ms=4, alpha=0.6, color="C0")
            if n > 1:
                ax.errorbar([i + 0.3], [mean], yerr=[t_quantile_975(n - 1) * se], fmt="s", color="C3",
                            capsize=4, label="mean, 95 % interval" if i == 0 else None)
        ax.set_xticks(range(len(settings)))
        ax.set_xticklabels([s.replace("darcy:", "darcy, interval ") + f"\n{summary[s][0] if s in summary else 0} members"
                            for s in settings])
        ax.set_ylabel("onset of solids production [MPa]")
        ax.set_title("TWC 1.5 mm: onset over ensemble members (seeds)", fontsize=10)
        ax.legend(loc="best", fontsize=8)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print(f"figure: {args.plot}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--breakout", default="build/breakout")
    ap.add_argument("--case", default="cases/twc/twc.yaml")
    ap.add_argument("--settings", nargs="*", default=None, help="thiem, darcy:<interval>, darcy_tight (first: baseline)")
    ap.add_argument("--seeds", default="1-10", help="e.g. 1-20 or 1,3,5-8")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--max-time", type=float, default=1.2e-2, help="end time of a member without onset [s]")
    ap.add_argument("--out", default="bench/out/stagger-ensemble")
    ap.add_argument("--csv", default=None, help="write the members here (default OUT/members.csv)")
    ap.add_argument("--plot", default=None)
    ap.add_argument("--report-only", action="store_true")
    ap.add_argument("extra", nargs="*", help="further breakout options, after --")
    args = ap.parse_args()
    args.csv = args.csv or os.path.join(args.out, "members.csv")
    os.makedirs(args.out, exist_ok=True)
    if not args.report_only:
        if not args.settings:
            sys.exit("--settings: which coupling settings to run")
        if not os.access(args.breakout, os.X_OK):
            sys.exit(f"{args.breakout} is not an executable: build first (scripts/test.sh or cmake --build build)")
        if not os.path.isfile(args.case):
            sys.exit(f"--case {args.case}: no such file")
        members = [(s, seed) for seed in seeds_from(args.seeds) for s in args.settings]  # interleaved
        t0 = time.time()
        with ThreadPoolExecutor(max_workers=args.jobs) as pool:
            for k, (out, wall) in enumerate(pool.map(lambda m: run_member(args, *m), members)):
                print(f"[{k + 1}/{len(members)}] {out} ({wall:.0f} s; {time.time() - t0:.0f} s in all)", flush=True)
    rows = collect(args)
    if not rows:
        sys.exit(f"no members in {args.out}")
    report(args, rows)


if __name__ == "__main__":
    main()
