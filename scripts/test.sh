#!/usr/bin/env bash
# bisnav: install what is needed, build (Release), run every test (unit, integration, bench smoke,
# browser end-to-end), then rebuild with ASan+UBSan and run the unit tests again.
# This is the README's test command; .ci/run calls it. Idempotent. Non-zero exit on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
JOBS=${BISNAV_JOBS:-$(nproc)}

bash packaging/bootstrap.sh

echo "== Release build"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DBISNAV_WERROR=ON -DBISNAV_WEB=ON
cmake --build build -j "$JOBS"

echo "== Tests (Release): unit, integration, bench smoke"
ctest --test-dir build --output-on-failure -j "$JOBS" -LE e2e

if [ -f tests/e2e/run.sh ]; then
  echo "== Browser end-to-end tests"
  if ! bash tests/e2e/run.sh "$ROOT/build"; then
    # A browser run on a loaded 2-core machine can miss a timing window (docs/ui.md, "Known gaps"):
    # the whole suite runs once more on a fresh server, logged; a second failure fails the build.
    echo "== Browser end-to-end tests FAILED; running the whole suite once more on a fresh server"
    # Keep the failed run's screenshots and server log (the second run writes test-output/e2e anew).
    rm -rf test-output/e2e-first-run && mv test-output/e2e test-output/e2e-first-run || true
    echo "   (the failed run's screenshots and bisnavd.log: test-output/e2e-first-run)"
    bash tests/e2e/run.sh "$ROOT/build"
  fi
fi

if [ "${BISNAV_SKIP_SANITIZE:-0}" != "1" ]; then
  echo "== ASan+UBSan build, unit tests"
  # -O1 -g1: line tables for the reports, a fraction of full debug info's compile time (Eigen, OMPL).
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_CXX_FLAGS="-O1 -g1" -DBISNAV_WERROR=ON \
    -DBISNAV_SANITIZE=address,undefined -DBISNAV_BENCH=OFF
  cmake --build build-asan -j "$JOBS" --target bisnav_unit_tests
  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j "$JOBS" -L unit
fi
echo "== all tests passed"
