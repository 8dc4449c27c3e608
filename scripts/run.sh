#!/usr/bin/env bash
# bisnav: install what is needed, build, and run the main job. Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${BISNAV_JOBS:-$(nproc)}
bash packaging/bootstrap.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DBISNAV_WEB=ON
cmake --build build -j "$JOBS"
if [ -x build/bin/bisnavd ]; then
  exec build/bin/bisnavd --config config/bisnavd.yaml "$@"
fi
# Until the server lands: the flat geometry of the configured vehicle.
for phi in 0 0.1 0.2 0.35; do
  build/bin/bisnav kinematics flat --vehicle config/vehicle/cycab.yaml --phi "$phi" --json
done
