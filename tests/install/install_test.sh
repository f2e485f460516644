#!/usr/bin/env bash
# cmake --install of this build into a fresh prefix, then what a user of the installed tree
# does: the binaries answer --version, the data files are there, a consumer project finds the
# engine with find_package(sabodem CONFIG) and runs, pkg-config gives working flags.
#   install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
# lib/ or lib/<multiarch>/ (GNUInstallDirs with a /usr prefix)
libdir=$(dirname "$(find "$prefix" -name libsabodem_engine.a | head -1)")
libdir=${libdir#"$prefix"/}
for f in bin/sabodem bin/sabodem-server "$libdir/libsabodem_engine.a" \
         include/sabodem/engine/world/world.h include/sabodem/engine/core/result.h \
         "$libdir/cmake/sabodem/sabodemConfig.cmake" "$libdir/cmake/sabodem/sabodemTargets.cmake" \
         "$libdir/pkgconfig/sabodem.pc" share/sabodem/proto/sabodem/v1/service.proto \
         share/sabodem/proto/sabodem/v1/case.proto share/sabodem/cases/flume-1-40.json; do
  [ -e "$prefix/$f" ] || { echo "install_test: $f not installed" >&2; exit 1; }
done
# the engine's API only: no proto or gRPC header among the public ones
if grep -rlE 'grpc|\.pb\.h|protobuf' "$prefix/include/sabodem"; then
  echo "install_test: a public header reaches for proto or gRPC" >&2
  exit 1
fi
"$prefix/bin/sabodem" --version
"$prefix/bin/sabodem-server" --version
"$prefix/bin/sabodem" validate "$prefix/share/sabodem/cases/demo-dam.json" > /dev/null
# a consumer project, configured against the installed tree only
cmake -S "$src/tests/install/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$work/consumer.log"
cmake --build "$work/consumer" > "$work/consumer-build.log"
"$work/consumer/bounce"
# and with pkg-config
PKG_CONFIG_PATH="$prefix/$libdir/pkgconfig" pkg-config --exists sabodem
c++ -O2 -I"$src/tests/install/consumer" $(PKG_CONFIG_PATH="$prefix/$libdir/pkgconfig" pkg-config --cflags sabodem) \
  "$src/tests/install/consumer/bounce.cc" -o "$work/bounce-pc" \
  $(PKG_CONFIG_PATH="$prefix/$libdir/pkgconfig" pkg-config --libs sabodem)
"$work/bounce-pc"
echo "install_test: ok"
