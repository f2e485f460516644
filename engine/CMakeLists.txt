# The DEM engine: a plain C++20 library with no network, proto or server dependency.
add_library(sabodem_engine
  core/result.cc
  core/random.cc
  core/state_archive.cc
  state/body_store.cc
  state/plane.cc
  state/structure.cc
  world/world.cc
  world/worker_team.cc
  world/sub_cycler.cc
  broad_phase/neighbour_grid.cc
  narrow_phase/joint_table.cc
  contact/contact_params.cc
  contact/contact_law_table.cc
  contact/linear_spring_dashpot.cc
  contact/contact_cache.cc
  contact/pair_partition.cc
  contact/contact_solver.cc
  bonds/connect_springs.cc
  integrate/integrator.cc
  integrate/posture_matrix.cc
  timestep/time_step.cc
  observe/stage_profile.cc
  observe/load_evaluator.cc
  observe/load_history.cc
  scene/frame_builder.cc
  scene/dam_builder.cc
  flow/water_flow.cc
  scene/case_builder.cc
  scene/design_load.cc
  scene/boulder_feed.cc

)
target_include_directories(sabodem_engine PUBLIC ${PROJECT_SOURCE_DIR})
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
