#!/usr/bin/env bash
# bisnav: install what is needed, build, and run the main job. Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${BISNAV_JOBS:-$(nproc)}
bash packaging/bootstrap.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DBISNAV_WEB=ON
cmake --build build -j "$JOBS"
if [ -x build/bin/bisnavd ]; then
  # No default password: on the first run, create the admin account interactively (or, without a
  # terminal, bisnavd prints a one-time setup token for POST /api/v1/auth/setup).
  if [ ! -f var/bisnavd/users.json ] && [ -t 0 ]; then
    echo "bisnav: first start — choose a password for the user 'admin' (at least 8 characters)"
    until read -r -s -p "password: " pw && echo &&
          printf '%s\n' "$pw" | build/bin/bisnavd --config config/bisnavd.yaml --set-password admin --role admin; do
      echo "bisnav: try again"
    done
    unset pw
  fi
  echo "bisnav: UI and API on http://localhost:8080 (Ctrl-C stops the car, then the server)"
  exec build/bin/bisnavd --config config/bisnavd.yaml "$@"
fi
# Until the server lands: the flat geometry of the configured vehicle.
for phi in 0 0.1 0.2 0.35; do
  build/bin/bisnav kinematics flat --vehicle config/vehicle/cycab.yaml --phi "$phi" --json
done
