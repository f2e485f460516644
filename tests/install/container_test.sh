#!/usr/bin/env bash
# What can be tested of deploy/container/Containerfile without a container engine (none runs on
# these machines):
#  - its shape: a Debian 12 build stage that installs `install-deps.sh --build`, a Debian 12 slim
#    runtime stage that installs runtime-packages.txt, a non-root USER, /var/lib/sabodem a
#    VOLUME, an ENTRYPOINT, a HEALTHCHECK;
#  - runtime-packages.txt is exactly what the binaries link (dpkg-shlibdeps on this build);
#  - both stages' package lists resolve with apt on Debian 12 as on a machine with nothing
#    installed (an empty dpkg status);
#  - the image's ENTRYPOINT + CMD, as written, run from an installed tree (cmake --install
#    --component runtime, as the build stage does) as user 10001 when this runs as root, and the
#    HEALTHCHECK command, as written, says SERVING; the metrics endpoint answers; SIGTERM stops
#    the server cleanly.
#   container_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
file=$src/deploy/container/Containerfile
list=$src/deploy/container/runtime-packages.txt
work=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill -9 "$pid" 2> /dev/null; rm -rf "$work"' EXIT
fail() { echo "container_test: $*" >&2; exit 1; }

# ---- shape ----
mapfile -t froms < <(grep -E '^FROM ' "$file")
[ ${#froms[@]} -eq 2 ] || fail "expected two stages, found ${#froms[@]} FROM lines"
[[ ${froms[0]} =~ ^FROM\ docker\.io/library/debian:12\ AS\ build$ ]] || fail "build stage: ${froms[0]}"
[[ ${froms[1]} =~ ^FROM\ docker\.io/library/debian:12-slim$ ]] || fail "runtime stage: ${froms[1]}"
grep -q 'install-deps.sh --build' "$file" || fail "the build stage does not install install-deps.sh --build"
grep -q 'runtime-packages.txt' "$file" || fail "the runtime stage does not install runtime-packages.txt"
user=$(sed -n 's/^USER \([0-9]*\).*/\1/p' "$file")
[ -n "$user" ] && [ "$user" != 0 ] || fail "no numeric non-root USER"
grep -qE '^VOLUME \["/var/lib/sabodem"\]' "$file" || fail "/var/lib/sabodem is not a VOLUME"
grep -q '^HEALTHCHECK ' "$file" || fail "no HEALTHCHECK"

# ---- the runtime list is what the binaries link ----
mkdir -p "$work/shlib/debian" && touch "$work/shlib/debian/control"
deps=$(cd "$work/shlib" && dpkg-shlibdeps -O -e "$build/server/sabodem-server" -e "$build/client/sabodem" 2> /dev/null |
  sed -n 's/^shlibs:Depends=//p' | tr ',' '\n' | sed 's/^ *//; s/ .*//' | sort -u)
listed=$(grep -v '^#' "$list" | sed '/^$/d' | sort -u)
[ "$deps" = "$listed" ] || { diff <(echo "$deps") <(echo "$listed") >&2 || true;
  fail "runtime-packages.txt (+) differs from what the binaries link (-)"; }

# ---- both stages resolve with apt as on a machine with nothing installed ----
: > "$work/empty-status"
resolve() {
  apt-get install --simulate -q -o Dir::State::status="$work/empty-status" "$@" > "$work/apt.log" 2>&1 ||
    { tail -20 "$work/apt.log" >&2; return 1; }
  grep -c '^Inst ' "$work/apt.log"
}
n_run=$(resolve $listed) || fail "the runtime stage's packages do not resolve"
# shellcheck disable=SC2046
n_build=$(resolve $(bash "$src/deploy/install-deps.sh" --build --print)) || fail "the build stage's packages do not resolve"

# ---- the entrypoint, as written, from an installed tree ----
DESTDIR=$work/stage cmake --install "$build" --prefix /usr --component runtime > /dev/null
root=$work/stage
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
mport=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
# the JSON arrays of ENTRYPOINT, CMD and HEALTHCHECK CMD, with the image's paths and ports mapped
# onto this tree's
/usr/bin/python3 - "$file" "$root" "$work" "$port" "$mport" <<'PY'
import json, re, sys
text = open(sys.argv[1]).read().replace("\\\n", " ")
root, work, port, mport = sys.argv[2:]
def array(pattern):
    m = re.search(pattern + r"\s*(\[.*?\])", text, re.M)
    if not m:
        sys.exit("no " + pattern)
    return json.loads(m.group(1))
def mapped(args):
    out = []
    for a in args:
        a = a.replace("/usr/bin/", root + "/usr/bin/")
        a = a.replace("/var/lib/sabodem", work + "/data").replace("/run/secrets/sabodem-token", work + "/token")
        a = a.replace(":50051", ":" + port).replace(":9464", ":" + mport)
        out.append(a)
    return out
open(work + "/server.args", "w").write("\n".join(mapped(array(r"^ENTRYPOINT") + array(r"^CMD"))) + "\n")
open(work + "/health.args", "w").write("\n".join(mapped(array(r"^HEALTHCHECK[^\n]*?CMD"))) + "\n")
PY
mapfile -t server_cmd < "$work/server.args"
mapfile -t health_cmd < "$work/health.args"
mkdir -m 0700 "$work/data"
(umask 077; echo "container-test-token" > "$work/token")
as=()
uid=$(id -u)
if [ "$(id -u)" = 0 ]; then
  chown "$user:$user" "$work/data" "$work/token"
  chmod 0755 "$work"
  as=(setpriv --reuid="$user" --regid="$user" --clear-groups)
  uid=$user
fi
"${as[@]}" "${server_cmd[@]}" 2> "$work/server.log" &
pid=$!
for _ in $(seq 100); do
  (exec 3<> "/dev/tcp/127.0.0.1/$port") 2> /dev/null && break
  kill -0 "$pid" 2> /dev/null || { cat "$work/server.log" >&2; fail "the entrypoint exited"; }
  sleep 0.1
done
out=$("${health_cmd[@]}") || { cat "$work/server.log" >&2; fail "the HEALTHCHECK command failed"; }
[ "$out" = SERVING ] || fail "HEALTHCHECK said '$out'"
/usr/bin/python3 -c "import urllib.request,sys; sys.stdout.write(urllib.request.urlopen('http://127.0.0.1:$mport/metrics').read().decode())" > "$work/metrics"
grep -q '^sabodem_jobs{state="RUNNING"} 0$' "$work/metrics" || fail "no metrics"
"$root/usr/bin/sabodem" --server "127.0.0.1:$port" --token-file "$work/token" \
  validate "$root/usr/share/sabodem/cases/demo-dam.json" > /dev/null || fail "the server refuses the token"
kill -TERM "$pid"
wait "$pid" || fail "the server did not stop cleanly on SIGTERM"
pid=
echo "container_test: ok (runtime stage $n_run packages, build stage $n_build, from nothing; entrypoint and health check run as uid $uid)"
