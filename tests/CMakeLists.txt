include(GoogleTest)

# One executable per layer; each test carries the layer's label so that `ctest -L verification`
# (or unit, service, e2e, validation) selects it.
function(sabodem_test name label)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(${name} PRIVATE ${SABODEM_WARNINGS})
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

sabodem_test(engine_verification verification
  SOURCES
    verification/normal_impact_test.cc
    verification/contact_onset_test.cc
    verification/hertz_mindlin_test.cc
    verification/unclipped_law_test.cc
    verification/load_cell_filter_test.cc
    verification/energy_momentum_test.cc
    verification/friction_test.cc
    verification/cylinder_contact_test.cc
    verification/statics_stability_test.cc
    verification/rotation_test.cc
    verification/determinism_rolling_test.cc
    verification/frame_test.cc
    verification/dam_test.cc
    verification/multi_rate_test.cc
    verification/checkpoint_test.cc
    verification/voidage_drag_test.cc
    verification/grain_test.cc
    support/chute_scene.cc
  LIBS sabodem_engine)

# Verification checks that take minutes: not in the default run (README)
sabodem_test(engine_verification_long verification-long
  SOURCES verification_long/multi_rate_energy_test.cc
  LIBS sabodem_engine)

sabodem_test(engine_unit unit
  SOURCES
    unit/engine_unit_test.cc
    unit/dam_unit_test.cc
    unit/flow_unit_test.cc
    unit/boulder_feed_unit_test.cc
    unit/load_history_unit_test.cc
    unit/element_load_unit_test.cc
  LIBS sabodem_engine)


# Benchmarks are programs that print figures, never timed tests (docs/benchmarks.md).
add_executable(bench_engine bench/bench_engine.cc support/chute_scene.cc)
target_link_libraries(bench_engine PRIVATE sabodem_engine)
if(SABODEM_BUILD_SERVER)  # --case: read a case file through the service's parser
  target_link_libraries(bench_engine PRIVATE sabodem_server_lib)
  target_compile_definitions(bench_engine PRIVATE SABODEM_BENCH_CASES)
endif()
target_include_directories(bench_engine PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_options(bench_engine PRIVATE ${SABODEM_WARNINGS})

if(SABODEM_BUILD_SERVER)
  sabodem_test(server_unit unit
    SOURCES unit/server_unit_test.cc unit/sweep_unit_test.cc unit/executor_unit_test.cc
      unit/case_fields_unit_test.cc
    LIBS sabodem_server_lib)
  target_compile_definitions(server_unit PRIVATE SABODEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  sabodem_test(client_unit unit SOURCES unit/client_unit_test.cc unit/sweep_client_unit_test.cc
    LIBS sabodem_client_lib)
  # A test of the service against a real sabodem-server process (tests/support/service_fixture.h).
  function(sabodem_server_test name label source)
    sabodem_test(${name} ${label} SOURCES ${source} LIBS sabodem_proto gRPC::grpc++)
    target_compile_definitions(${name} PRIVATE
      SABODEM_SERVER_BINARY="$<TARGET_FILE:sabodem-server>")
    add_dependencies(${name} sabodem-server)
  endfunction()
  sabodem_server_test(service_tests service service/service_test.cc)
  sabodem_server_test(reliability_tests service service/reliability_test.cc)
  sabodem_server_test(resume_tests service service/resume_test.cc)
  sabodem_server_test(sweep_tests service service/sweep_test.cc)
  target_link_libraries(resume_tests PRIVATE sabodem_server_lib)  # crc32, to forge a header
  # label slurm: the Slurm executor on a one-node Slurm of its own (tests/slurm/slurm_cluster.sh,
  # as root with Debian's slurm-wlm and munge; skipped otherwise, failed in CI), ~1.5 min; in the
  # default run
  sabodem_server_test(slurm_tests slurm service/slurm_test.cc)
  target_compile_definitions(slurm_tests PRIVATE SABODEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  sabodem_server_test(metrics_tests service service/metrics_test.cc)
  target_link_libraries(metrics_tests PRIVATE PkgConfig::HTTPLIB)  # nlohmann: header-only
  sabodem_server_test(dashboard_tests service service/dashboard_test.cc)
  target_link_libraries(dashboard_tests PRIVATE PkgConfig::HTTPLIB)
  # label soak: 50 kill -9 and restarts, ~3 min; in the default run
  sabodem_server_test(soak_tests soak service/soak_test.cc)
endif()

# Python tests run with Debian's interpreter (its python3-grpcio, and python3-paraview's vtk module), whatever
# python3 comes first on PATH.
if(SABODEM_BUILD_SERVER)
  set(SABODEM_PY_ENV
    SABODEM_BIN=$<TARGET_FILE:sabodem>
    SABODEM_SERVER_BIN=$<TARGET_FILE:sabodem-server>
    SABODEM_SOURCE_DIR=${PROJECT_SOURCE_DIR})
  add_test(NAME python_client COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_python_client.py)
  set_tests_properties(python_client PROPERTIES LABELS service ENVIRONMENT "${SABODEM_PY_ENV}" TIMEOUT 300)
  # the Python package (client/python, sabodem_client): pip-installed into a temporary directory,
  # then run against a real server (Debian's python3-pip, python3-pandas)
  add_test(NAME python_package COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_python_package.py)
  set_tests_properties(python_package PROPERTIES LABELS service ENVIRONMENT "${SABODEM_PY_ENV}" TIMEOUT 300)
  foreach(t local_and_remote_runs_give_identical_loads_csv every_exit_code
            watch_resumes_after_the_server_restarts results_open_in_paraview_and_the_plot_is_an_image
            live_view_in_a_terminal_and_plain_when_piped json_output_for_scripts
            design_office_example_plots_a_gap_study sweep_runs_every_point_and_writes_sweep_csv
            tls_and_token_and_the_listening_rule
            help_topics_completion_and_man_pages
            case_schema_accepts_every_shipped_case_and_refuses_broken_ones)
    add_test(NAME e2e.${t} COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/e2e/test_cli.py Cli.test_${t})
    set_tests_properties(e2e.${t} PROPERTIES LABELS e2e ENVIRONMENT "${SABODEM_PY_ENV}" TIMEOUT 600)
  endforeach()
  # the results' VTK files read back (python3-paraview's vtk module) and `sabodem view`'s script rendered by
  # pvbatch offscreen when python3-paraview is installed (compiled only otherwise), ~15 s
  add_test(NAME e2e.vtk_results_read_back
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/e2e/test_vtk_results.py)
  set_tests_properties(e2e.vtk_results_read_back PROPERTIES LABELS e2e
    ENVIRONMENT "${SABODEM_PY_ENV}" TIMEOUT 300)
  # the live dashboard (--http-listen) in Debian's headless Chromium, ~10-15 s; exit 77 (skipped)
  # when no Chromium is installed
  add_test(NAME e2e.dashboard_in_a_browser
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/e2e/dashboard_browser_test.py)
  set_tests_properties(e2e.dashboard_in_a_browser PROPERTIES LABELS e2e
    ENVIRONMENT "${SABODEM_PY_ENV}" TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()

# docs/speed-accuracy.md, "Contact onset within the step": onset_accuracy [--h 0.8] (seconds)
add_executable(onset_accuracy bench/onset_accuracy.cc)
target_link_libraries(onset_accuracy PRIVATE sabodem_engine)
target_include_directories(onset_accuracy PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_options(onset_accuracy PRIVATE ${SABODEM_WARNINGS})

if(SABODEM_BUILD_SERVER)
  # docs/img/dam-frame.svg: dam_picture docs/img/dam-frame.svg
  add_executable(dam_picture bench/dam_picture.cc)
  target_link_libraries(dam_picture PRIVATE sabodem_engine PkgConfig::CAIRO)
  target_include_directories(dam_picture PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(dam_picture PRIVATE ${SABODEM_WARNINGS})
endif()

if(SABODEM_BUILD_SERVER)
  # docs/speed-accuracy.md: speed_accuracy docs/img   (about 22 minutes)
  add_executable(speed_accuracy bench/speed_accuracy.cc)
  target_link_libraries(speed_accuracy PRIVATE sabodem_server_lib PkgConfig::CAIRO)
  target_include_directories(speed_accuracy PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(speed_accuracy PRIVATE ${SABODEM_WARNINGS})
  target_compile_definitions(speed_accuracy PRIVATE SABODEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

if(SABODEM_BUILD_SERVER)
  add_executable(flume_validation validation/flume_validation_test.cc)
  target_link_libraries(flume_validation PRIVATE sabodem_server_lib GTest::gtest GTest::gtest_main)
  target_include_directories(flume_validation PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(flume_validation PRIVATE ${SABODEM_WARNINGS})
  target_compile_definitions(flume_validation PRIVATE SABODEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME validation.paper_flume_case COMMAND flume_validation
    --gtest_filter=Validation.PaperFlumeCaseEnsembleMatchesTheExperiment)
  # the trends of issue 16: 15 deg against 11.4 deg (5 seeds); 1000, 500 and 250 boulders (10
  # seeds each); ~20 min
  add_test(NAME validation.trends COMMAND flume_validation
    --gtest_filter=Validation.SteeperFlumeLoadsMoreAndEarlierTheLoadSaturatesWithTheSupply)
  # the paper's contact without a calibration, grains of two spheres: 10 seeds, and 5 with half the
  # supply; ~20 min
  add_test(NAME validation.grains COMMAND flume_validation
    --gtest_filter=Validation.GrainsWithoutACalibrationHoldAndFollowTheSupply)
  set_tests_properties(validation.paper_flume_case validation.trends validation.grains PROPERTIES
    LABELS validation TIMEOUT 3600)
endif()

if(SABODEM_FUZZ)
  add_subdirectory(fuzz)
endif()

# The installed tree as its users see it (tests/install/install_test.sh): label install, in the
# default run (~40 s: it compiles a small consumer twice).
if(SABODEM_BUILD_SERVER)
  add_test(NAME install.find_package_and_pkg_config
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_BINARY_DIR}
      ${PROJECT_SOURCE_DIR})
  set_tests_properties(install.find_package_and_pkg_config PROPERTIES LABELS install TIMEOUT 600)
  add_test(NAME install.systemd_unit_verifies
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/systemd_test.sh
      $<TARGET_FILE:sabodem-server> ${PROJECT_SOURCE_DIR})
  set_tests_properties(install.systemd_unit_verifies PROPERTIES LABELS install TIMEOUT 120)
  # the Debian packages (cpack -G DEB): file lists, dependencies, unpacked contents working
  add_test(NAME install.debian_packages
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/deb_test.sh ${PROJECT_BINARY_DIR}
      ${PROJECT_SOURCE_DIR})
  set_tests_properties(install.debian_packages PROPERTIES LABELS install TIMEOUT 600)
  # deploy/container/Containerfile: its shape, its package lists, its entrypoint and health check
  add_test(NAME install.container_image_parts
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/container_test.sh ${PROJECT_BINARY_DIR}
      ${PROJECT_SOURCE_DIR})
  set_tests_properties(install.container_image_parts PROPERTIES LABELS install TIMEOUT 300)
  # deploy/kubernetes against the Kubernetes schema and each other, offline (node, npm ci)
  add_test(NAME install.kubernetes_manifests_validate
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/kubernetes_test.sh ${PROJECT_SOURCE_DIR}
      ${CMAKE_CURRENT_BINARY_DIR}/kubernetes-validate)
  set_tests_properties(install.kubernetes_manifests_validate PROPERTIES LABELS install TIMEOUT 300)
endif()

# docs/case-reference.md is what `sabodem schema --markdown` prints from the field table: it must
# be current (to renew it: sabodem schema --markdown > docs/case-reference.md)
if(SABODEM_BUILD_SERVER)
  add_test(NAME docs.case_reference_is_current
    COMMAND sh -c "\"$1\" schema --markdown | diff -u \"$2\" - && echo current"
      sh $<TARGET_FILE:sabodem> ${PROJECT_SOURCE_DIR}/docs/case-reference.md)
  set_tests_properties(docs.case_reference_is_current PROPERTIES LABELS unit TIMEOUT 60)
endif()

# The layers of docs/architecture.md hold in the code (tools/check_layers.py: no include against
# the declared order, no cycle between modules), and the check fails on each kind of bad include
# planted in a copy of the tree (tools/check_layers_test.py).
add_test(NAME tools.layer_check COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/check_layers.py)
add_test(NAME tools.layer_check_catches_bad_includes
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/check_layers_test.py)
set_tests_properties(tools.layer_check tools.layer_check_catches_bad_includes PROPERTIES
  LABELS unit TIMEOUT 120)
