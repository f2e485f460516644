#!/usr/bin/env bash
# Installs everything sabodem needs to build, test and plot, from Debian 12's own packages
# (run as root). Nothing is downloaded from anywhere else.
#   install-deps.sh            build and test (the README's commands, CI)
#   install-deps.sh --build    build only, without tests (-DSABODEM_BUILD_TESTS=OFF: the
#                              container's build stage)
#   install-deps.sh [--build] --print   print the packages, install nothing
set -euo pipefail
mode=all print=no
for a in "$@"; do
  case $a in
    --build) mode=build ;;
    --print) print=yes ;;
    *) echo "install-deps.sh: unknown option $a (--build, --print)" >&2; exit 2 ;;
  esac
done
build_packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libspdlog-dev
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libcli11-dev libcairo2-dev
  # the results' VTK files zlib-compressed
  zlib1g-dev
  # the server's Prometheus endpoint (HTTP); the man pages
  libcpp-httplib-dev help2man
  # strict case-file JSON (RFC 8259, UTF-8) before protobuf's lenient parser; google.rpc.Status and
  # BadRequest .proto files for the rich error model
  nlohmann-json3-dev golang-github-gogo-googleapis-dev
)
if [ "$mode" = build ]; then
  packages=("${build_packages[@]}")
else
packages=(
  "${build_packages[@]}"
  libgtest-dev
  # promtool, to check what the metrics endpoint serves
  prometheus
  # headless Chromium, to load the dashboard (--http-listen) in a real browser
  chromium
  # ParaView's Python and a virtual X server: `sabodem view`'s script rendered headless
  # (Debian's ParaView cannot render offscreen without a display)
  python3-paraview xvfb
  # tests: the Python client (Debian's python3-grpcio and its stubs from proto/), VTK read-back,
  # the design-office plot example, and openssl to make the TLS test's certificate (VTK
  # read-back uses python3-paraview's vtk module: Debian 12's python3-vtk9 conflicts with it)
  python3 python3-grpcio python3-protobuf python3-matplotlib openssl
  # the Slurm executor's tests: a one-node Slurm of their own (tests/slurm/slurm_cluster.sh)
  slurm-wlm munge
  # the case file's JSON Schema checked against the shipped cases
  python3-jsonschema
  # the Python package (client/python): built with Debian's pip and setuptools, loads() as pandas
  python3-pip python3-setuptools python3-wheel python3-pandas
  # tests of the deployment: systemd-analyze verify / security on the service unit, the Debian
  # packages (dpkg-shlibdeps reads their dependencies off the binaries)
  systemd dpkg-dev
)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# the Kubernetes manifests' offline validation runs on Node.js with npm (its validators come from
# the npm registry at test time, pinned by tests/install/kubernetes/package-lock.json): Debian's
# unless the machine already has a Node.js with npm
if [ "$print" = yes ]; then
  printf '%s\n' "${packages[@]}"
  exit 0
fi
if [ "$mode" != build ] && { ! command -v node > /dev/null || ! command -v npm > /dev/null; }; then
  missing+=(nodejs npm)
fi
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" > /dev/null
fi
echo "sabodem dependencies: ok (${#packages[@]} packages)"
