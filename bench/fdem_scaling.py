#!/usr/bin/env python3
"""Strong and weak scaling of the partitioned FDEM step (build/fdem_scaling, physics/fdem/partition.hpp).

Runs `mpiexec -n R build/fdem_scaling N` for each rank count R and size N, the rank counts in
turns and the whole round `--rounds` times (the machine is noisy: each figure is the best of its
rounds, and every round has all rank counts back to back), then prints

  strong scaling: N fixed; efficiency E = rate(R) / (R rate(1));
  weak scaling:   N = --weak triangles per rank; efficiency = rate(R) / (R rate(1)) as well
                  (the same as the time per step on one rank over the time per step on R ranks);
  the TWC:        the case's disc at --twc mesh sizes (a fixed 25 mm zone, 8 MPa at once), the
                  same steps on every rank count.

Usage: python3 bench/fdem_scaling.py [--exe build/fdem_scaling] [--ranks 1,2] [--sizes 100000,1000000]
                                     [--weak 100000] [--rounds 2] [--twc 1.5e-3]
"""
import argparse
import csv
import io
import os
import subprocess
import sys


def run(exe, ranks, triangles):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", HWLOC_COMPONENTS="-gl")
    # triangles: a count (the grid), or ("twc", h) for the TWC mesh at size h at the hole
    args = ["twc", str(triangles[1])] if isinstance(triangles, tuple) else [str(triangles)]
    cmd = ["mpiexec", "--bind-to", "core", "-n", str(ranks), exe] + args
    out = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"error: {' '.join(cmd)} failed (exit {out.returncode}):\n{out.stderr[-2000:]}")
    rows = list(csv.DictReader(io.StringIO("".join(l for l in out.stdout.splitlines(True) if not l.startswith("#")))))
    for r in rows:
        if r["state"] != "finite":
            sys.exit(f"error: {' '.join(cmd)}: the state became non-finite in case {r['case']}")
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--exe", default="build/fdem_scaling")
    ap.add_argument("--ranks", default="1,2")
    ap.add_argument("--sizes", default="100000,1000000")
    ap.add_argument("--weak", type=int, default=100000, help="triangles per rank of the weak scaling (0: none)")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--twc", default="1.5e-3", help="TWC mesh sizes at the hole, comma-separated ('' : none)")
    a = ap.parse_args()
    if not os.access(a.exe, os.X_OK):
        sys.exit(f"error: --exe {a.exe}: not an executable (build it: cmake --build build --target fdem_scaling)")
    if a.rounds < 1:
        sys.exit(f"error: --rounds {a.rounds}: at least 1")
    try:
        ranks = [int(r) for r in a.ranks.split(",")]
        sizes = [int(n) for n in a.sizes.split(",")]
        twc = [float(h) for h in a.twc.split(",") if h]
    except ValueError as e:
        sys.exit(f"error: --ranks {a.ranks} / --sizes {a.sizes} / --twc {a.twc}: {e}")
    if min(ranks) < 1 or min(sizes) < 8 or any(h <= 0 for h in twc):
        sys.exit(f"error: --ranks {a.ranks}, --sizes {a.sizes}, --twc {a.twc}: rank counts >= 1, sizes >= 8 triangles, "
                 "mesh sizes > 0")
    if ranks[0] != 1:
        sys.exit(f"error: --ranks {a.ranks}: the first rank count must be 1 (the baseline of the efficiencies)")
    jobs = [(r, n) for n in sizes for r in ranks]
    if a.weak > 0:
        jobs += [(r, a.weak * r) for r in ranks if (r, a.weak * r) not in jobs]
    jobs += [(r, ("twc", h)) for h in twc for r in ranks]
    best = {}
    for _ in range(a.rounds):
        for r, n in jobs:
            for row in run(a.exe, r, n):
                key = (r, n, row["case"])
                if key not in best or float(row["wall_s_per_step"]) < float(best[key]["wall_s_per_step"]):
                    best[key] = row
    print(f"# best of {a.rounds} rounds, rank counts back to back in each; one core per rank (--bind-to core)")
    print("kind,case,triangles,ranks,ms_per_step,tri_steps_per_s,efficiency,exchange_share,ghosts_per_rank,"
          "halo_share,bytes_sent_per_step_per_rank")

    def line(kind, key, base, scale):
        row = best[key]
        rate = float(row["tri_steps_per_s"])
        eff = rate / (scale * float(base["tri_steps_per_s"]))
        print(f"{kind},{key[2]},{row['triangles']},{key[0]},{1e3 * float(row['wall_s_per_step']):.3f},{rate:.4g},{eff:.3f},"
              f"{row['exchange_share']},{row['ghosts_per_rank']},{row['halo_share']},{row['bytes_sent_per_step_per_rank']}")

    for h in twc:  # the same steps on every rank count (bit-identical), timed once per round
        for r in ranks:
            line(f"twc-{1e3 * h:g}mm", (r, ("twc", h), "twc"), best[(1, ("twc", h), "twc")], r)
    for case in ("bonded", "fracture"):
        for n in sizes:
            for r in ranks:
                line("strong", (r, n, case), best[(1, n, case)], r)
        if a.weak > 0:
            for r in ranks:
                line("weak", (r, a.weak * r, case), best[(1, a.weak, case)], r)


if __name__ == "__main__":
    main()
