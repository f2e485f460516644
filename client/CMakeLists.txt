add_library(sabodem_client_lib connection.cc live_view.cc load_plot.cc)
target_include_directories(sabodem_client_lib PUBLIC ${PROJECT_SOURCE_DIR} ${CLI11_INCLUDE})
# the client talks only to the proto; the in-process server is the one way in to the engine
target_link_libraries(sabodem_client_lib PUBLIC sabodem_proto sabodem_server_lib PkgConfig::CAIRO)
target_compile_options(sabodem_client_lib PRIVATE ${SABODEM_WARNINGS})

add_executable(sabodem main.cc)
target_link_libraries(sabodem PRIVATE sabodem_client_lib)
target_compile_options(sabodem PRIVATE ${SABODEM_WARNINGS})
install(TARGETS sabodem RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
