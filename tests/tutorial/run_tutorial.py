#!/usr/bin/python3
"""Runs the commands of docs/tutorial-user-mesh.md as they are written, on a coarse mesh.

Every line that starts with ./build/breakout inside a ```sh block of the tutorial is run from the
source folder with the executable path substituted, and with two options appended (the last
occurrence of an option wins, so they override the command's own):
  -mesh_file COARSE.geo   a two-line .geo in a temporary folder, `Mesh.MeshSizeFactor = 3;` and
                          `Include "<the mesh file the command uses>";` (from its -mesh_file, or
                          the mesh_file of its -options_file): the same geometry and physical
                          names with every element size three times larger;
  -output_dir TMP/run-N   a fresh folder per command (not created beforehand).
Checks: exit status 0; summary.json in the output folder; where the run solved the Darcy problem,
p_min and p_max in summary.json within the boundary values [min(P_w, P_o), max(P_w, P_o)] (the
maximum principle of the flow problem, which P1 on a Delaunay-like mesh keeps), and the mass
balance closed; that the tutorial has at least three such commands and runs the three case files
of cases/user-mesh. Python 3 standard library only.

Usage: python3 tests/tutorial/run_tutorial.py --exe build/breakout --source .
       [--full]  as written, no coarse mesh (the tutorial's own numbers; about 10 s)
       [--keep]  keep the temporary folder and print its path
"""
import argparse
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

DOC = os.path.join("docs", "tutorial-user-mesh.md")
CASES = ["cases/user-mesh/darcy.yaml", "cases/user-mesh/fe.yaml", "cases/user-mesh/fdem.yaml"]
PREFIX = "./build/breakout"
COARSE_FACTOR = 3
TIMEOUT_S = 120  # per command; the whole coarse run takes a few seconds


def tutorial_commands(text):
    """The ./build/breakout lines of the ```sh blocks (a trailing backslash continues a line)."""
    commands, fence, pending = [], None, ""
    for raw in text.splitlines():
        line = raw.strip()
        if line.startswith("```"):
            fence = None if fence is not None else (line[3:].strip() or "plain")
            pending = ""
            continue
        if fence != "sh":
            continue
        if pending:
            line = pending + " " + line
            pending = ""
        if line.endswith("\\"):
            pending = line[:-1].rstrip()
            continue
        if line.startswith(PREFIX + " ") or line == PREFIX:
            commands.append(line)
    return commands


def option_value(args, name):
    """The value of the last occurrence of -name in args (None if absent)."""
    value = None
    for i, a in enumerate(args[:-1]):
        if a == name:
            value = args[i + 1]
    return value


def yaml_value(path, key):
    """A top-level `key: value` of a breakout case file (comments stripped)."""
    with open(path) as f:
        for line in f:
            m = re.match(r"^%s:\s*(.*?)\s*(#.*)?$" % re.escape(key), line)
            if m:
                return m.group(1)
    return None


def mesh_file_of(args, source):
    mesh = option_value(args, "-mesh_file")
    if mesh is None:
        options = option_value(args, "-options_file")
        if options is not None:
            mesh = yaml_value(os.path.join(source, options), "mesh_file")
    if not mesh:
        return None
    return mesh if os.path.isabs(mesh) else os.path.join(source, mesh)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--exe", required=True, help="the breakout executable")
    ap.add_argument("--source", required=True, help="the source folder (the commands run there)")
    ap.add_argument("--full", action="store_true", help="no coarse-mesh override")
    ap.add_argument("--keep", action="store_true", help="keep the temporary folder")
    opts = ap.parse_args()
    source = os.path.abspath(opts.source)
    exe = os.path.abspath(opts.exe)
    with open(os.path.join(source, DOC)) as f:
        commands = tutorial_commands(f.read())

    failures = []
    if len(commands) < 3:
        failures.append("%s: only %d ./build/breakout commands in ```sh blocks" % (DOC, len(commands)))
    for case in CASES:
        if not any(case in c for c in commands):
            failures.append("%s: no ```sh command runs %s" % (DOC, case))

    tmp = tempfile.mkdtemp(prefix="breakout-tutorial-")
    t_all = time.time()
    for n, command in enumerate(commands, 1):
        args = shlex.split(command, comments=True)
        args[0] = exe
        out = os.path.join(tmp, "run-%d" % n)
        extra = []
        mesh = mesh_file_of(args, source)
        if not opts.full and mesh and mesh.endswith(".geo"):
            coarse = os.path.join(tmp, "coarse-%d.geo" % n)
            with open(coarse, "w") as f:
                f.write("// %s with every element size x %d (tests/tutorial/run_tutorial.py)\n" % (mesh, COARSE_FACTOR))
                f.write("Mesh.MeshSizeFactor = %d;\nInclude \"%s\";\n" % (COARSE_FACTOR, mesh))
            extra += ["-mesh_file", coarse]
        extra += ["-output_dir", out]
        t0 = time.time()
        try:
            r = subprocess.run(args + extra, cwd=source, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               universal_newlines=True, timeout=TIMEOUT_S)
            rc, log = r.returncode, r.stdout
        except subprocess.TimeoutExpired as e:
            rc, log = "timeout after %d s" % TIMEOUT_S, (e.output or "")
        dt = time.time() - t0
        problems = []
        if rc != 0:
            problems.append("exit status %s" % rc)
        summary_path = os.path.join(out, "summary.json")
        summary = None
        if rc == 0:
            if not os.path.isfile(summary_path):
                problems.append("no summary.json in the output folder")
            else:
                with open(summary_path) as f:
                    summary = json.load(f)
        darcy = (summary or {}).get("darcy")
        p_note = ""
        if darcy and "p_min_Pa" in darcy:
            lo, hi = sorted((darcy["P_w_Pa"], darcy["P_o_Pa"]))
            tol = 1e-9 * max(hi - lo, 1.0)
            if not (lo - tol <= darcy["p_min_Pa"] <= darcy["p_max_Pa"] <= hi + tol):
                problems.append("p %.6g..%.6g Pa outside the boundary values %.6g..%.6g Pa" %
                                (darcy["p_min_Pa"], darcy["p_max_Pa"], lo, hi))
            if not abs(darcy.get("mass_balance", 0.0)) < 1e-8:
                problems.append("mass balance %g" % darcy["mass_balance"])
            p_note = ", p %.4g..%.4g Pa" % (darcy["p_min_Pa"], darcy["p_max_Pa"])
        cells = (summary or {}).get("mesh", {}).get("cells")
        print("[%d/%d] %s\n      %s in %.1f s%s%s" % (n, len(commands), command, "ok" if not problems else "FAILED",
                                                   dt, ", %s cells" % cells if cells else "", p_note))
        if problems:
            failures.append("command %d: %s: %s" % (n, command, "; ".join(problems)))
            lines = log.splitlines()
            errors = [l for l in lines if "error" in l.lower()][:10]
            shown = errors + ["..."] + [l for l in lines if not l.startswith(("-", "#"))][-12:]
            print("      " + "; ".join(problems) + "\n      output (error lines, then the last lines):\n" + "\n".join(shown))
        sys.stdout.flush()

    print("%d commands in %.1f s%s" % (len(commands), time.time() - t_all, " (as written)" if opts.full else
                                       " (mesh sizes x %d)" % COARSE_FACTOR))
    if opts.keep:
        print("kept: " + tmp)
    else:
        shutil.rmtree(tmp, ignore_errors=True)
    if failures:
        print("FAILED:\n  " + "\n  ".join(failures))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
