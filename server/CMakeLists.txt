find_path(CLI11_INCLUDE CLI/CLI.hpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# the results' VTK files zlib-compressed (vtk_poly_data.h); without zlib they are raw binary
find_package(ZLIB)

# The dashboard's page (server/dashboard/: HTML, CSS, JavaScript) compiled into the server as
# bytes, at build time, into the build tree: an installed server needs no asset path.
set(SABODEM_DASHBOARD_ASSETS
  ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/index.html
  ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/dashboard.js
  ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/dashboard.css)
set(SABODEM_DASHBOARD_CC ${CMAKE_CURRENT_BINARY_DIR}/dashboard_assets.cc)
string(REPLACE ";" "|" SABODEM_DASHBOARD_ASSET_ARG "${SABODEM_DASHBOARD_ASSETS}")
add_custom_command(OUTPUT ${SABODEM_DASHBOARD_CC}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SABODEM_DASHBOARD_CC} -DASSETS=${SABODEM_DASHBOARD_ASSET_ARG}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/embed_assets.cmake
  DEPENDS ${SABODEM_DASHBOARD_ASSETS} ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/embed_assets.cmake
  COMMENT "Embedding the dashboard's page (server/dashboard/)"
  VERBATIM)

add_library(sabodem_server_lib
  case_mapping.cc
  field_ranges.cc
  member_copier.cc
  record_log.cc
  job_store.cc
  job_checkpoint.cc
  job_manager.cc
  local_executor.cc
  member_worker.cc
  slurm_executor.cc
  subprocess.cc
  result_files.cc
  vtk_poly_data.cc
  simulation_service.cc
  server_runtime.cc
  metrics_endpoint.cc
  http_dashboard.cc
  http_listener.cc
  bearer_token.cc
  wall_time_model.cc
  ensemble_summary.cc
  sweep_points.cc
  sweep_manager.cc
  load_follower.cc
  ${SABODEM_DASHBOARD_CC}
  json_log_formatter.cc
  proto_json.cc
  case_schema.cc)
target_include_directories(sabodem_server_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sabodem_server_lib PUBLIC sabodem_engine sabodem_proto gRPC::grpc++
  spdlog::spdlog Threads::Threads PRIVATE nlohmann_json::nlohmann_json PkgConfig::HTTPLIB)
target_compile_options(sabodem_server_lib PRIVATE ${SABODEM_WARNINGS})
if(ZLIB_FOUND)
  target_link_libraries(sabodem_server_lib PRIVATE ZLIB::ZLIB)
  target_compile_definitions(sabodem_server_lib PRIVATE SABODEM_HAVE_ZLIB)
endif()
# the build a checkpoint names (server/job_checkpoint.h)
target_compile_definitions(sabodem_server_lib PRIVATE SABODEM_VERSION="${PROJECT_VERSION}"
  SABODEM_BUILD_ID="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_BUILD_TYPE} native=${SABODEM_NATIVE} sanitize=${SABODEM_SANITIZE}")

add_executable(sabodem-server server_main.cc)
target_include_directories(sabodem-server PRIVATE ${CLI11_INCLUDE})
target_link_libraries(sabodem-server PRIVATE sabodem_server_lib)
target_compile_options(sabodem-server PRIVATE ${SABODEM_WARNINGS})
install(TARGETS sabodem-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
