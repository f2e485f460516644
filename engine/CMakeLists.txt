# The DEM engine: a plain C++20 library with no network, proto or server dependency.
add_library(sabodem_engine
  core/result.cc
  core/random.cc
  core/stability.cc
  core/state_archive.cc
  core/version.cc
  state/body_store.cc
  state/pipe_section.cc
  state/plane.cc
  state/structure.cc
  world/world.cc
  world/worker_team.cc
  world/sub_cycler.cc
  broad_phase/neighbour_grid.cc
  narrow_phase/joint_table.cc
  contact/contact_law_table.cc
  contact/pair_contact.cc
  contact/hertz_mindlin.cc
  contact/linear_spring_dashpot.cc
  contact/linear_unclipped.cc
  contact/contact_cache.cc
  contact/pair_partition.cc
  contact/contact_solver.cc
  bonds/connect_springs.cc
  bonds/grain_bonds.cc
  integrate/integrator.cc
  integrate/posture_matrix.cc
  timestep/time_step.cc
  observe/stage_profile.cc
  observe/load_evaluator.cc
  observe/load_cell_filter.cc
  observe/element_load.cc
  observe/load_history.cc
  scene/frame_builder.cc
  scene/dam_builder.cc
  flow/water_flow.cc
  scene/case_builder.cc
  scene/design_load.cc
  scene/boulder_feed.cc

)
# Headers include each other as "sabodem/engine/...": the build tree's include/ (links to the
# source folders, top-level CMakeLists.txt) when building, include/ when installed.
target_include_directories(sabodem_engine PUBLIC
  $<BUILD_INTERFACE:${SABODEM_INCLUDE_ROOT}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(sabodem_engine PROPERTIES EXPORT_NAME engine)
# The build's identity (engine/core/version.h): the project version, and the git revision as of
# configuring (a fresh configure, as CI and the README's first command do, takes the current one).
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} describe --always --dirty --abbrev=7
  OUTPUT_VARIABLE SABODEM_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT SABODEM_GIT_REVISION)
  set(SABODEM_GIT_REVISION unknown)
endif()
# On the target, not on version.cc alone: the fuzz tree's instrumented copy of this library takes
# the target's definitions (tests/fuzz/CMakeLists.txt), never a source file's.
target_compile_definitions(sabodem_engine PRIVATE
  SABODEM_VERSION="${PROJECT_VERSION}" SABODEM_GIT_REVISION="${SABODEM_GIT_REVISION}")
target_link_libraries(sabodem_engine PUBLIC Eigen3::Eigen Threads::Threads)
target_compile_options(sabodem_engine PRIVATE ${SABODEM_WARNINGS})
# sqrt() without the errno branch: the engine never reads errno, and the branch sits in every
# contact. Results are unchanged (IEEE sqrt is exact either way).
target_compile_options(sabodem_engine PRIVATE -fno-math-errno)
# No fused multiply-adds formed behind our back: a force must come out bitwise the same wherever
# it is computed (two threads compute a crossing pair's force each, contact/pair_partition.h),
# and whatever instruction set a build targets.
target_compile_options(sabodem_engine PRIVATE -ffp-contract=off)
# Eigen's own assertions stay on in Debug only; Release is -O3 -DNDEBUG

# The engine's API is its headers (no proto, no gRPC: those are the server's).
install(TARGETS sabodem_engine EXPORT sabodemTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sabodem/engine
  COMPONENT dev FILES_MATCHING PATTERN "*.h")
