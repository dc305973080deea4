#!/usr/bin/env bash
# Coupling benchmark: the TWC scene (cases/twc) with the analytic Thiem field (the baseline) and
# with the two-way Darcy coupling under three linear solvers, one after the other in this script
# (the machine is noisy: compare within a run). Prints a CSV: the onset, the flow re-solves, the
# time in the coupling and in SNESSolve, their share of the FDEM run, and the run's wall time
# against the Thiem run's.
# Usage: bench/run_coupling_bench.sh BUILD_DIR [MESH_H_WELL]   -> bench/out/coupling.csv
#   MESH_H_WELL: 3e-3 by default (about 2 min a run); 1.5e-3 is the case (about 6 min a run).
set -euo pipefail
BUILD=${1:-build}
H=${2:-3e-3}
OUT=bench/out
mkdir -p "$OUT"
CSV=$OUT/coupling.csv
declare -a NAMES=("thiem" "darcy-mumps" "darcy-hypre" "darcy-gamg-sor")
declare -a ARGS=("-couple_flow thiem"
                 "-couple_flow darcy"
                 "-couple_flow darcy -darcy_ksp_type cg -darcy_pc_type hypre -darcy_ksp_rtol 1e-10"
                 "-couple_flow darcy -darcy_ksp_type cg -darcy_pc_type gamg -darcy_ksp_rtol 1e-10 -darcy_mg_levels_ksp_type richardson -darcy_mg_levels_pc_type sor")
echo "mesh_h_well_m,run,onset_MPa,resolves,coupling_s,solve_s,run_s,coupling_share,run_s_over_thiem,triangle_steps_per_s" > "$CSV"
BASE=""
for i in "${!NAMES[@]}"; do
  D=$OUT/coupling-${NAMES[$i]}
  # shellcheck disable=SC2086
  "$BUILD/breakout" -options_file cases/twc/twc.yaml -mesh_h_well "$H" -output_series_every 0 -fdem_monitor_seconds 0 \
    ${ARGS[$i]} -output_dir "$D" > "$D.log" 2>&1 || { echo "run ${NAMES[$i]} failed: see $D.log"; exit 1; }
  ROW=$(/usr/bin/python3 - "$D/summary.json" "$H" "${NAMES[$i]}" "$BASE" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
m = s["mechanics"]
c = m.get("coupling", {})
onset = m["fracture"].get("onset_confinement_Pa", float("nan")) / 1e6
base = float(sys.argv[4]) if sys.argv[4] else m["run_s"]
print("%s,%s,%.4g,%d,%.3g,%.3g,%.4g,%.4f,%.3f,%.4g" % (sys.argv[2], sys.argv[3], onset, c.get("resolves", 0),
      c.get("coupling_seconds", 0), c.get("solve_seconds", 0), m["run_s"], c.get("share_of_run", 0),
      m["run_s"] / base, m["triangle_steps_per_s"]))
EOF
)
  echo "$ROW" | tee -a "$CSV"
  [ -z "$BASE" ] && BASE=$(echo "$ROW" | cut -d, -f7)
done
echo "csv: $CSV"
