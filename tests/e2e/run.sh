#!/usr/bin/env bash
# End-to-end browser tests of the bisnav UI against a real bisnavd in simulation.
#   tests/e2e/run.sh            (uses $BUILD_DIR/bin/bisnavd, default build/bin/bisnavd)
# Env: BISNAVD (binary), BUILD_DIR, BISNAV_E2E_OUT (screenshots, default test-output/e2e),
#      BISNAV_E2E_CONFIG (config template with @PORT@ @STATE_DIR@ @WEB_ROOT@ @REPO@; default
#      tests/e2e/bisnavd.e2e.yaml.in), BISNAV_CHROMIUM (default /usr/bin/chromium).
# Starts bisnavd on a free loopback port with a temporary config/state directory, creates the admin
# user non-interactively (bisnavd --set-password, password on stdin), runs the suite (node:test,
# playwright-core driving Debian's Chromium), stops the server. Exit status = the suite's.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
BUILD_DIR=${BUILD_DIR:-$ROOT/build}
BISNAVD=${BISNAVD:-$BUILD_DIR/bin/bisnavd}
TEMPLATE=${BISNAV_E2E_CONFIG:-$ROOT/tests/e2e/bisnavd.e2e.yaml.in}
export BISNAV_E2E_OUT=${BISNAV_E2E_OUT:-$ROOT/test-output/e2e}

die() { echo "e2e: $*" >&2; exit 1; }
[[ -x "$BISNAVD" ]] || die "no bisnavd binary at $BISNAVD (build it: cmake --build $BUILD_DIR --target bisnavd, or set BISNAVD)"
[[ -x "${BISNAV_CHROMIUM:-/usr/bin/chromium}" ]] || die "no Chromium at ${BISNAV_CHROMIUM:-/usr/bin/chromium} (apt-get install chromium)"
command -v node >/dev/null || die "node is not installed"
[[ -f "$TEMPLATE" ]] || die "no config template $TEMPLATE"

# The UI: install (lock file) and build when dist is missing or older than the sources.
if [[ ! -d "$ROOT/web/node_modules/playwright-core" ]]; then
  (cd "$ROOT/web" && npm ci --no-audit --no-fund)
fi
if [[ ! -f "$ROOT/web/dist/index.html" ]] || [[ -n "$(find "$ROOT/web/src" "$ROOT/web/index.html" -newer "$ROOT/web/dist/index.html" -print -quit)" ]]; then
  (cd "$ROOT/web" && npm run build)
fi

TMP=$(mktemp -d -t bisnav-e2e.XXXXXX)
PID=""
cleanup() {
  if [[ -n "$PID" ]] && kill -0 "$PID" 2>/dev/null; then
    kill -TERM "$PID" 2>/dev/null || true
    for _ in $(seq 1 50); do kill -0 "$PID" 2>/dev/null || break; sleep 0.2; done
    kill -KILL "$PID" 2>/dev/null || true
  fi
  rm -rf "$TMP"
}
trap cleanup EXIT

PORT=$(node -e "const s=require('net').createServer();s.listen(0,'127.0.0.1',()=>{console.log(s.address().port);s.close()})")
mkdir -p "$TMP/state" "$BISNAV_E2E_OUT"
sed -e "s#@PORT@#$PORT#g" -e "s#@STATE_DIR@#$TMP/state#g" -e "s#@WEB_ROOT@#$ROOT/web/dist#g" -e "s#@REPO@#$ROOT#g" \
  "$TEMPLATE" > "$TMP/bisnavd.yaml"

ADMIN_USER=e2e-admin
ADMIN_PASS=$(node -e "console.log(require('crypto').randomBytes(12).toString('hex'))")
"$BISNAVD" --config "$TMP/bisnavd.yaml" --check-config >/dev/null || die "bisnavd --check-config rejected $TMP/bisnavd.yaml"
printf '%s\n' "$ADMIN_PASS" | "$BISNAVD" --config "$TMP/bisnavd.yaml" --set-password "$ADMIN_USER" --role admin >/dev/null \
  || die "bisnavd --set-password failed"

"$BISNAVD" --config "$TMP/bisnavd.yaml" >"$TMP/bisnavd.log" 2>&1 &
PID=$!
URL="http://127.0.0.1:$PORT"
for _ in $(seq 1 150); do
  if node -e "fetch('$URL/api/v1/health').then(r=>process.exit(r.ok?0:1),()=>process.exit(1))"; then break; fi
  kill -0 "$PID" 2>/dev/null || { cat "$TMP/bisnavd.log" >&2; die "bisnavd exited at start-up"; }
  sleep 0.2
done
echo "e2e: bisnavd pid $PID on $URL (log $TMP/bisnavd.log)"

set +e
BISNAV_URL="$URL" BISNAV_ADMIN_USER="$ADMIN_USER" BISNAV_ADMIN_PASS="$ADMIN_PASS" \
  node --test --test-concurrency=1 --test-reporter=spec "$ROOT/tests/e2e/suite.test.mjs"
RC=$?
set -e
cp "$TMP/bisnavd.log" "$BISNAV_E2E_OUT/bisnavd.log" 2>/dev/null || true
if [[ $RC -ne 0 ]]; then
  echo "e2e: FAILED (rc $RC); last lines of the bisnavd log:" >&2
  tail -n 40 "$TMP/bisnavd.log" >&2 || true
fi
exit $RC
