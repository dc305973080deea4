#!/usr/bin/python3
"""Write docs/options.md from `breakout -help` (every breakout option, its default and help text).
Usage: python3 scripts/options_md.py build/breakout > docs/options.md
A test (Cli.EveryOptionIsDocumented) checks that the file lists every option -help prints."""
import re
import subprocess
import sys

out = subprocess.run([sys.argv[1], "-help"], capture_output=True, text=True).stdout
groups = {"mesh": "Geometry and mesh (`-mesh_`)", "darcy": "Darcy flow and permeability (`-darcy_`)",
          "mech": "Mechanics and rock (`-mech`, `-mech_`)", "load": "Mechanical loads (`-load_`)",
          "fdem": "Explicit FDEM (`-fdem_`)", "couple": "Coupling (`-couple_`)", "output": "Output (`-output_`)",
          "checkpoint": "Checkpoint and restart (`-checkpoint_`, `-restart`; docs/checkpoint.md)",
          "unused": "The run (`-unused_options`, `-quiet`)"}
rows = {g: [] for g in groups}
pat = re.compile(r"^\s+-((mesh|darcy|output|mech|load|fdem|couple|checkpoint|restart|unused|quiet)(?:_\w+)?)(?::)?\s*<([^>]*)>:?\s*(.*?)\s*\(\)\s*$")
for line in out.splitlines():
    m = pat.match(line)
    if not m:
        continue
    name, group, default, text = m.groups()
    group = "unused" if group == "quiet" else "checkpoint" if group == "restart" else group
    default = default.split(":")[0].replace("now", "").strip()
    if default.startswith("string1"):
        default = ""
    choices = ""
    if "(choose one of)" in text:
        text, choices = text.split("(choose one of)")
        choices = ", ".join("`%s`" % c for c in choices.split())
    if name.endswith(("_x", "_y", "_r", "_k", "_bounds", "_values", "_points", "_schedule")) and default in ("0.", "0"):
        default = "(none)"
    rows[group].append((name, default or "(none)", text.strip(), choices))

print("# breakout options\n")
print("Generated from `breakout -help` by `scripts/options_md.py`; a test checks that every option is here.")
print("Every option can be set in a case file (YAML, key without the dash) or on the command line, which wins.")
print("Units are SI. Array options take comma-separated values (`-darcy_k_layer_values 1e-13,1e-15`).\n")
for g, title in groups.items():
    print("## %s\n" % title)
    print("| option | default | meaning |")
    print("|---|---|---|")
    for name, default, text, choices in rows[g]:
        print("| `-%s` | %s | %s%s |" % (name, "`%s`" % default if default != "(none)" else default,
                                       text.replace("|", "\\|"), (". One of " + choices + ".") if choices else ""))
    print()
print("""## PETSc options that breakout passes through

- The Darcy linear solver has the prefix `darcy_`: `-darcy_ksp_type`, `-darcy_pc_type`, `-darcy_ksp_rtol`
  (default 1e-10), `-darcy_ksp_monitor`, `-darcy_ksp_converged_reason`, `-darcy_snes_view`, ... The default is
  MUMPS LU (`-darcy_ksp_type preonly -darcy_pc_type lu -darcy_pc_factor_mat_solver_type mumps`). Choosing an
  iterative preconditioner without a Krylov method (e.g. only `-darcy_pc_type gamg`) selects CG.
  `-darcy_pc_type hypre` is BoomerAMG.
- The static FE mechanics (`-mech fe`) has the prefix `mech_`: `-mech_ksp_type`, `-mech_pc_type`, ... (default
  MUMPS LU as for Darcy). The FDEM's TS has the prefix `fdem_` (`-fdem_ts_monitor`, `-fdem_ts_max_steps`).
- `-dm_view`, `-log_view` (stages `breakout: mesh`, `setup`, `solve`, `mechanics`, `output`), `-options_left` (the cases set
  it: PETSc lists the options at the end), `-help`.
- An option that nothing reads stops the run with its name and the closest registered option: breakout's own
  options right after they are read (before the mesh), a PETSc object's (`-darcy_ksp_*`, `-mech_pc_*`,
  `-fdem_ts_*`, `-dm_*`) once that object has read its options (before the first solve or step).
  `-unused_options warn` turns this into a warning.
- `-dm_plex_gmsh_use_regions` is set by breakout (one DMPlex label per gmsh physical name).
""")
