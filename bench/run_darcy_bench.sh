#!/usr/bin/env bash
# Darcy benchmark: breakout's P1 path against the PETSc generic-FE baseline, same meshes, same
# solvers, run one after the other in this script (the machine is noisy: compare within a run).
# Usage: bench/run_darcy_bench.sh BUILD_DIR   -> bench/out/darcy.csv, docs/benchmarks.md  (about 10 min)
set -euo pipefail
BUILD=${1:-build}
# level:h0 pairs; h0 0.13 at level 4 gives the 1e6-cell mesh of the re-solve target.
SIZES=${SIZES:-"0:0.17 1:0.17 2:0.17 3:0.17 4:0.17 4:0.13 5:0.17"}
OUT=bench/out
mkdir -p "$OUT"
CSV=$OUT/darcy.csv
echo "impl,solver,level,cells,unknowns,mesh_s,matrix_s,assembly_s,solve_s,resolve_s,l2_error,iterations,rss_bytes_per_unknown" > "$CSV"
for size in $SIZES; do
  L=${size%%:*}; H=${size##*:}
  "$BUILD/darcy_bench" -bench_level "$L" -bench_h0 "$H" -bench_dir "$OUT" | grep '^breakout,' | tee -a "$CSV"
  for S in mumps gamg hypre; do
    "$BUILD/darcy_baseline" -mesh "$OUT/level$L-h$H.msh" -kfile "$OUT/level$L-h$H-k.h5" -solver "$S" -level "$L" \
      | grep '^baseline,' | tee -a "$CSV"
  done
  rm -f "$OUT/level$L-h$H".*
done
/usr/bin/python3 bench/darcy_table.py "$CSV" > docs/benchmarks.md.tmp && mv docs/benchmarks.md.tmp docs/benchmarks.md
echo "table: docs/benchmarks.md"
