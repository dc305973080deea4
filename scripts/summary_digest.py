#!/usr/bin/env python3
"""Digest of every number a set of short runs writes, to check that a change of shape changed nothing.

Runs every case file of cases/ (and the modes that take other paths through the code: the two-way
flow coupling, the static FE initial state of an FDEM run, the fixed fracture zone, the removal
circle) for a few steps each, and prints one line per run: a SHA-256 of every value in
its summary.json except the wall times, file paths, versions and the options' output folder, and
of the CSV files the run wrote (solids.csv, platens.csv, profiles). Two binaries that print the
same digests computed the same numbers bit for bit (the JSON holds each in its shortest
round-trip form).

    python3 scripts/summary_digest.py --exe build/breakout --save /tmp/before.txt
    ... change the code, rebuild ...
    python3 scripts/summary_digest.py --exe build/breakout --check /tmp/before.txt

--check exits non-zero, naming the runs whose digest differs. Run it from the source folder.
"""
import argparse
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

FDEM_SHORT = "-output_series_every 0 -fdem_monitor_seconds 0"
# name, options (an options file and what keeps the run short). All on one rank: on two, the sums
# over ranks (the mesh area, the fluxes) differ in their last digit from run to run of one binary.
RUNS = [
    ("thiem", "-options_file cases/thiem/thiem.yaml -mesh_h_well 0.02 -mesh_h_outer 0.2 -output_profile p.csv"),
    ("heterogeneous", "-options_file cases/heterogeneous/heterogeneous.yaml -mesh_h_well 0.02 -mesh_h_outer 0.2"),
    ("kirsch-fe", "-options_file cases/kirsch/kirsch.yaml -output_profile p.csv"),
    ("lame-fe", "-options_file cases/lame/lame.yaml -output_profile_average 8 -output_profile p.csv"),
    ("poro-a", f"-options_file cases/poro-cylinder/a.yaml {FDEM_SHORT} -fdem_max_steps 3000"),
    ("poro-b", f"-options_file cases/poro-cylinder/b.yaml {FDEM_SHORT} -fdem_max_steps 3000"),
    ("poro-c", f"-options_file cases/poro-cylinder/c.yaml {FDEM_SHORT} -fdem_max_steps 3000"),
    ("poro-c-two-way", f"-options_file cases/poro-cylinder/c.yaml {FDEM_SHORT} -fdem_max_steps 3000 -couple_flow darcy"),
    ("field-well", f"-options_file cases/field-well/field-well.yaml -mesh_h_well 0.01 {FDEM_SHORT} "
                   "-load_schedule 0,1.4,1e-3,1.55 -fdem_max_time 5e-4"),
    ("twc", f"-options_file cases/twc/twc.yaml -mesh_h_well 4e-3 -mesh_h_outer 8e-3 {FDEM_SHORT} -fdem_max_time 1.2e-2"),
    ("twc-circle-fixed-zone", f"-options_file cases/twc/twc.yaml -mesh_h_well 4e-3 -mesh_h_outer 8e-3 {FDEM_SHORT} "
                              "-fdem_max_time 1.2e-2 -fdem_produced circle -fdem_removal_diameter 16e-3 "
                              "-fdem_zone_growth 0 -fdem_fracture_radius 25e-3"),
    ("twc-two-way", f"-options_file cases/twc/twc.yaml -mesh_h_well 4e-3 -mesh_h_outer 8e-3 {FDEM_SHORT} "
                    "-fdem_max_time 6e-3 -couple_flow darcy -couple_interval 50"),
    ("twc-channel", f"-options_file cases/twc-heterogeneous/channel.yaml -mesh_h_well 4e-3 -mesh_h_outer 8e-3 "
                    f"{FDEM_SHORT} -fdem_max_time 4e-3"),
    ("twc-lognormal", f"-options_file cases/twc-heterogeneous/lognormal.yaml -mesh_h_well 4e-3 -mesh_h_outer 8e-3 "
                      f"{FDEM_SHORT} -fdem_max_time 4e-3"),
    ("ucs", f"-options_file cases/ucs/ucs.yaml -mesh_h 5e-3 {FDEM_SHORT} -fdem_max_steps 20000"),
    ("poro-b-static-start", f"-options_file cases/poro-cylinder/b.yaml {FDEM_SHORT} -fdem_max_steps 3000 "
                            "-fdem_initial_state static_fe"),
    ("brazilian", f"-options_file cases/brazilian/brazilian.yaml -mesh_h 0.01 {FDEM_SHORT} -fdem_max_time 14e-3"),
    ("triaxial", f"-options_file cases/triaxial/triaxial.yaml -mesh_h 5e-3 {FDEM_SHORT} -fdem_max_time 8e-3"),
    ("user-mesh-darcy", "-options_file cases/user-mesh/darcy.yaml"),
    ("user-mesh-fe", "-options_file cases/user-mesh/fe.yaml"),
    ("user-mesh-fdem", f"-options_file cases/user-mesh/fdem.yaml {FDEM_SHORT} -fdem_max_steps 3000"),
]
# Keys whose values change from run to run of one binary: wall-clock times and rates, paths,
# versions (at any depth of the summary).
SKIP_KEYS = {"wall_time_s", "files", "versions", "setup_s", "run_s", "solve_s", "triangle_steps_per_s",
             "coupling_seconds", "solve_seconds", "share_of_run", "source", "output_dir", "options_file"}


def canonical(x, skip=SKIP_KEYS):
    """The summary without what changes from run to run of one binary (and the keys in skip)."""
    if isinstance(x, dict):
        return {k: canonical(v, skip) for k, v in x.items() if k not in skip}
    if isinstance(x, list):
        return [canonical(v, skip) for v in x]
    return x


def digest(folder, ignore=()):
    with open(os.path.join(folder, "summary.json")) as f:
        summary = json.load(f)
    h = hashlib.sha256(json.dumps(canonical(summary, SKIP_KEYS | set(ignore)), sort_keys=True).encode())
    for name in sorted(os.listdir(folder)):
        if name.endswith(".csv"):
            with open(os.path.join(folder, name), "rb") as f:
                h.update(name.encode() + b"\0" + f.read())
    return h.hexdigest()[:16], summary


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--exe", default="build/breakout")
    ap.add_argument("--save", help="write the digests to this file")
    ap.add_argument("--check", help="compare with the digests saved in this file; non-zero exit on a difference")
    ap.add_argument("--only", help="comma-separated run names")
    ap.add_argument("--ignore", default="", help="comma-separated summary keys left out of the digest (a counter a "
                    "change is meant to change, e.g. contact_searches); give the same to --save and --check")
    args = ap.parse_args()
    if not os.path.isfile("cases/twc/twc.yaml"):
        sys.exit("summary_digest.py: run it from the source folder (cases/ not found here)")
    runs = [r for r in RUNS if not args.only or r[0] in args.only.split(",")]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", HWLOC_COMPONENTS="-gl")
    root = tempfile.mkdtemp(prefix="breakout-digest-")
    lines, failed = [], []
    try:
        for name, options in runs:
            folder = os.path.join(root, name)
            t0 = time.time()
            r = subprocess.run([args.exe] + options.split() + ["-output_dir", folder], env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            if r.returncode != 0:
                failed.append(name)
                print(f"{name}: exit {r.returncode}\n{r.stdout[-2000:]}", file=sys.stderr)
                lines.append(f"{name} FAILED")
                continue
            d, _ = digest(folder, [k for k in args.ignore.split(",") if k])
            lines.append(f"{name} {d}")
            print(f"{name:24s} {d}  ({time.time() - t0:.1f} s)", flush=True)
    finally:
        shutil.rmtree(root, ignore_errors=True)
    if args.save:
        with open(args.save, "w") as f:
            f.write("\n".join(lines) + "\n")
    if args.check:
        with open(args.check) as f:
            want = dict(l.split(None, 1) for l in f.read().splitlines() if l.strip())
        got = dict(l.split(None, 1) for l in lines)
        differ = [n for n in got if n in want and got[n] != want[n]]
        missing = [n for n in want if n not in got and (not args.only or n in args.only.split(","))]
        for n in differ:
            print(f"DIFFERS: {n}: {want[n]} -> {got[n]}")
        for n in missing:
            print(f"MISSING: {n}")
        if differ or missing:
            sys.exit(1)
        print(f"all {len(got)} digests equal to {args.check}")
    if failed:
        sys.exit(f"failed: {', '.join(failed)}")


if __name__ == "__main__":
    main()
