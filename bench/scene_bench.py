#!/usr/bin/env python3
"""Scene benchmarks (issue 19): the FDEM's throughput per phase of the scenes users run.

Each scene runs the real case file with -fdem_speed_log, which writes speed.csv beside solids.csv
(the wall time, broken joints and the contact's work at each row). The rows are cut into phases:

  intact      until the first joint breaks (the bonded step, with damage growing)
  fracturing  from the first broken joint to the peak of the platen stress (UCS), or to the end
              of the run (the TWC to its onset)
  post-peak   after the peak (UCS)

and each phase reports triangle-steps per second, its ratio to the same run's intact phase (the
baseline measured in the same run: the machine's noise cancels), contact searches per 1000 steps,
and the mean contact pairs in the list and touching. --perf adds a profile of the whole run (the
share of each kernel, perf record), where perf is installed.

    python3 bench/scene_bench.py                      # ucs, ucs-fast, twc-3mm
    python3 bench/scene_bench.py --scenes ucs-fast --perf
    python3 bench/scene_bench.py --baseline /tmp/breakout-before   # and the whole run against another binary

--baseline runs each scene with the other binary and with --exe back to back, both without the
speed log (a binary from before -fdem_speed_log runs too), and prints their run times (run_s of
summary.json) and the speed-up; the state must come out the same (the broken joints are compared).

Scenes (from the source folder):
  ucs        cases/ucs/ucs.yaml as it is: through the peak and the post-peak (0.44 mm of platen travel)
  ucs-fast   the same with the platen at 10 times the case's speed over the same travel (fragments)
  twc-3mm    cases/twc/twc.yaml at 3 mm (the README's run) to its onset of solids
Quiet the machine first: the figures are wall-clock rates.
"""
import argparse
import csv
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

SCENES = {
    "ucs": "-options_file cases/ucs/ucs.yaml",
    "ucs-fast": "-options_file cases/ucs/ucs.yaml -load_velocity top:y:-0.5,bottom:y:0 -fdem_max_time 8.8e-4",
    "twc-3mm": "-options_file cases/twc/twc.yaml -mesh_h_well 3e-3 -fdem_stop_at_onset",
}
COMMON = "-output_series_every 0 -fdem_monitor_seconds 0 -output_fields false -fdem_speed_log"


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def platen_peak_step(folder):
    """The step of the largest compressive platen stress (label 'top'), or None without platens."""
    path = os.path.join(folder, "platens.csv")
    if not os.path.isfile(path):
        return None
    best, step = 0.0, None
    for r in read_csv(path):
        if r["label"] != "top":
            continue
        s = abs(float(r["stress_Pa"]))
        if s > best:
            best, step = s, int(r["step"])
    return step


def phases(rows, peak_step):
    """(name, first row, last row) of each phase present in speed.csv's rows."""
    first_break = next((i for i, r in enumerate(rows) if int(r["broken_joints"]) > 0), None)
    cuts = [("intact", 0, first_break if first_break is not None else len(rows) - 1)]
    if first_break is not None:
        end = len(rows) - 1
        if peak_step is not None:
            peak = next((i for i, r in enumerate(rows) if int(r["step"]) >= peak_step), end)
            if peak > first_break:
                cuts.append(("fracturing", first_break, peak))
                if end > peak:
                    cuts.append(("post-peak", peak, end))
            else:
                cuts.append(("post-peak", first_break, end))
        else:
            cuts.append(("fracturing", first_break, end))
    return [(n, a, b) for n, a, b in cuts if b > a]


def phase_figures(rows, a, b):
    r0, r1 = rows[a], rows[b]
    steps = int(r1["step"]) - int(r0["step"])
    wall = float(r1["wall_s"]) - float(r0["wall_s"])
    tri = int(r1["elements"])
    window = rows[a + 1:b + 1]
    pairs = sum(int(r["contact_pairs"]) for r in window) / len(window)
    touching = sum(int(r["contact_touching"]) for r in window) / len(window)
    searches = int(r1["contact_searches"]) - int(r0["contact_searches"])
    return {"steps": steps, "wall": wall, "rate": tri * steps / wall if wall > 0 else float("nan"),
            "searches_per_1000": 1000.0 * searches / steps if steps else 0.0, "pairs": pairs, "touching": touching,
            "broken": (int(r0["broken_joints"]), int(r1["broken_joints"])), "triangles": tri}


def profile(exe, options, env, top):
    """perf record of one run; the top symbols by self share."""
    if not shutil.which("perf"):
        return ["(perf is not installed: no profile)"]
    folder = tempfile.mkdtemp(prefix="scene-perf-")
    data = os.path.join(folder, "perf.data")
    try:
        subprocess.run(["perf", "record", "-F", "499", "-o", data, "--", exe] + options.split() +
                       ["-output_dir", os.path.join(folder, "out")], env=env, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, check=True)
        rep = subprocess.run(["perf", "report", "-i", data, "--stdio", "--sort", "symbol", "--percent-limit", "1"],
                             stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True).stdout
    except subprocess.CalledProcessError as e:
        return [f"(perf failed: {e})"]
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    lines = []
    for line in rep.splitlines():
        m = re.match(r"\s*([\d.]+)%\s+(?:\S+\s+)?\[\.\]\s+(.*)", line)  # (with --sort symbol: no object column)
        if m:
            name = re.sub(r"\(.*", "", m.group(2).replace("(anonymous namespace)", "{anon}")).strip()
            lines.append(f"  {float(m.group(1)):5.1f} %  {name[:100]}")
        if len(lines) == top:
            break
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--exe", default="build/breakout")
    ap.add_argument("--scenes", default="ucs,ucs-fast,twc-3mm")
    ap.add_argument("--perf", action="store_true", help="also profile each scene (a second run under perf record)")
    ap.add_argument("--top", type=int, default=12, help="symbols in the profile")
    ap.add_argument("--extra", default="", help="more options for every run")
    ap.add_argument("--baseline", help="another breakout binary: the whole run of each scene with it and with --exe, "
                    "back to back, and the speed-up")
    args = ap.parse_args()
    if not os.path.isfile("cases/ucs/ucs.yaml"):
        sys.exit("scene_bench.py: run it from the source folder (cases/ not found here)")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", HWLOC_COMPONENTS="-gl")
    for name in args.scenes.split(","):
        if name not in SCENES:
            sys.exit(f"scene_bench.py: unknown scene '{name}' (known: {', '.join(SCENES)})")
        options = f"{SCENES[name]} {COMMON} {args.extra}".strip()
        folder = tempfile.mkdtemp(prefix=f"scene-{name}-")
        out = os.path.join(folder, "out")
        t0 = time.time()
        r = subprocess.run([args.exe] + options.split() + ["-output_dir", out], env=env, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
        wall = time.time() - t0
        if r.returncode != 0:
            print(r.stdout[-3000:])
            sys.exit(f"scene {name}: exit {r.returncode}")
        rows = read_csv(os.path.join(out, "speed.csv"))
        peak = platen_peak_step(out)
        print(f"\n## {name}: {rows[-1]['elements']} triangles, {rows[-1]['step']} steps, {wall:.1f} s "
              f"({len(rows)} rows of speed.csv)\n`breakout {options}`\n")
        print("| phase | steps | wall [s] | triangle-steps/s | against intact | searches / 1000 steps | "
              "pairs in list | touching | broken joints |")
        print("|---|---|---|---|---|---|---|---|---|")
        base = None
        for ph, a, b in phases(rows, peak):
            f = phase_figures(rows, a, b)
            base = f["rate"] if ph == "intact" else base
            ratio = f"{f['rate'] / base:.2f}" if base else "–"
            print(f"| {ph} | {f['steps']} | {f['wall']:.1f} | {f['rate']:.3g} | {ratio} | {f['searches_per_1000']:.2f} | "
                  f"{f['pairs']:.0f} | {f['touching']:.0f} | {f['broken'][0]} → {f['broken'][1]} |")
        shutil.rmtree(folder, ignore_errors=True)
        if args.baseline:
            plain = f"{SCENES[name]} {COMMON.replace(' -fdem_speed_log', '')} {args.extra}".strip()
            times = {}
            for label, exe in (("baseline", args.baseline), ("this", args.exe)):
                out = f"{folder}-{label}"
                r = subprocess.run([exe] + plain.split() + ["-output_dir", out], env=env, stdout=subprocess.PIPE,
                                   stderr=subprocess.STDOUT, text=True)
                if r.returncode != 0:
                    print(r.stdout[-3000:])
                    sys.exit(f"scene {name} ({label}): exit {r.returncode}")
                with open(os.path.join(out, "summary.json")) as f:
                    summary = json.load(f)
                mech = summary["mechanics"]
                times[label] = (mech["run_s"], mech.get("fracture", {}).get("broken_joints"))
                shutil.rmtree(out, ignore_errors=True)
            (tb, jb), (tt, jt) = times["baseline"], times["this"]
            same = "same broken joints" if jb == jt else f"broken joints differ: {jb} against {jt}"
            print(f"\nwhole run, back to back: {args.baseline} {tb:.1f} s, {args.exe} {tt:.1f} s: "
                  f"{tb / tt:.2f}x ({same})")
        if args.perf:
            print(f"\nprofile of {name} (self time, symbols above 1 %):")
            for line in profile(args.exe, options, env, args.top):
                print(line)


if __name__ == "__main__":
    main()
