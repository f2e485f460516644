#!/usr/bin/env bash
# A real install of this build's Debian packages on this machine, as an operator does it
# (docs/operations.md): apt-get install ./sabodem_*.deb, the server run as the package's user
# with the settings file the package put in /etc/default, an upgrade (reinstall) that keeps an
# edited settings file, and a purge that leaves no file of the package behind. It changes the
# machine (packages, a system user), so it is not a ctest test: CI runs it (.ci/run), as root,
# on a machine of its own. Where systemd runs (PID 1), the unit is started and stopped too.
#   deb_install.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
[ "$(id -u)" = 0 ] || { echo "deb_install: run as root (it installs packages)" >&2; exit 1; }
work=$(mktemp -d)
server_pid=
cleanup() {
  [ -n "$server_pid" ] && kill "$server_pid" 2> /dev/null || true
  DEBIAN_FRONTEND=noninteractive apt-get purge -y -q sabodem libsabodem-dev > /dev/null 2>&1 || true
  rm -rf "$work" /var/lib/sabodem-install-test
}
trap cleanup EXIT
fail() { echo "deb_install: $*" >&2; exit 1; }
export DEBIAN_FRONTEND=noninteractive

cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work" > "$work/cpack.log" 2>&1 ||
  { cat "$work/cpack.log" >&2; fail "cpack failed"; }
apt-get install -y -q "$work"/sabodem_*.deb "$work"/libsabodem-dev_*.deb > "$work/apt.log" 2>&1 ||
  { cat "$work/apt.log" >&2; fail "apt-get install failed"; }
getent passwd sabodem | grep -q ':/var/lib/sabodem:/usr/sbin/nologin$' || fail "no system user sabodem"
[ -f /etc/default/sabodem-server ] || fail "postinst wrote no /etc/default/sabodem-server"
command -v sabodem-server | grep -qx /usr/bin/sabodem-server || fail "sabodem-server not on PATH"
sabodem --version
pkg-config --exists sabodem || fail "pkg-config does not find sabodem"

# the server as the unit runs it: its user (setpriv execs, so the PID is the server's), its
# settings file, a data directory it owns
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
install -d -o sabodem -g sabodem -m 0700 /var/lib/sabodem-install-test
# shellcheck disable=SC1091
. /etc/default/sabodem-server
args=${SABODEM_ARGS/--listen=127.0.0.1:50051/--listen=127.0.0.1:$port}  # a free port
[ "$args" != "$SABODEM_ARGS" ] || fail "the settings file's --listen is not the documented default"
# shellcheck disable=SC2086
setpriv --reuid=sabodem --regid=sabodem --init-groups /usr/bin/sabodem-server --data-dir=/var/lib/sabodem-install-test \
  $args 2> "$work/server.log" &
server_pid=$!
for _ in $(seq 100); do
  (exec 3<> "/dev/tcp/127.0.0.1/$port") 2> /dev/null && break
  sleep 0.1
done
sabodem --server 127.0.0.1:$port validate /usr/share/sabodem/cases/demo-dam.json > /dev/null ||
  { cat "$work/server.log" >&2; fail "the installed server does not answer"; }
kill -TERM "$server_pid"
wait "$server_pid" || fail "the server did not stop cleanly on SIGTERM"
server_pid=
[ "$(stat -c %U /var/lib/sabodem-install-test/jobs)" = sabodem ] || fail "the job store is not the user's"

if [ -d /run/systemd/system ]; then
  systemctl daemon-reload
  systemctl enable --now sabodem-server
  systemctl is-active --quiet sabodem-server || { journalctl -u sabodem-server --no-pager | tail -20; fail "the unit did not start"; }
  systemctl disable --now sabodem-server
fi

# an upgrade keeps the administrator's settings
echo '# edited by the administrator' >> /etc/default/sabodem-server
apt-get install -y -q --reinstall "$work"/sabodem_*.deb > /dev/null 2>&1
tail -1 /etc/default/sabodem-server | grep -q 'edited by the administrator' || fail "reinstall replaced /etc/default/sabodem-server"
# purge: nothing of the package is left but the user's data and the user
apt-get purge -y -q sabodem libsabodem-dev > /dev/null 2>&1
for f in /usr/bin/sabodem /usr/bin/sabodem-server /etc/default/sabodem-server \
         /usr/lib/systemd/system/sabodem-server.service /usr/share/sabodem /usr/include/sabodem; do
  [ ! -e "$f" ] || fail "$f left after purge"
done
echo "deb_install: ok"
