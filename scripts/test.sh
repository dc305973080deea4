#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite with ctest (2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# HWLOC_COMPONENTS=-gl: hwloc (inside MPI_Init and mpiexec) would otherwise probe X displays at
# localhost:N, 5 s per process where localhost is not in /etc/hosts (a fresh minimal Debian).
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 HWLOC_COMPONENTS=${HWLOC_COMPONENTS:--gl}
cd build
ctest --output-on-failure -j"${JOBS:-2}" --timeout 600
