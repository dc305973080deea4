#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job: the thick-walled-cylinder (TWC) solids-
# production test of the report (cases/twc/twc.yaml: staged confinement, fracture, contact,
# removal), on a 3 mm mesh over the fracture zone so that it ends in minutes on one core (the
# full 1.5 mm scene: bash scripts/run.sh cases/twc/twc.yaml). Then plots the solids production
# against the confinement with the laboratory onset and failure stresses, and the fracture pattern.
# Usage: bash scripts/run.sh [case.yaml] [extra PETSc options...]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
if [ $# -eq 0 ]; then
  set -- cases/twc/twc.yaml -mesh_h_well 3e-3 -output_dir output/twc-3mm
fi
CASE=$1
shift
NAME=$(basename "$CASE" .yaml)
./build/breakout -options_file "$CASE" "$@"
OUT=output/$NAME
prev=
for a in "$@"; do [ "$prev" = "-output_dir" ] && OUT=$a; prev=$a; done
# Debian's python3, which has matplotlib and h5py (set up by scripts/setup.sh)
PY=/usr/bin/python3
[ -f "$OUT/profile.csv" ] && $PY scripts/plot_profile.py "$OUT"
[ -f "$OUT/fields.h5" ] && [ ! -f "$OUT/series.h5" ] && $PY scripts/plot_fields.py "$OUT"
[ -f "$OUT/solids.csv" ] && grep -q '"onset_confinement_Pa"' "$OUT/summary.json" && $PY scripts/plot_solids.py "$OUT"
[ -f "$OUT/series.h5" ] && grep -q '"fracture"' "$OUT/summary.json" && $PY scripts/plot_fracture.py "$OUT" --zoom 0.03
echo
echo "outputs of case '$NAME' in $OUT/:"
echo "  fields (open in ParaView): $OUT/fields.xmf"
[ -f "$OUT/series.xmf" ] && echo "  time series (ParaView):    $OUT/series.xmf"
[ -f "$OUT/profile.png" ] && echo "  radial profile plot:       $OUT/profile.png"
[ -f "$OUT/fields.png" ] && echo "  map of p and k:            $OUT/fields.png"
[ -f "$OUT/solids.png" ] && echo "  solids vs confinement:     $OUT/solids.png (with the laboratory points)"
[ -f "$OUT/fracture.png" ] && echo "  fracture pattern:          $OUT/fracture.png"
echo "  key figures:               $OUT/summary.json"
exit 0
