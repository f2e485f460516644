add_library(sabodem_client_lib cli_support.cc connection.cc force_unit.cc live_view.cc load_plot.cc help_topics.cc
  sweep_command.cc sweep_results.cc sweep_view.cc
  view_script.cc)
target_include_directories(sabodem_client_lib PUBLIC ${SABODEM_INCLUDE_ROOT} ${CLI11_INCLUDE})
# the client talks only to the proto; the in-process server is the one way in to the engine
target_link_libraries(sabodem_client_lib PUBLIC sabodem_proto sabodem_server_lib PkgConfig::CAIRO)
target_compile_options(sabodem_client_lib PRIVATE ${SABODEM_WARNINGS})

add_executable(sabodem main.cc)
target_link_libraries(sabodem PRIVATE sabodem_client_lib)
target_compile_options(sabodem PRIVATE ${SABODEM_WARNINGS})
install(TARGETS sabodem RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)

# bash completion, and man pages made by help2man from the programs' own --help and --version
# (with `sabodem help --man`'s sections: exit status, environment, files) when help2man is
# there (deploy/install-deps.sh installs it; a build without it has no man pages, and says so)
install(FILES completion/sabodem.bash DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
  RENAME sabodem COMPONENT runtime)
find_program(HELP2MAN help2man)
if(HELP2MAN)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/sabodem.1
    COMMAND $<TARGET_FILE:sabodem> help --man > ${CMAKE_CURRENT_BINARY_DIR}/sabodem.h2m
    COMMAND ${HELP2MAN} --no-info --no-discard-stderr
      --name "debris-flow loads on steel open Sabo dams (DEM), run locally or on a server"
      --include ${CMAKE_CURRENT_BINARY_DIR}/sabodem.h2m
      --output ${CMAKE_CURRENT_BINARY_DIR}/sabodem.1 $<TARGET_FILE:sabodem>
    DEPENDS sabodem VERBATIM)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/sabodem-server.1
    COMMAND ${HELP2MAN} --no-info --no-discard-stderr
      --name "the sabodem simulation service (gRPC)"
      --output ${CMAKE_CURRENT_BINARY_DIR}/sabodem-server.1 $<TARGET_FILE:sabodem-server>
    DEPENDS sabodem-server VERBATIM)
  add_custom_target(sabodem_man ALL
    DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/sabodem.1 ${CMAKE_CURRENT_BINARY_DIR}/sabodem-server.1)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sabodem.1 ${CMAKE_CURRENT_BINARY_DIR}/sabodem-server.1
    DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT runtime)
else()
  message(STATUS "help2man not found: no man pages (deploy/install-deps.sh installs it)")
endif()
