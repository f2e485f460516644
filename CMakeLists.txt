cmake_minimum_required(VERSION 3.25)
project(sabodem VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the engine is numeric code, a Debug build is ~20x slower and would make
# the README's first command (the paper's flume case) take hours.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SABODEM_BUILD_SERVER "Build proto, server and client (needs gRPC/Protobuf)" ON)
option(SABODEM_BUILD_TESTS "Build the test suite and benchmarks" ON)
option(SABODEM_NATIVE "Tune for the build machine (-march=native)" OFF)
option(SABODEM_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Declared here, not in tests/fuzz/, so that it is listed (cmake -L) before it is switched on.
option(SABODEM_FUZZ "Build the libFuzzer targets in tests/fuzz (needs Clang)" OFF)

# Warnings are kept at zero with -Wall -Wextra on our own targets only (generated protobuf code is
# compiled without them, it is not ours to fix).
# -Wshadow=local is GCC's spelling; Clang (the sanitizer and fuzz tree) says -Wshadow-uncaptured-local
# CI builds with SABODEM_WERROR=1 in its environment (.ci/run, for GCC and for the Clang
# sanitizer tree), so a warning fails it; a user's build is not stopped by a newer compiler's new
# warning.
option(SABODEM_WERROR "Warnings in sabodem's own targets are errors (default: \$SABODEM_WERROR)"
  "$ENV{SABODEM_WERROR}")
set(SABODEM_WARNINGS -Wall -Wextra -Wpedantic -Wnon-virtual-dtor
  $<IF:$<CXX_COMPILER_ID:GNU>,-Wshadow=local,-Wshadow-uncaptured-local>
  $<$<BOOL:${SABODEM_WERROR}>:-Werror>)
if(SABODEM_NATIVE)
  add_compile_options(-march=native)
endif()
if(SABODEM_FUZZ)
  # The fuzzers link the tree's own libraries, so the libraries carry libFuzzer's coverage: edge
  # counters everywhere (cheap: a 576-dof eigen solve, ConnectSprings::highest_mode for a small dam,
  # takes 1.2 s with them against 1.0 s under ASan + UBSan alone), and comparison tracing on the
  # code that parses untrusted input only (server/CMakeLists.txt), where it finds the bytes that
  # pass a check and where numeric code would be 3x slower with it (3.4 s). One build of each
  # library, not an instrumented copy beside it, is most of what keeps the sanitizer stage of CI
  # short.
  add_compile_options(-fsanitize-coverage=inline-8bit-counters,pc-table)
endif()
if(SABODEM_SANITIZE)
  # Every target, ours and the generated protobuf code, so that a bad access is caught wherever
  # it happens; UB stops the run (no-recover) so that a test cannot pass over a report.
  set(SABODEM_SANITIZE_FLAGS
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_compile_options(${SABODEM_SANITIZE_FLAGS})
  add_link_options(${SABODEM_SANITIZE_FLAGS})
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)

# Every project header is addressed by its path under sabodem/ (#include "sabodem/engine/core/math.h"),
# in the build tree as when installed, so that no consumer's own engine/ or server/ folder can stand
# in for ours. The build tree's include/sabodem/ holds links to the source folders.
set(SABODEM_INCLUDE_ROOT ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${SABODEM_INCLUDE_ROOT}/sabodem)
foreach(component engine server client)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${component} ${SABODEM_INCLUDE_ROOT}/sabodem/${component}
    SYMBOLIC)
endforeach()

add_subdirectory(engine)
if(SABODEM_BUILD_SERVER)
  find_package(Protobuf REQUIRED)
  find_package(gRPC CONFIG REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET GLOBAL cairo)  # the plots
  # the metrics endpoint's HTTP: Debian's cpp-httplib is a compiled library (the header declares,
  # libcpp-httplib implements) built with OpenSSL, zlib and Brotli; pkg-config carries the
  # definitions that match it. GLOBAL: every directory's targets may link it.
  pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
  add_subdirectory(proto)
  add_subdirectory(server)
  add_subdirectory(client)
endif()

# ---- install: the binaries, the engine as a CMake package and pkg-config module, the API's
# proto files and the shipped cases (docs/operations.md) ----
install(EXPORT sabodemTargets NAMESPACE sabodem::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sabodem COMPONENT dev)
configure_package_config_file(cmake/sabodemConfig.cmake.in
  ${PROJECT_BINARY_DIR}/sabodemConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sabodem)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/sabodemConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/sabodemConfig.cmake ${PROJECT_BINARY_DIR}/sabodemConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sabodem COMPONENT dev)
# relocatable: from lib/pkgconfig (or lib/<multiarch>/pkgconfig) up to the prefix
file(RELATIVE_PATH SABODEM_PC_TO_PREFIX "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
string(REGEX REPLACE "/$" "" SABODEM_PC_TO_PREFIX "${SABODEM_PC_TO_PREFIX}")
configure_file(cmake/sabodem.pc.in ${PROJECT_BINARY_DIR}/sabodem.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/sabodem.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig
  COMPONENT dev)
install(DIRECTORY proto/sabodem DESTINATION ${CMAKE_INSTALL_DATADIR}/sabodem/proto
  COMPONENT runtime FILES_MATCHING PATTERN "*.proto")
install(DIRECTORY cases/ DESTINATION ${CMAKE_INSTALL_DATADIR}/sabodem/cases
  COMPONENT runtime FILES_MATCHING PATTERN "*.json")
if(SABODEM_BUILD_SERVER)
  # The service unit (lib/systemd/system: /usr/lib/systemd/system in the package) and the
  # template of its settings file, which the package's postinst copies to /etc/default when there
  # is none (deploy/debian/): a prefix install never writes outside its prefix.
  install(FILES deploy/systemd/sabodem-server.service
    DESTINATION lib/systemd/system COMPONENT runtime)
  install(FILES deploy/systemd/sabodem-server.default
    DESTINATION ${CMAKE_INSTALL_DATADIR}/sabodem/systemd COMPONENT runtime)
endif()
install(FILES docs/operations.md docs/api.md README.md
  DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
include(cmake/packaging.cmake)

if(SABODEM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
