#!/usr/bin/python3
"""Fuzz harness for breakout's input readers (standard library only).

Generates seeded random cases, runs the breakout executable on each (one process at a time) and
classifies every case:

  valid         exit 0 and the output folder holds summary.json (no staging folder left)
  clean error   non-zero exit below 128, a "breakout: error:" line or at least a message on
                stderr, and nothing written: no output folder, no staging folder .NAME.partial-PID
  crash         killed by a signal, exit code >= 128, or a crash report in the output
                (PETSc's "Caught signal", SEGV, an uncaught C++ exception, a glibc abort ...)
  hang          still running after --timeout seconds (30): the process group is killed
  half-written  an output folder, a staging folder or any other file left behind by a failed run
                (or exit 0 without summary.json, or with a staging folder left)
  silent error  non-zero exit without any message (reported, but does not fail the harness)
  stray output  a valid run that also wrote files outside its output folder (reported only)
  help          exit 0 after printing -help (a mutated input asked for it), nothing written

Inputs it mutates:
  msh      a .msh written by a quick breakout run (msh41/msh22, binary/ASCII) and tests/data's
           degenerate.msh: truncations, byte flips, inserted/deleted spans and lines, numbers
           replaced by extreme ones; given back with -mesh_file
  geo      tests/data/*.geo, the same mutations (no tiny mesh sizes), via -mesh_file
  yaml     cases/{thiem,kirsch,poro-cylinder/c,ucs} case files, with the mutations above and
           deleted/duplicated/swapped lines, values and keys replaced, via -options_file
  options  random values for the options registered in docs/options.md (nan, inf, -inf, -1, 0,
           1e300, -1e300, 1e-300, empty, "abc", wrong enums, broken arrays ...)

Every case runs in its own folder under the work folder (default /tmp/breakout-fuzz-sSEED-PID);
the folders of valid runs and clean errors are removed, the others are kept with the mutated
input, stdout.txt, stderr.txt and repro.sh. Case I of seed S is the same whatever --cases is
(rerun one with --only I). Exit status: 1 if any crash, hang or half-written case, 2 on a harness
error (e.g. the executable cannot produce the seed meshes), 0 otherwise.

Usage:
  python3 tests/fuzz/fuzz_inputs.py --seed 1 --cases 40 --budget 60 \\
      --exe build/breakout --source .
"""
import argparse
import os
import random
import re
import resource
import shlex
import shutil
import signal
import subprocess
import sys
import time

ENV_MPI = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}

# The values the brief names, for every kind of option.
CORE_NASTY = ["nan", "inf", "-inf", "-1", "0", "1", "1e300", "-1e300", "1e-300", "", "abc"]
NASTY_NUM = CORE_NASTY + ["-0", "1e-310", "2", "0.5", "1e6", "-1e6", "1.5.2", "1e", "0x10", "+",
                          "-", "1e308", "1e309", "NaN", "-nan", "Infinity", "1,2", " 1", "1 2"]
NASTY_INT = CORE_NASTY + ["2", "3", "1.5", "2147483647", "2147483648", "-2147483648",
                          "99999999999", "9223372036854775808", "0x7fffffff", "1e3", "08", "-0"]
NASTY_BOOL = ["true", "false", "1", "0", "yes", "no", "TRUE", "maybe", "", "nan", "-1", "abc"]
NASTY_ARRAY = ["1,2", "1,2,3", "nan,inf", "1e300,-1e300", ",", ",,", "1,,2", "abc,1", "1e-300",
               "", "-1", "0", "inf", "0,1,1,1", "1," * 3000 + "1", "1,2,3,4,5,6,7,8,9,10,11"]
NASTY_LABEL_PAIRS = ["bottom:y,left:x", "bottom:y", "left:x", "bottom:q", "nosuch:x", ":", "::",
                     "top:y:-0.01", "top:y:nan", "top:x:1e300", "top:y:abc", "top", "top:y:1:2",
                     "outer:x,outer:y", ",", "bottom:y,bottom:y,bottom:y", "rock:x"]
# Exact-zero / tiny / huge numbers for numeric tokens inside files. The .geo set has no tiny
# positive values: a mesh size of 1e-300 in a user's .geo is a legitimately enormous mesh.
FILE_NUMS = ["nan", "inf", "-inf", "-1", "0", "1", "1e300", "-1e300", "1e-300", "abc", "",
             "2147483647", "2147483648", "-2147483648", "99999999999", "4294967295", "1e19",
             "-0", "0.0", "3", "7", "1.5", "-"]
GEO_NUMS = ["nan", "inf", "-inf", "-1", "0", "1", "1e300", "-1e300", "abc", "", "2147483647",
            "99999999999", "-0", "3", "7", "1.5", "-", "1e6"]

# Quick cases: the case file, overrides that make its mesh coarse, whether it runs the FDEM.
BASES = {
    "thiem": ("cases/thiem/thiem.yaml", ["-mesh_h_well", "0.2", "-mesh_h_outer", "0.4"], False),
    "kirsch": ("cases/kirsch/kirsch.yaml", ["-mesh_h_well", "0.2", "-mesh_h_outer", "0.4"], True),
    "poro-c": ("cases/poro-cylinder/c.yaml", ["-mesh_h_well", "0.2", "-mesh_h_outer", "0.4"], True),
    "ucs": ("cases/ucs/ucs.yaml", ["-mesh_h", "0.01"], True),
}
# Bounds on an FDEM run (no monitor, no series, a step cap); placed before the fuzzed options so
# that a fuzzed value of one of them wins.
FDEM_BOUNDS = ["-fdem_monitor_seconds", "0", "-output_series_every", "0", "-fdem_max_steps", "2000"]

# A few of the PETSc options breakout passes through (docs/options.md, last section).
PASSTHROUGH = {
    "darcy_ksp_type": ("enum", ["preonly", "cg", "gmres", "abc", ""]),
    "darcy_pc_type": ("enum", ["lu", "gamg", "hypre", "jacobi", "none", "abc", ""]),
    "darcy_ksp_rtol": ("real", None),
    "darcy_pc_factor_mat_solver_type": ("enum", ["mumps", "petsc", "superlu", "abc"]),
    "mech_ksp_type": ("enum", ["preonly", "cg", "abc"]),
    "mech_pc_type": ("enum", ["lu", "gamg", "abc"]),
    "fdem_ts_max_steps": ("int", None),
}
ARRAY_OPTS = {"darcy_k_region_names", "darcy_k_region_values", "darcy_k_layer_bounds",
              "darcy_k_layer_values", "darcy_k_inclusion_x", "darcy_k_inclusion_y",
              "darcy_k_inclusion_r", "darcy_k_inclusion_k", "load_fix_points", "load_schedule"}
PAIR_OPTS = {"load_rollers", "load_velocity"}
# The harness owns the output folder.
SKIP_OPTS = {"output_dir"}

CRASH_RE = re.compile(r"Caught signal|SEGV|Segmentation|Process received signal|terminate called|"
                      r"AddressSanitizer|double free|free\(\): |corrupted |stack smashing|"
                      r"Floating point exception|Illegal instruction|Bus error|core dumped")


def parse_options(source):
    """name -> (kind, choices, default) from the tables of docs/options.md."""
    opts = {}
    path = os.path.join(source, "docs", "options.md")
    row = re.compile(r"^\|\s*`-([A-Za-z0-9_]+)`\s*\|\s*(.*?)\s*\|\s*(.*)\|\s*$")
    with open(path, encoding="utf-8") as f:
        for line in f:
            m = row.match(line)
            if not m:
                continue
            name, default, meaning = m.group(1), m.group(2).strip("`"), m.group(3)
            if name in SKIP_OPTS:
                continue
            choices = None
            one_of = re.search(r"One of (.*)$", meaning)
            if one_of:
                choices = re.findall(r"`([^`]+)`", one_of.group(1))
            if name == "fdem_joint_law":
                kind, choices = "enum", ["elastic", "munjiza-mixed"]
            elif choices:
                kind = "enum"
            elif default in ("TRUE", "FALSE"):
                kind = "bool"
            elif name in PAIR_OPTS:
                kind = "pairs"
            elif name in ARRAY_OPTS:
                kind = "array"
            elif default == "(none)":
                kind = "string"
            elif re.fullmatch(r"-?\d+", default):
                kind = "int"
            elif re.fullmatch(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?", default):
                kind = "real"
            else:
                kind = "string"
            opts[name] = (kind, choices, default)
    if len(opts) < 20:
        raise RuntimeError("found only %d options in %s" % (len(opts), path))
    return opts


def string_values(name):
    if name == "mesh_file":
        return ["abc", "", ".", "/dev/null", "/nonexistent/x.msh", "x.geo", "x.msh", "@MSH", "@GEO",
                "@YAML", "@MSH22"]
    if name == "darcy_k_file":
        return ["abc", "", ".", "/dev/null", "x.h5", "@MSH", "@YAML"]
    if name == "darcy_flux_label":
        return ["well", "outer", "rock", "abc", "", "nan"]
    if name == "output_profile":
        return ["p.csv", "", "abc", "../up.csv", "sub/p.csv", ".", "..", "summary.json",
                "mesh.msh", "a" * 300]
    if name == "output_case":
        return ["abc", "", "a/b", "..", ".", "nan", "x" * 300]
    if name.startswith("mesh_label_"):
        return ["well", "outer", "rock", "top", "abc", "", "1", "nan"]
    return CORE_NASTY + ["x" * 300, "."]


def option_value(rng, name, kind, choices, default):
    if rng.random() < 0.4:
        return rng.choice(CORE_NASTY)
    if kind == "enum":
        c = rng.choice(choices)
        return rng.choice([c, c, c.upper(), c[:-1], c + "x", "abc", "", "nan", "1"])
    if kind == "bool":
        return rng.choice(NASTY_BOOL)
    if kind == "int":
        if rng.random() < 0.3 and re.fullmatch(r"-?\d+", default):
            return str(int(default) + rng.choice([-2, -1, 1, 2]))
        return rng.choice(NASTY_INT)
    if kind == "real":
        try:
            d = float(default)
        except ValueError:
            d = 0.0
        if rng.random() < 0.3 and d != 0.0:
            return repr(d * rng.choice([0.5, 2.0, 10.0, -1.0, 1e-3]))
        return rng.choice(NASTY_NUM)
    if kind == "array":
        if name == "darcy_k_region_names":
            return rng.choice(["rock", "damaged,intact", "nosuch", "rock,rock", "", ",", "well"])
        return rng.choice(NASTY_ARRAY)
    if kind == "pairs":
        return rng.choice(NASTY_LABEL_PAIRS)
    return rng.choice(string_values(name))


# ---------------------------------------------------------------------------- byte mutations
def m_truncate(rng, data, text):
    if not data:
        return data, "truncate(empty)"
    if rng.random() < 0.4:
        ends = [m.end() for m in re.finditer(rb"\n", data)]
        if ends:
            at = rng.choice(ends)
            return data[:at], "truncate@line-end %d" % at
    at = rng.randrange(len(data))
    return data[:at], "truncate@%d" % at


def m_flip(rng, data, text):
    if not data:
        return data, "flip(empty)"
    b = bytearray(data)
    n = rng.choice([1, 1, 2, 3, 8, 32])
    where = []
    for _ in range(n):
        i = rng.randrange(len(b))
        r = rng.random()
        if r < 0.4:
            b[i] ^= 1 << rng.randrange(8)
        elif r < 0.7:
            b[i] = rng.choice(b"\x00\n\r\t -+.0123456789eE{}()\"$:#,;=[]'\\\xff")
        else:
            b[i] = rng.randrange(256)
        where.append(i)
    return bytes(b), "flip %d byte(s) at %s" % (n, ",".join(map(str, sorted(where)[:6])))


def m_insert(rng, data, text):
    i = rng.randrange(len(data) + 1)
    r = rng.random()
    if r < 0.4 and data:
        a = rng.randrange(len(data))
        chunk = data[a:a + rng.randrange(1, 200)] * rng.choice([1, 2, 10])
    elif r < 0.7:
        chunk = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 64)))
    else:
        chunk = rng.choice([b"\x00", b"\n", b"\"", b"{", b"}", b"$EndNodes\n", b"$Nodes\n",
                            b"$EndElements\n", b": ", b"- ", b"---\n", b"&a ", b"*a", b"%YAML 1.1\n",
                            b"\xef\xbb\xbf", b"\t", b"\r\n"])
    return data[:i] + chunk + data[i:], "insert %d byte(s) at %d" % (len(chunk), i)


def m_delete_span(rng, data, text):
    if not data:
        return data, "delete(empty)"
    a = rng.randrange(len(data))
    n = rng.choice([1, 4, 16, 100, 1000])
    return data[:a] + data[a + n:], "delete %d byte(s) at %d" % (n, a)


def _lines(data):
    return data.splitlines(keepends=True)


def m_delete_line(rng, data, text):
    ls = _lines(data)
    if not ls:
        return data, "delete-line(empty)"
    i = rng.randrange(len(ls))
    return b"".join(ls[:i] + ls[i + 1:]), "delete line %d" % (i + 1)


def m_dup_line(rng, data, text):
    ls = _lines(data)
    if not ls:
        return data, "dup-line(empty)"
    i = rng.randrange(len(ls))
    k = rng.choice([1, 1, 2, 50])
    return b"".join(ls[:i] + [ls[i]] * (k + 1) + ls[i + 1:]), "duplicate line %d x%d" % (i + 1, k)


def m_swap_lines(rng, data, text):
    ls = _lines(data)
    if len(ls) < 2:
        return data, "swap(short)"
    i, j = rng.sample(range(len(ls)), 2)
    ls[i], ls[j] = ls[j], ls[i]
    return b"".join(ls), "swap lines %d,%d" % (i + 1, j + 1)


NUM_RE = re.compile(rb"(?<![A-Za-z_])-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?")


def make_number_mutator(values):
    def m_number(rng, data, text):
        ms = list(NUM_RE.finditer(data))
        if not ms:
            return data, "number(none)"
        m = rng.choice(ms)
        v = rng.choice(values).encode()
        return data[:m.start()] + v + data[m.end():], "number %r@%d -> %r" % (
            m.group().decode(), m.start(), v.decode())
    return m_number


def make_yaml_mutators(opts):
    names = sorted(opts)

    def m_value(rng, data, text):
        ls = _lines(data)
        idx = [i for i, l in enumerate(ls) if re.match(rb"^[A-Za-z_]+\s*:", l)]
        if not idx:
            return data, "value(none)"
        i = rng.choice(idx)
        key = ls[i].split(b":", 1)[0]
        k = opts.get(key.decode(errors="replace"))
        v = option_value(rng, key.decode(), *k) if k else rng.choice(CORE_NASTY)
        quoted = rng.choice(["%s", "%s", "'%s'", "\"%s\"", "[%s]", "{a: %s}"]) % v
        ls[i] = key + b": " + quoted.encode() + b"\n"
        return b"".join(ls), "value of %s -> %r" % (key.decode(errors="replace"), quoted)

    def m_key(rng, data, text):
        ls = _lines(data)
        idx = [i for i, l in enumerate(ls) if re.match(rb"^[A-Za-z_]+\s*:", l)]
        if not idx:
            return data, "key(none)"
        i = rng.choice(idx)
        old, rest = ls[i].split(b":", 1)
        new = rng.choice(names + ["", "abc", "help", "options_file", "-mesh_h", "mesh_h_well x"])
        ls[i] = new.encode() + b":" + rest
        return b"".join(ls), "key %s -> %r" % (old.decode(errors="replace"), new)

    def m_add(rng, data, text):
        name = rng.choice(names)
        v = option_value(rng, name, *opts[name])
        ls = _lines(data)
        i = rng.randrange(len(ls) + 1)
        ls.insert(i, ("%s: %s\n" % (name, v)).encode())
        return b"".join(ls), "add line %d '%s: %s'" % (i + 1, name, v[:40])

    return [m_value, m_key, m_add]


BYTE_MUTATORS = [m_truncate, m_truncate, m_flip, m_flip, m_flip, m_insert, m_delete_span]
LINE_MUTATORS = [m_delete_line, m_dup_line, m_swap_lines]


def mutate(rng, data, mutators):
    notes = []
    for _ in range(rng.choice([1, 1, 1, 2, 3])):
        data, note = rng.choice(mutators)(rng, data, True)
        notes.append(note)
    return data, "; ".join(notes)


# ---------------------------------------------------------------------------- running
def limit_child(mem_mb):
    def pre():
        os.setsid()
        if mem_mb > 0:
            lim = mem_mb * 1024 * 1024
            resource.setrlimit(resource.RLIMIT_AS, (lim, lim))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    return pre


def run_exe(cmd, cwd, timeout, mem_mb, out_path, err_path, exe_wait=300):
    env = dict(os.environ)
    for k, v in ENV_MPI.items():
        env.setdefault(k, v)
    with open(out_path, "wb") as fo, open(err_path, "wb") as fe:
        # The executable may be relinked under us (ETXTBSY, EACCES, ENOENT for a moment): wait.
        deadline = time.monotonic() + exe_wait
        while True:
            try:
                p = subprocess.Popen(cmd, cwd=cwd, stdin=subprocess.DEVNULL, stdout=fo, stderr=fe, env=env,
                                     preexec_fn=limit_child(mem_mb))
                break
            except OSError as e:
                if time.monotonic() > deadline:
                    raise SystemExit("fuzz_inputs: cannot start %s: %s" % (cmd[0], e))
                time.sleep(2)
        t0 = time.monotonic()
        timed_out = False
        try:
            rc = p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            timed_out = True
            for sig in (signal.SIGTERM, signal.SIGKILL):
                try:
                    os.killpg(p.pid, sig)
                except ProcessLookupError:
                    break
                try:
                    p.wait(timeout=3)
                    break
                except subprocess.TimeoutExpired:
                    continue
            rc = p.wait()
    # Whatever the run forked (an MPI singleton's daemon) goes with it.
    try:
        os.killpg(p.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    return rc, timed_out, time.monotonic() - t0


def read_text(path, limit=2_000_000):
    with open(path, "rb") as f:
        return f.read(limit).decode("utf-8", errors="replace")


def classify(rc, timed_out, out, err, run_dir, out_dir, left_in_case):
    """Returns (category, detail)."""
    text = out + "\n" + err
    leaf = os.path.basename(out_dir)
    left = sorted(os.listdir(run_dir)) + left_in_case
    staging = [n for n in left if n.startswith("." + leaf + ".partial")]
    extra = ""
    if left:
        extra = "; left behind: " + ", ".join(left[:6])
    if timed_out:
        return "hang", "killed after the timeout" + extra
    if rc < 0:
        try:
            sname = signal.Signals(-rc).name
        except ValueError:
            sname = "signal %d" % -rc
        return "crash", "killed by %s" % sname + extra
    m = CRASH_RE.search(text)
    if rc >= 128:
        return "crash", "exit code %d%s%s" % (rc, " (%s)" % m.group() if m else "", extra)
    if m:
        return "crash", "exit code %d with '%s' in the output%s" % (rc, m.group(), extra)
    if rc == 0:
        if staging or left_in_case:
            return "half-written", "exit 0 but" + extra
        if os.path.isfile(os.path.join(out_dir, "summary.json")):
            stray = [n for n in left if n != leaf]
            if stray:
                return "stray output", "exit 0, files outside the output folder: " + ", ".join(stray[:6])
            return "valid", ""
        if not os.path.exists(out_dir) and re.search(r"^\s*-mesh_geometry <", out, re.M):
            return "help", "exit 0 after printing the help (a 'help' option), no run"
        return "half-written", "exit 0 without %s/summary.json%s" % (leaf, extra)
    if left:
        return "half-written", "exit code %d%s" % (rc, extra)
    if "breakout: error:" in text:
        return "clean error", "breakout"
    if "PETSC ERROR" in err:
        return "clean error", "petsc"
    if err.strip():
        return "clean error", "other"
    return "silent error", "exit code %d and nothing on stderr" % rc


NOISE_RE = re.compile(r"Configure options|^-+$|^\[0\]PETSC ERROR: -+|See https://petsc|Petsc Release|"
                      r"ORTE_ERROR_LOG|named vm by|^#|^\s*$")


def last_lines(out, err, n=5):
    lines = [l for l in (err.splitlines() + (out.splitlines() if not err.strip() else []))
             if not NOISE_RE.search(l)]
    key = [l for l in lines if "breakout: error" in l or CRASH_RE.search(l)]
    res = []
    for l in key[:2] + lines[-(n - min(2, len(key))):]:
        if l not in res:
            res.append(l[:300])
    return res


class Harness:
    def __init__(self, args):
        self.a = args
        self.exe = os.path.abspath(args.exe)
        self.src = os.path.abspath(args.source)
        self.opts = parse_options(self.src)
        self.root = os.path.abspath(args.work_dir or os.path.join(
            "/tmp", "breakout-fuzz-s%d-%d" % (args.seed, os.getpid())))
        self.seeds = {}
        self.has_unused_opt = False
        self.yaml_mut = make_yaml_mutators(self.opts)
        os.makedirs(self.root, exist_ok=True)

    # ---- seed inputs
    def make_seeds(self):
        sd = os.path.join(self.root, "seeds")
        os.makedirs(sd, exist_ok=True)
        plan = [
            ("thiem-msh41-bin.msh", "thiem", []),
            ("thiem-msh41-ascii.msh", "thiem", ["-mesh_binary", "false"]),
            ("thiem-msh22-ascii.msh", "thiem", ["-mesh_format", "msh22", "-mesh_binary", "false"]),
            ("thiem-msh22-bin.msh", "thiem", ["-mesh_format", "msh22"]),
            ("poro-c-msh41-ascii.msh", "poro-c", ["-mesh_binary", "false"]),
        ]
        for fname, base, extra in plan:
            yaml, coarse, fdem = BASES[base]
            out_dir = os.path.join(sd, "run-" + fname[:-4])
            cmd = [self.exe, "-options_file", os.path.join(self.src, yaml)] + coarse + \
                (FDEM_BOUNDS if fdem else []) + extra + ["-output_fields", "false", "-output_dir", out_dir]
            rc, to, _ = run_exe(cmd, sd, self.a.timeout, self.a.mem_mb,
                                os.path.join(sd, "seed.out"), os.path.join(sd, "seed.err"))
            msh = os.path.join(out_dir, "mesh.msh")
            if rc != 0 or not os.path.isfile(msh):
                sys.stderr.write("fuzz_inputs: the seed run for %s failed (exit %s):\n  %s\n%s\n" % (
                    fname, rc, " ".join(map(shlex.quote, cmd)), read_text(os.path.join(sd, "seed.err"))[-2000:]))
                raise SystemExit(2)
            shutil.copyfile(msh, os.path.join(sd, fname))
            shutil.rmtree(out_dir)
            self.seeds[fname] = (os.path.join(sd, fname), base)
        self.seeds["degenerate.msh"] = (os.path.join(self.src, "tests/data/degenerate.msh"), "thiem")

    # ---- one case: (label, base args, mutated files {name: bytes}, extra args)
    def build_case(self, rng):
        kind = rng.choices(["msh", "geo", "yaml", "options"], weights=[30, 15, 25, 30])[0]
        files = {}
        if kind == "msh":
            names = sorted(self.seeds)
            sname = rng.choice(names)
            path, base = self.seeds[sname]
            data = open(path, "rb").read()
            muts = BYTE_MUTATORS + LINE_MUTATORS + [make_number_mutator(FILE_NUMS)] * 3
            data, note = mutate(rng, data, muts)
            files["input.msh"] = data
            yaml, coarse, fdem = BASES[base]
            args = ["-options_file", os.path.join(self.src, yaml)] + (FDEM_BOUNDS if fdem else []) + \
                ["-mesh_file", "@input.msh"]
            label = "msh %s: %s" % (sname, note)
        elif kind == "geo":
            geo = rng.choice(["two_rings.geo", "square4.geo", "broken.geo"])
            data = open(os.path.join(self.src, "tests/data", geo), "rb").read()
            muts = BYTE_MUTATORS + LINE_MUTATORS + [make_number_mutator(GEO_NUMS)] * 2
            data, note = mutate(rng, data, muts)
            files["input.geo"] = data
            if geo == "square4.geo":
                yaml, _, _ = BASES["ucs"]
                args = ["-options_file", os.path.join(self.src, yaml)] + FDEM_BOUNDS
            else:
                yaml, _, _ = BASES["thiem"]
                args = ["-options_file", os.path.join(self.src, yaml)]
                if geo == "two_rings.geo":
                    args += ["-mesh_label_well", "borehole", "-mesh_label_outer", "farfield"]
            args += ["-mesh_file", "@input.geo"]
            label = "geo %s: %s" % (geo, note)
        elif kind == "yaml":
            base = rng.choice(sorted(BASES))
            yaml, coarse, fdem = BASES[base]
            data = open(os.path.join(self.src, yaml), "rb").read()
            muts = BYTE_MUTATORS + LINE_MUTATORS * 2 + self.yaml_mut * 3 + [make_number_mutator(FILE_NUMS)] * 2
            data, note = mutate(rng, data, muts)
            files["case.yaml"] = data
            args = ["-options_file", "@case.yaml"] + coarse + (FDEM_BOUNDS if fdem else [])
            args += self.warn_unused(rng)
            label = "yaml %s: %s" % (yaml, note)
        else:
            base = rng.choice(sorted(BASES))
            yaml, coarse, fdem = BASES[base]
            args = ["-options_file", os.path.join(self.src, yaml)] + coarse + self.warn_unused(rng)
            names = sorted(self.opts)
            picked = []
            for _ in range(rng.choice([1, 1, 2, 3])):
                if rng.random() < 0.08:
                    name = rng.choice(sorted(PASSTHROUGH))
                    k, ch = PASSTHROUGH[name]
                    v = option_value(rng, name, k, ch or [""], "0")
                else:
                    name = rng.choice(names)
                    v = option_value(rng, name, *self.opts[name])
                if v.startswith("@"):
                    v = self.seed_file_value(v, files)
                picked.append((name, v))
            if fdem or any(n == "mech" and v == "fdem" for n, v in picked):
                args += FDEM_BOUNDS
            for name, v in picked:
                if rng.random() < 0.05:
                    args += ["-" + name]           # an option without its value
                else:
                    args += ["-" + name, v]
            label = "options %s: %s" % (base, " ".join("-%s %s" % (n, shlex.quote(v)[:60]) for n, v in picked))
        return kind, label, args, files

    def warn_unused(self, rng):
        """Most option and YAML cases let an unread option pass with a warning (where the executable
        has -unused_options), so that the value readers behind it are reached."""
        return ["-unused_options", "warn"] if rng.random() < 0.6 and self.has_unused_opt else []

    def seed_file_value(self, v, files):
        src = {"@MSH": self.seeds["thiem-msh41-bin.msh"][0], "@MSH22": self.seeds["thiem-msh22-ascii.msh"][0],
               "@GEO": os.path.join(self.src, "tests/data/two_rings.geo"),
               "@YAML": os.path.join(self.src, "cases/thiem/thiem.yaml")}[v]
        name = "given" + os.path.splitext(src)[1]
        files[name] = open(src, "rb").read()
        return "@" + name

    def run_case(self, index):
        rng = random.Random(self.a.seed * 1_000_003 + index)
        kind, label, args, files = self.build_case(rng)
        cdir = os.path.join(self.root, "case-%04d" % index)
        if os.path.exists(cdir):
            shutil.rmtree(cdir)
        run_dir = os.path.join(cdir, "run")
        os.makedirs(run_dir)
        for name, data in files.items():
            with open(os.path.join(cdir, name), "wb") as f:
                f.write(data)
        args = [os.path.join(cdir, a[1:]) if a.startswith("@") and a[1:] in files else a for a in args]
        out_dir = os.path.join(run_dir, "out")
        cmd = [self.exe] + args + ["-output_dir", out_dir]
        expected = set(files) | {"run"}
        out_p, err_p = os.path.join(self.root, ".stdout"), os.path.join(self.root, ".stderr")
        rc, timed_out, wall = run_exe(cmd, run_dir, self.a.timeout, self.a.mem_mb, out_p, err_p)
        left_in_case = sorted(set(os.listdir(cdir)) - expected)
        out, err = read_text(out_p), read_text(err_p)
        cat, detail = classify(rc, timed_out, out, err, run_dir, out_dir, left_in_case)
        shutil.move(out_p, os.path.join(cdir, "stdout.txt"))
        shutil.move(err_p, os.path.join(cdir, "stderr.txt"))
        env = " ".join("%s=%s" % kv for kv in ENV_MPI.items())
        cmdline = "cd %s && %s %s" % (shlex.quote(run_dir), env, " ".join(shlex.quote(c) for c in cmd))
        with open(os.path.join(cdir, "repro.sh"), "w") as f:
            f.write("#!/bin/sh\n# fuzz_inputs.py --seed %d --only %d: %s\n# %s: %s\n"
                    "# (clears run/ first: a rerun must start from an empty folder)\n"
                    "rm -rf %s && mkdir -p %s && %s\n" % (
                        self.a.seed, index, label, cat, detail, shlex.quote(run_dir),
                        shlex.quote(run_dir), cmdline))
        return dict(index=index, kind=kind, label=label, cat=cat, detail=detail, rc=rc, wall=wall,
                    cmdline=cmdline, dir=cdir, tail=last_lines(out, err))

    def main(self):
        t0 = time.monotonic()
        if not os.access(self.exe, os.X_OK):
            sys.stderr.write("fuzz_inputs: no executable %s\n" % self.exe)
            return 2
        exe_mtime = os.stat(self.exe).st_mtime
        if self.a.snapshot:
            # A private copy: the results stay those of one binary even if build/ is relinked.
            snap = os.path.join(self.root, "breakout")
            shutil.copy2(self.exe, snap)
            self.exe, exe_mtime = snap, os.stat(snap).st_mtime
        sd = os.path.join(self.root, "seeds")
        os.makedirs(sd, exist_ok=True)
        run_exe([self.exe, "-help"], sd, self.a.timeout, self.a.mem_mb, os.path.join(sd, "help.out"),
                os.path.join(sd, "help.err"))
        self.has_unused_opt = "-unused_options" in read_text(os.path.join(sd, "help.out"))
        self.make_seeds()
        indices = self.a.only if self.a.only else list(range(self.a.cases))
        results, skipped = [], 0
        for n, i in enumerate(indices):
            if time.monotonic() - t0 >= self.a.budget:
                skipped = len(indices) - n
                break
            r = self.run_case(i)
            results.append(r)
            if r["cat"] in ("valid", "clean error", "help"):
                shutil.rmtree(r["dir"])
            if self.a.verbose:
                print("case %4d %-12s %5.1fs %s" % (i, r["cat"], r["wall"], r["label"][:150]), flush=True)
        shutil.rmtree(os.path.join(self.root, "seeds"), ignore_errors=True)
        elapsed = time.monotonic() - t0
        return self.report(results, skipped, elapsed, exe_mtime)

    def report(self, results, skipped, elapsed, exe_mtime):
        cats = ["valid", "clean error", "help", "crash", "hang", "half-written", "silent error", "stray output"]
        count = {c: 0 for c in cats}
        sub = {}
        by_kind = {}
        for r in results:
            count[r["cat"]] += 1
            if r["cat"] == "clean error":
                sub[r["detail"]] = sub.get(r["detail"], 0) + 1
            by_kind.setdefault(r["kind"], {c: 0 for c in cats})[r["cat"]] += 1
        bad = [r for r in results if r["cat"] not in ("valid", "clean error", "help")]
        for r in bad:
            print("%s case %d [%s] %s; %.1f s" % (r["cat"].upper(), r["index"], r["label"][:300],
                                                   r["detail"], r["wall"]))
            print("  reproduce: %s" % r["cmdline"])
            print("  kept in %s (input, stdout.txt, stderr.txt, repro.sh)" % r["dir"])
            for l in r["tail"]:
                print("  | " + l)
        groups = {}
        for r in bad:
            key = [l for l in r["tail"] if "breakout: error" in l or CRASH_RE.search(l)]
            sig = re.sub(r"\[vm:\d+\]|\d+", "N", key[0])[:120] if key else r["detail"].split(";")[0]
            groups.setdefault((r["cat"], r["kind"], sig), []).append(r["index"])
        if groups:
            print("distinct failures (category, input, first telling line: cases):")
            for (cat, kind, sig), idx in sorted(groups.items()):
                print("  %s, %s, %s: %s" % (cat, kind, sig, ",".join(map(str, idx))))
        print("breakout fuzz: seed %d, %d case(s) run%s in %.1f s, executable %s" % (
            self.a.seed, len(results), " (%d not run: budget %g s spent)" % (skipped, self.a.budget)
            if skipped else "", elapsed, self.exe))
        for c in cats:
            extra = ""
            if c == "clean error" and sub:
                extra = "  (%s)" % ", ".join("%s: %d" % (k, sub[k]) for k in sorted(sub))
            print("  %-13s %5d%s" % (c, count[c], extra))
        print("  by input: " + "; ".join(
            "%s %s" % (k, " ".join("%d %s" % (v[c], c) for c in cats if v[c]))
            for k, v in sorted(by_kind.items())))
        if os.path.exists(self.exe) and os.stat(self.exe).st_mtime != exe_mtime:
            print("  note: the executable changed during the run (rebuilt); rerun for consistent results")
        if bad:
            print("kept cases under %s" % self.root)
        else:
            shutil.rmtree(self.root, ignore_errors=True)
        failing = count["crash"] + count["hang"] + count["half-written"]
        return 1 if failing else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cases", type=int, default=40)
    ap.add_argument("--budget", type=float, default=60.0,
                    help="seconds: no new case starts after this (a running one finishes or times out)")
    ap.add_argument("--exe", default="build/breakout")
    ap.add_argument("--source", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
    ap.add_argument("--timeout", type=float, default=30.0, help="seconds before a case counts as a hang")
    ap.add_argument("--mem-mb", type=int, default=3072, help="address-space limit of each run (0: none)")
    ap.add_argument("--work-dir", help="folder for the cases (default /tmp/breakout-fuzz-sSEED-PID)")
    ap.add_argument("--only", type=lambda s: [int(x) for x in s.split(",")],
                    help="run only these case indices (comma-separated), e.g. to reproduce one")
    ap.add_argument("--snapshot", action="store_true",
                    help="run a copy of the executable made at the start (kept with the cases it fails on)")
    ap.add_argument("-v", "--verbose", action="store_true", help="one line per case")
    a = ap.parse_args()
    return Harness(a).main()


if __name__ == "__main__":
    sys.exit(main())
