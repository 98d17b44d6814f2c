# The run logic under the GUI and the command line: run configuration, sessions, commands,
# compare, identify and the tuner. The executable (main/) sits above both this and ui/.
add_subdirectory(engine)
find_package(Pagmo REQUIRED)
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/app/version.h @ONLY)

add_library(riasmc_app STATIC
  run_config.cpp run_config.h
  param_json.cpp param_json.h
  runner.cpp runner.h
  run_session.cpp run_session.h
  plot_common.cpp plot_common.h
  plot_renderer.cpp plot_renderer.h
  compare.cpp compare.h
  identify.cpp identify.h
  commands.cpp commands.h
  output_paths.cpp output_paths.h
  commands_sma.cpp commands_sma.h
  weights.cpp weights.h
  tune_eval.cpp tune_eval.h
  tune_space.cpp tune_space.h
  tune.cpp tune.h
  commands_tune.cpp commands_tune.h
  cli_options.cpp cli_options.h
)
target_include_directories(riasmc_app PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/include)
target_link_libraries(riasmc_app PUBLIC riasmc_core riasmc_engine riasmc_device riasmc_device_loader
  riasmc_plant_section riasmc_resources Qt6::Core Qt6::Gui Pagmo::pagmo
  PRIVATE riasmc_warnings)

add_subdirectory(main)
