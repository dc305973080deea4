#!/usr/bin/env bash
# Darcy benchmark: breakout's P1 path against the PETSc generic-FE baseline, same meshes, same
# solvers, run one after the other in this script (the machine is noisy: compare within a run).
# Usage: bench/run_darcy_bench.sh BUILD_DIR [MAX_LEVEL]   -> bench/out/darcy.csv, docs/benchmarks.md
set -euo pipefail
BUILD=${1:-build}
MAX=${2:-5}
OUT=bench/out
mkdir -p "$OUT"
CSV=$OUT/darcy.csv
echo "impl,solver,level,cells,unknowns,mesh_s,matrix_s,assembly_s,solve_s,resolve_s,l2_error,iterations,rss_bytes_per_unknown" > "$CSV"
for L in $(seq 0 "$MAX"); do
  "$BUILD/darcy_bench" -bench_level "$L" -bench_dir "$OUT" | grep '^breakout,' | tee -a "$CSV"
  for S in mumps gamg hypre; do
    "$BUILD/darcy_baseline" -mesh "$OUT/level$L.msh" -kfile "$OUT/level$L-k.h5" -solver "$S" -level "$L" \
      -dm_plex_gmsh_use_regions | grep '^baseline,' | tee -a "$CSV"
  done
done
/usr/bin/python3 bench/darcy_table.py "$CSV" > docs/benchmarks.md.tmp && mv docs/benchmarks.md.tmp docs/benchmarks.md
echo "table: docs/benchmarks.md"
