#!/usr/bin/env bash
# The Debian packages of this build (cpack -G DEB, cmake/packaging.cmake), checked without
# installing them on this machine: their file lists (all under /usr, nothing of the build tree,
# the engine's headers only in the -dev package), their declared dependencies (each one a package
# Debian 12 has; apt-get resolves the whole install), their maintainer scripts, and what they
# hold working from an unpacked tree: both binaries answer --version, the unit verifies, the
# consumer project builds against the -dev package's CMake files and runs.
#   deb_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "deb_test: $*" >&2; exit 1; }

cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/out" > "$work/cpack.log" 2>&1 ||
  { cat "$work/cpack.log" >&2; fail "cpack -G DEB failed"; }
version=$(sed -n 's/^set(CPACK_PACKAGE_VERSION "\(.*\)")$/\1/p' "$build/CPackConfig.cmake")
arch=$(dpkg --print-architecture)
deb=$work/out/sabodem_${version}_${arch}.deb
dev=$work/out/libsabodem-dev_${version}_${arch}.deb
[ -f "$deb" ] || fail "no $(basename "$deb") (made: $(ls "$work/out"))"
[ -f "$dev" ] || fail "no $(basename "$dev")"

# ---- file lists ----
dpkg-deb -c "$deb" | awk '$1 !~ /^d/ {print $6}' | sort > "$work/files"
cat > "$work/expected" <<LIST
./usr/bin/sabodem
./usr/bin/sabodem-server
./usr/lib/systemd/system/sabodem-server.service
./usr/share/doc/sabodem/README.md
./usr/share/doc/sabodem/api.md
./usr/share/doc/sabodem/operations.md
./usr/share/sabodem/systemd/sabodem-server.default
./usr/share/bash-completion/completions/sabodem
./usr/share/man/man1/sabodem.1
./usr/share/man/man1/sabodem-server.1
LIST
for f in "$src"/cases/*.json; do echo "./usr/share/sabodem/cases/$(basename "$f")"; done >> "$work/expected"
(cd "$src/proto" && find sabodem -name '*.proto' | sed 's|^|./usr/share/sabodem/proto/|') >> "$work/expected"
sort -o "$work/expected" "$work/expected"
diff -u "$work/expected" "$work/files" || fail "sabodem's file list differs from the expected one (- expected, + packaged)"
dpkg-deb -c "$dev" | awk '$1 !~ /^d/ {print $6}' > "$work/dev-files"
for f in ./usr/lib/libsabodem_engine.a ./usr/lib/cmake/sabodem/sabodemConfig.cmake \
         ./usr/lib/cmake/sabodem/sabodemTargets.cmake ./usr/lib/pkgconfig/sabodem.pc \
         ./usr/include/sabodem/engine/world/world.h; do
  grep -qx "$f" "$work/dev-files" || fail "$f not in libsabodem-dev"
done
if grep -v '^\./usr/\(lib\|include\)/' "$work/dev-files"; then fail "libsabodem-dev holds files outside /usr/lib and /usr/include"; fi

# ---- control: dependencies declared, each one a package this Debian has ----
dpkg-deb -I "$deb" > "$work/control"
depends=$(dpkg-deb -f "$deb" Depends)
echo "sabodem Depends: $depends"
for want in adduser 'libgrpc++1.51' libprotobuf32 libcpp-httplib0.11 libcairo2 libstdc++6; do
  echo "$depends" | tr ',' '\n' | sed 's/^ *//; s/ .*//' | grep -qx -- "$want" ||
    fail "sabodem does not depend on $want"
done
for pkg in $(echo "$depends, $(dpkg-deb -f "$dev" Depends)" | tr ',' '\n' | sed 's/^ *//; s/ .*//' | sort -u); do
  apt-cache show "$pkg" > /dev/null 2>&1 || fail "dependency $pkg is not a package apt knows here"
done
for s in postinst prerm postrm; do
  grep -q " $s " "$work/control" || fail "no $s in the package"
done
dpkg-deb -e "$deb" "$work/control.d"
for s in postinst prerm postrm; do sh -n "$work/control.d/$s" || fail "$s is not valid sh"; done
# the whole install as apt would do it: every dependency resolves (nothing is installed)
apt-get install --simulate -q "$deb" "$dev" > "$work/apt.log" 2>&1 ||
  { cat "$work/apt.log" >&2; fail "apt-get cannot resolve the install of the packages"; }
grep -q "^Inst sabodem " "$work/apt.log" || { cat "$work/apt.log" >&2; fail "apt-get would not install sabodem"; }

# ---- what the packages hold, unpacked ----
root=$work/root
dpkg-deb -x "$deb" "$root"
dpkg-deb -x "$dev" "$root"
abs_build=$(cd "$build" && pwd)
abs_src=$(cd "$src" && pwd)
if grep -rlF -e "$abs_build" -e "$abs_src" "$root/usr/lib" "$root/usr/share"; then
  fail "a packaged file names the build or source tree"
fi
"$root/usr/bin/sabodem" --version | grep -q "$version" || fail "packaged sabodem --version"
"$root/usr/bin/sabodem-server" --version | grep -q "$version" || fail "packaged sabodem-server --version"
"$root/usr/bin/sabodem" validate "$root/usr/share/sabodem/cases/demo-dam.json" > /dev/null
sed "s|/usr/bin/sabodem-server|$root/usr/bin/sabodem-server|" \
  "$root/usr/lib/systemd/system/sabodem-server.service" > "$work/sabodem-server.service"
systemd-analyze verify "$work/sabodem-server.service"
cmp "$root/usr/share/sabodem/systemd/sabodem-server.default" "$src/deploy/systemd/sabodem-server.default"
cmake -S "$src/tests/install/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$root/usr" \
  -DCMAKE_BUILD_TYPE=Release > "$work/consumer.log"
cmake --build "$work/consumer" > "$work/consumer-build.log"
"$work/consumer/bounce"
echo "deb_test: ok ($(du -k "$deb" | cut -f1) KiB sabodem, $(du -k "$dev" | cut -f1) KiB libsabodem-dev)"
