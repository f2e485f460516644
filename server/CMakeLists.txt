find_path(CLI11_INCLUDE CLI/CLI.hpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# the results' VTK files zlib-compressed (vtk_poly_data.h); without zlib they are raw binary
find_package(ZLIB)

# The dashboard's page (server/api/dashboard/: HTML, CSS, JavaScript) compiled into the server as
# bytes, at build time, into the build tree: an installed server needs no asset path.
set(SABODEM_DASHBOARD_ASSETS
  ${CMAKE_CURRENT_SOURCE_DIR}/api/dashboard/index.html
  ${CMAKE_CURRENT_SOURCE_DIR}/api/dashboard/dashboard.js
  ${CMAKE_CURRENT_SOURCE_DIR}/api/dashboard/dashboard.css)
set(SABODEM_DASHBOARD_CC ${CMAKE_CURRENT_BINARY_DIR}/dashboard_assets.cc)
string(REPLACE ";" "|" SABODEM_DASHBOARD_ASSET_ARG "${SABODEM_DASHBOARD_ASSETS}")
add_custom_command(OUTPUT ${SABODEM_DASHBOARD_CC}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SABODEM_DASHBOARD_CC} -DASSETS=${SABODEM_DASHBOARD_ASSET_ARG}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/api/dashboard/embed_assets.cmake
  DEPENDS ${SABODEM_DASHBOARD_ASSETS} ${CMAKE_CURRENT_SOURCE_DIR}/api/dashboard/embed_assets.cmake
  COMMENT "Embedding the dashboard's page (server/api/dashboard/)"
  VERBATIM)

add_library(sabodem_server_lib
  # layers, lowest first (docs/architecture.md, "server/"; tools/check_layers.py)
  case/proto_json.cc
  case/violation.cc
  case/case_fields.cc
  case/field_ranges.cc
  case/case_mapping.cc
  case/case_schema.cc
  store/record_log.cc
  store/job_store.cc
  store/job_checkpoint.cc
  store/vtk_poly_data.cc
  store/result_files.cc
  jobs/ensemble_summary.cc
  jobs/wall_time_model.cc
  jobs/job_manager.cc
  jobs/load_follower.cc
  executors/subprocess.cc
  executors/local_executor.cc
  executors/member_worker.cc
  executors/member_copier.cc
  executors/batch_executor.cc
  executors/slurm_executor.cc
  sweeps/sweep_points.cc
  sweeps/sweep_manager.cc
  api/bearer_token.cc
  api/http_listener.cc
  api/http_dashboard.cc
  ${SABODEM_DASHBOARD_CC}
  api/metrics_endpoint.cc
  api/simulation_service.cc
  app/json_log_formatter.cc
  app/server_runtime.cc)
target_include_directories(sabodem_server_lib PUBLIC ${SABODEM_INCLUDE_ROOT})
if(SABODEM_FUZZ)
  # the parsers of what comes from outside (case files, record logs) with libFuzzer's comparison
  # tracing, so the fuzzers learn the bytes their checks compare against (CMakeLists.txt)
  set_source_files_properties(case/proto_json.cc case/violation.cc case/case_fields.cc
    case/field_ranges.cc case/case_mapping.cc store/record_log.cc
    PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
endif()
target_link_libraries(sabodem_server_lib PUBLIC sabodem_engine sabodem_proto gRPC::grpc++
  spdlog::spdlog Threads::Threads PRIVATE nlohmann_json::nlohmann_json PkgConfig::HTTPLIB)
target_compile_options(sabodem_server_lib PRIVATE ${SABODEM_WARNINGS})
if(ZLIB_FOUND)
  target_link_libraries(sabodem_server_lib PRIVATE ZLIB::ZLIB)
  target_compile_definitions(sabodem_server_lib PRIVATE SABODEM_HAVE_ZLIB)
endif()
# the build a checkpoint names (server/store/job_checkpoint.h)
target_compile_definitions(sabodem_server_lib PRIVATE SABODEM_VERSION="${PROJECT_VERSION}"
  SABODEM_BUILD_ID="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_BUILD_TYPE} native=${SABODEM_NATIVE} sanitize=${SABODEM_SANITIZE}")

add_executable(sabodem-server app/server_main.cc)
target_include_directories(sabodem-server PRIVATE ${CLI11_INCLUDE})
target_link_libraries(sabodem-server PRIVATE sabodem_server_lib)
target_compile_options(sabodem-server PRIVATE ${SABODEM_WARNINGS})
install(TARGETS sabodem-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
