#!/usr/bin/python3
"""The calibration scenes' strengths over mesh realizations (issue 18, item 5): the UCS against
Mohr-Coulomb (2 c cos(phi) / (1 - sin(phi)) of the joints' c and tan(phi)), the Brazilian's
2 P / (pi D) against f_t, each an ensemble of meshes of h (1 + k d) per nominal size (gmsh places
its nodes anew for each: a realization of the same resolution), with the mean, the 95 %
interval, the ratio emergent/input and the wall time per member.

  python3 bench/specimen_realizations.py --root /tmp/spec --run --jobs 2 --scene ucs --sizes 5e-3,2.5e-3 --members 8
  python3 bench/specimen_realizations.py --root /tmp/spec --scene ucs --sizes 5e-3,2.5e-3 --csv docs/ucs-realizations.csv

Run folders are ROOT/<scene>-<h in mm>-<k> (ROOT/<scene>-r<rate>-... at --rate, a fraction of the
case's platen speed, to the same platen travel); one whose summary.json exists is not run again.
The platen rate member by member (the same meshes at half the speed):

  python3 bench/specimen_realizations.py --root /tmp/spec --run --scene ucs --sizes 2.5e-3 --rate 0.5
  python3 bench/specimen_realizations.py --root /tmp/spec --scene ucs --sizes 2.5e-3 --paired-rate 0.5
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from twc_sequence import first_order_fit, t975, welch  # noqa: E402

C, TAN_PHI, FT = 3.5e6, 0.39, 0.81e6  # the cases' joints (Table 3.2.3.1)
PHI = math.atan(TAN_PHI)
SCENES = {
    # case file, the top platen's speed [m/s] and the run's end time [s] at the case's rate, the strength from
    # a summary, the reference and its name
    "ucs": ("cases/ucs/ucs.yaml", 0.05, 8.8e-3, lambda m: m["peak_platen_stress_Pa_bottom"],
            2 * C * math.cos(PHI) / (1 - math.sin(PHI)), "Mohr-Coulomb UCS"),
    "brazilian": ("cases/brazilian/brazilian.yaml", 0.02, 14e-3,
                  lambda m: 2 * m["peak_platen_force_N_per_m_bottom"] / (math.pi * 0.2), FT, "f_t"),
}
STEP = 0.01  # realization k has h (1 + k STEP), k = 0, +1, -1, +2, -2, ...


def offsets(n):
    return [0] + [s * (i // 2 + 1) for i, s in zip(range(n - 1), [1, -1] * n)]


def folder(root, scene, h, k, rate=1.0):
    tag = "" if rate == 1.0 else f"-r{rate:g}"
    return os.path.join(root, f"{scene}{tag}-{h * 1e3:g}mm-{k}")


def run_one(exe, root, scene, h, k, rate=1.0):
    """Member k at `rate` times the case's platen speed, run to the same platen travel."""
    out = folder(root, scene, h, k, rate)
    if os.path.exists(os.path.join(out, "summary.json")):
        return out, 0.0
    case, speed, end = SCENES[scene][:3]
    extra = ["-load_velocity", f"top:y:{-speed * rate!r},bottom:y:0", "-fdem_max_time", repr(end / rate)]
    cmd = [exe, "-options_file", os.path.join(REPO, case), "-mesh_h", repr(h * (1 + k * STEP)), "-output_dir", out,
           "-output_series_every", "0", "-quiet"] + extra
    t0 = time.time()
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), (r.stdout + r.stderr)[-3000:]))
    return out, time.time() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", required=True)
    ap.add_argument("--exe", default=os.path.join(REPO, "build", "breakout"))
    ap.add_argument("--scene", choices=sorted(SCENES), default="ucs")
    ap.add_argument("--sizes", default="5e-3,2.5e-3")
    ap.add_argument("--members", type=int, default=8)
    ap.add_argument("--run", action="store_true")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--rate", type=float, default=1.0, help="the platen speed as a fraction of the case's (the run "
                    "ends at the same platen travel); folders <scene>-r<rate>-...")
    ap.add_argument("--paired-rate", type=float, help="compare member by member with the same meshes at this rate: "
                    "the change of the strength in %% of this --rate's, mean ± 95 %%")
    ap.add_argument("--csv")
    ap.add_argument("--members-csv", help="one row per member (scene, nominal and member h, strength, wall time): "
                    "the ensembles' raw data, to commit beside the table")
    a = ap.parse_args()
    for name, r in (("--rate", a.rate), ("--paired-rate", a.paired_rate)):
        if r is not None and not r > 0:
            ap.error(f"{name} {r:g}: the platen speed's fraction must be positive")
    sizes = [float(x) for x in a.sizes.split(",")]
    if a.run:
        todo = [(h, k) for k in offsets(a.members) for h in sizes]
        with ThreadPoolExecutor(a.jobs) as pool:
            for out, dt in pool.map(lambda t: run_one(a.exe, a.root, a.scene, *t, a.rate), todo):
                if dt:
                    print(f"ran {out} in {dt:.0f} s", flush=True)
    _, _, _, strength, reference, name = SCENES[a.scene]
    rows, values, member_rows = [], {}, []
    print(f"| {a.scene} | h [mm] | members | strength [MPa]: mean ± 95 % (sd) | / {name} | wall time per member [s] |")
    print("|---|---|---|---|---|---|")
    for h in sizes:
        vals, walls = [], []
        for k in offsets(a.members):
            path = os.path.join(folder(a.root, a.scene, h, k, a.rate), "summary.json")
            if not os.path.exists(path):
                continue
            s = json.load(open(path))
            vals.append(strength(s["mechanics"]))
            walls.append(s["wall_time_s"]["total"])
            member_rows.append((a.scene, h * 1e3, h * 1e3 * (1 + k * STEP), vals[-1] / 1e6, walls[-1]))
        if len(vals) < 2:
            continue
        n = len(vals)
        mean = sum(vals) / n
        sd = math.sqrt(sum((v - mean) ** 2 for v in vals) / (n - 1))
        ci = t975(n - 1) * sd / math.sqrt(n)
        values[h] = vals
        print(f"| | {h * 1e3:g} | {n} | {mean / 1e6:.3f} ± {ci / 1e6:.3f} ({sd / 1e6:.3f}) | "
              f"{mean / reference:.3f} ± {ci / reference:.3f} | {sum(walls) / n:.0f} |")
        rows.append((a.scene, h * 1e3, n, mean / 1e6, ci / 1e6, sd / 1e6, mean / reference, ci / reference, sum(walls) / n))
    print(f"{name}: {reference / 1e6:.3f} MPa")
    hs = sorted(values, reverse=True)
    for coarse, fine in zip(hs, hs[1:]):
        d = welch(values[coarse], values[fine])
        print(f"{coarse * 1e3:g} mm against {fine * 1e3:g} mm: {d[0]:+.1f} % ± {d[1]:.1f} % of the finer mean")
    if len(hs) >= 3:  # the first-order limit h -> 0 (twc_sequence.py --extrapolate's rule; a test of it needs 3)
        pts = []
        for h in hs:
            v = values[h]
            n = len(v)
            mean = sum(v) / n
            sd = math.sqrt(sum((x - mean) ** 2 for x in v) / (n - 1))
            pts.append((h * 1e3, mean / 1e6, sd / 1e6 / math.sqrt(n), n))
        A, B, half, _, _, fit = first_order_fit(pts)
        finest = min(pts)
        print(f"first-order limit y = a + b h over {', '.join(f'{h * 1e3:g}' for h in hs)} mm: a = {A:.3f} ± {half:.3f} "
              f"MPa ({A * 1e6 / reference:.3f} of {name}), b = {B:.3f} MPa/mm; finest mesh against a "
              f"{100 * (finest[1] - A) / A:+.1f} %; chi^2 {fit}")
    if a.paired_rate is not None:
        for h in sizes:
            d = []
            for k in offsets(a.members):
                p, q = (os.path.join(folder(a.root, a.scene, h, k, r), "summary.json") for r in (a.rate, a.paired_rate))
                if os.path.exists(p) and os.path.exists(q):
                    sp, sq = (strength(json.load(open(x))["mechanics"]) for x in (p, q))
                    d.append(100 * (sq - sp) / sp)
            if len(d) >= 2:
                n = len(d)
                mean = sum(d) / n
                sd = math.sqrt(sum((x - mean) ** 2 for x in d) / (n - 1))
                print(f"{h * 1e3:g} mm, rate {a.rate:g} -> {a.paired_rate:g}: {mean:+.2f} % ± "
                      f"{t975(n - 1) * sd / math.sqrt(n):.2f} % (sd {sd:.2f} %, {n} pairs; members "
                      f"{', '.join(f'{x:+.1f}' for x in d)} %)")
    if a.members_csv:
        with open(a.members_csv, "w") as fh:
            fh.write("scene,h_nominal_mm,h_mm,strength_MPa,wall_s\n")
            for r in member_rows:
                fh.write(",".join(f"{x:.6g}" if isinstance(x, float) else str(x) for x in r) + "\n")
        print(f"wrote {a.members_csv}")
    if a.csv:
        with open(a.csv, "w") as fh:
            fh.write("scene,h_mm,members,strength_MPa_mean,strength_MPa_ci95,strength_MPa_sd,ratio_to_reference,"
                     "ratio_ci95,wall_s_per_member\n")
            for r in rows:
                fh.write(",".join(f"{x:.6g}" if isinstance(x, float) else str(x) for x in r) + "\n")
        print(f"wrote {a.csv}")


if __name__ == "__main__":
    main()
