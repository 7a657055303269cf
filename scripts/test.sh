#!/usr/bin/env bash
# Quickstart, command 2: set up .venv (once), lint, and run the whole test suite.
set -euo pipefail
. "$(dirname "$0")/_setup.sh"
PY_DIRS="ship_landing_env predictors agents assets scripts tests"
ruff check $PY_DIRS
ruff format --check $PY_DIRS
mypy
set +e
# The frozen-episode digests (tests/envs/test_v*_frozen.py) were pinned with AVX2
# arithmetic: numpy's SIMD loops at its X86_V3 level and OpenBLAS's Haswell kernels. On
# a CPU with AVX-512 both dispatch to other kernels whose last bits differ, so pin them
# to AVX2 where the CPU has it (no change on an AVX2 machine; set either to override).
if grep -qw avx2 /proc/cpuinfo 2>/dev/null; then
  export NPY_DISABLE_CPU_FEATURES="${NPY_DISABLE_CPU_FEATURES:-X86_V4 AVX512_ICL AVX512_SPR}"
  export OPENBLAS_CORETYPE="${OPENBLAS_CORETYPE:-Haswell}"
fi
# One BLAS thread per process: two pytest workers on two cores, and episodes that are
# bit-identical on every backend (Ray's workers run with one thread; numpy's matrix
# products sum in another order with more threads).
OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 python -m pytest -n 2 "$@"
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  echo "error: pytest collected no tests" >&2
  exit 1
fi
exit "$rc"
