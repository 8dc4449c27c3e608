#!/usr/bin/env bash
# End-to-end browser tests of the bisnav UI against a real bisnavd in simulation.
#   tests/e2e/run.sh [BUILD_DIR]   (uses BUILD_DIR/bin/bisnavd; default $BUILD_DIR or build/)
# Env: BISNAVD (binary), BUILD_DIR, BISNAV_E2E_ALLOW_MISSING_SERVER=1 (exit 0 when bisnavd is not built), BISNAV_E2E_OUT (screenshots, default test-output/e2e),
#      BISNAV_E2E_CONFIG (config template with @PORT@ @STATE_DIR@ @WEB_ROOT@ @REPO@; default
#      tests/e2e/bisnavd.e2e.yaml.in), BISNAV_CHROMIUM (default /usr/bin/chromium).
# Starts bisnavd on a free loopback port with a temporary config/state directory, creates the admin
# user non-interactively (bisnavd --set-password, password on stdin), runs the suite (node:test,
# playwright-core driving Debian's Chromium), stops the server. Exit status = the suite's.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
BUILD_DIR=${1:-${BUILD_DIR:-$ROOT/build}}
BISNAVD=${BISNAVD:-$BUILD_DIR/bin/bisnavd}
TEMPLATE=${BISNAV_E2E_CONFIG:-$ROOT/tests/e2e/bisnavd.e2e.yaml.in}
export BISNAV_E2E_OUT=${BISNAV_E2E_OUT:-$ROOT/test-output/e2e}

die() { echo "e2e: $*" >&2; exit 1; }
if [[ ! -x "$BISNAVD" && "${BISNAV_E2E_ALLOW_MISSING_SERVER:-0}" == "1" ]]; then
  echo "e2e: SKIPPED — no bisnavd binary at $BISNAVD (BISNAV_E2E_ALLOW_MISSING_SERVER=1)"; exit 0
fi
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
PIDFILE="$TMP/bisnavd.pid"
cleanup() {
  local pid
  pid=$(cat "$PIDFILE" 2>/dev/null || true)
  if [[ -n "$pid" ]] && kill -0 "$pid" 2>/dev/null; then
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
    kill -KILL "$pid" 2>/dev/null || true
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

# start.sh (re)starts the server and waits for /api/v1/health; the suite uses it for the
# reconnect-after-restart step (same config and state directory, so users and maps persist).
URL="http://127.0.0.1:$PORT"
cat > "$TMP/start.sh" <<START
#!/usr/bin/env bash
set -euo pipefail
"$BISNAVD" --config "$TMP/bisnavd.yaml" >>"$TMP/bisnavd.log" 2>&1 &
echo \$! > "$PIDFILE"
for _ in \$(seq 1 150); do
  node -e "fetch('$URL/api/v1/health').then(r=>process.exit(r.ok?0:1),()=>process.exit(1))" && exit 0
  kill -0 "\$(cat "$PIDFILE")" 2>/dev/null || { echo "bisnavd exited at start-up" >&2; tail -n 30 "$TMP/bisnavd.log" >&2; exit 1; }
  sleep 0.2
done
echo "bisnavd did not answer /api/v1/health within 30 s" >&2; exit 1
START
chmod +x "$TMP/start.sh"
"$TMP/start.sh" || die "could not start bisnavd"
echo "e2e: bisnavd pid $(cat "$PIDFILE") on $URL (log $TMP/bisnavd.log)"

set +e
BISNAV_URL="$URL" BISNAV_ADMIN_USER="$ADMIN_USER" BISNAV_ADMIN_PASS="$ADMIN_PASS" \
  BISNAV_E2E_PIDFILE="$PIDFILE" BISNAV_E2E_START="$TMP/start.sh" \
  node --test --test-concurrency=1 --test-reporter=spec "$ROOT/tests/e2e/suite.test.mjs"
RC=$?
set -e
cp "$TMP/bisnavd.log" "$BISNAV_E2E_OUT/bisnavd.log" 2>/dev/null || true
if [[ $RC -ne 0 ]]; then
  echo "e2e: FAILED (rc $RC); last lines of the bisnavd log:" >&2
  tail -n 40 "$TMP/bisnavd.log" >&2 || true
fi
exit $RC
