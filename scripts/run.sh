#!/usr/bin/env bash
# Installs what is missing, builds, and runs the default case (Thiem: steady flow to a well in
# an annulus), then plots the pressure profile against the analytic solution.
# Usage: bash scripts/run.sh [case.yaml] [extra PETSc options...]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
CASE=${1:-cases/thiem/thiem.yaml}
shift || true
NAME=$(basename "$CASE" .yaml)
./build/breakout -options_file "$CASE" "$@"
OUT=output/$NAME
for a in "$@"; do [ "${prev:-}" = "-output_dir" ] && OUT=$a; prev=$a; done
# Debian's python3, which has matplotlib and h5py (set up by scripts/setup.sh)
[ -f "$OUT/profile.csv" ] && /usr/bin/python3 scripts/plot_profile.py "$OUT"
[ -f "$OUT/fields.h5" ] && /usr/bin/python3 scripts/plot_fields.py "$OUT"
echo
echo "outputs of case '$NAME' in $OUT/:"
echo "  fields (open in ParaView): $OUT/fields.xmf"
[ -f "$OUT/profile.csv" ] && echo "  radial profile:            $OUT/profile.csv"
[ -f "$OUT/profile.png" ] && echo "  plot of p(r) vs Thiem:      $OUT/profile.png"
[ -f "$OUT/fields.png" ] && echo "  map of p and k:            $OUT/fields.png"
echo "  key figures:               $OUT/summary.json"
