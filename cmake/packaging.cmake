# Debian packages (cpack -G DEB, from a configured build tree: docs/operations.md):
#   sabodem_<version>_<arch>.deb         the CLI, the server, its systemd unit, the proto files,
#                                         the shipped cases, the operator docs
#   libsabodem-dev_<version>_<arch>.deb  the engine as a static library, its headers, the CMake
#                                         package and pkg-config module
# Their run-time dependencies are read off the binaries by dpkg-shlibdeps (which libgrpc++,
# libprotobuf, libcairo ... this build linked), so they are the ones this Debian release has.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME sabodem)
set(CPACK_PACKAGE_VENDOR "sabodem developers")
set(CPACK_PACKAGE_CONTACT "sabodem developers <sabodem@localhost>")
# no CPACK_PACKAGE_DESCRIPTION_SUMMARY: CPack would put it above each package's own synopsis
# (the first line of its description below)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME sabodem)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION science)
# adduser: postinst makes the system user the unit runs as
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "adduser")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "systemd")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_EXTRA
  ${PROJECT_SOURCE_DIR}/deploy/debian/postinst
  ${PROJECT_SOURCE_DIR}/deploy/debian/prerm
  ${PROJECT_SOURCE_DIR}/deploy/debian/postrm)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_RUNTIME_DESCRIPTION
  "DEM simulation service for debris-flow loads on steel open Sabo dams
sabodem-server runs distinct element simulations of boulder-laden debris flows striking steel
open (pipe-frame) Sabo dams and streams the dam's load history while they run; sabodem is its
command-line client. Includes a systemd unit (sabodem-server.service, not enabled by
default), the gRPC API's proto files and example cases.")
set(CPACK_DEBIAN_DEV_PACKAGE_NAME libsabodem-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
# the engine's headers include Eigen's and spdlog's
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "libeigen3-dev (>= 3.4), libspdlog-dev")
set(CPACK_DEBIAN_DEV_DESCRIPTION
  "sabodem DEM engine: static library and headers
The distinct element engine of sabodem (spheres, cylinders, planes, contact and connect
springs, the debris-flow water model) as a C++ library: find_package(sabodem CONFIG) gives
sabodem::engine; pkg-config module sabodem.")
include(CPack)
