#!/usr/bin/env bash
# The service unit passes systemd-analyze verify (with ExecStart pointing at this build's
# server, which must exist for verify) and its sandbox scores at most 2.5 (25 in its tenths) on systemd-analyze
# security (offline: no running systemd needed).
#   systemd_test.sh SERVER_BINARY SOURCE_DIR
set -euo pipefail
server=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
unit=$work/sabodem-server.service
sed "s|/usr/bin/sabodem-server|$server|" "$src/deploy/systemd/sabodem-server.service" > "$unit"
systemd-analyze verify "$unit"
systemd-analyze security --offline=yes --threshold=25 "$unit" | tail -1
# the environment file the unit reads is valid shell and sets SABODEM_ARGS
( set -u; . "$src/deploy/systemd/sabodem-server.default"; [ -n "$SABODEM_ARGS" ] )
# and the server accepts those arguments
( . "$src/deploy/systemd/sabodem-server.default"
  # shellcheck disable=SC2086
  "$server" --data-dir="$work/data" $SABODEM_ARGS --help > /dev/null )
echo "systemd_test: ok"
