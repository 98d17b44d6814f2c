# The run logic under the GUI and the command line: run configuration, sessions, commands,
# compare, identify and the tuner. The executable (main/) sits above both this and ui/.
add_subdirectory(engine)
find_package(Pagmo REQUIRED)
# NLopt: the search of `calibrate` (app/calibrate.h).
find_package(NLopt REQUIRED)
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/app/version.h @ONLY)

add_library(riasmc_app STATIC
  run_config.cpp run_config.h
  param_json.cpp param_json.h
  plant_json.cpp plant_json.h
  runner.cpp runner.h
  run_session.cpp run_session.h
  run_controller.cpp run_controller.h
  plot_common.cpp plot_common.h
  plot_renderer.cpp plot_renderer.h
  compare.cpp compare.h
  identify.cpp identify.h
  commands.cpp commands.h
  output_paths.cpp output_paths.h
  commands_sma.cpp commands_sma.h
  commands_ethercat.cpp commands_ethercat.h
  weights.cpp weights.h
  tune_eval.cpp tune_eval.h
  tune_space.cpp tune_space.h
  tune.cpp tune.h
  tune_report.cpp tune_text.h
  compare_test_set.cpp compare_test_set.h
  pagmo_search.cpp pagmo_search.h
  commands_tune.cpp commands_tune.h
  cli_options.cpp cli_options.h
  file_names.cpp file_names.h
  json_reader.cpp json_reader.h
  calibrate.cpp calibrate.h
)
target_include_directories(riasmc_app PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/include)
target_link_libraries(riasmc_app PUBLIC riasmc_core riasmc_engine riasmc_device riasmc_device_loader
  riasmc_ethercat
  riasmc_resources Qt6::Core Qt6::Gui ${CMAKE_DL_LIBS}
  PRIVATE riasmc_warnings NLopt::nlopt)
target_compile_definitions(riasmc_app PRIVATE
  RIASMC_INSTALL_LIB_DIR="${CMAKE_INSTALL_PREFIX}/lib/riasmc-tuner")

# pagmo2's NSGA-II, CMA-ES and MOEA/D in a module that only `tune` loads (app/pagmo_search.h):
# linked into the executable, libpagmo's load (about 35 MB of tables and relocations) costs
# every command.
add_library(riasmc_pagmo MODULE pagmo_module.cpp pagmo_search.h)
target_include_directories(riasmc_pagmo PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(riasmc_pagmo PRIVATE Pagmo::pagmo riasmc_warnings)
if(RIASMC_SANITIZE)
  # pagmo's classes hold Eigen members that libpagmo (built without sanitizers) allocates and
  # frees with the system's malloc; under ASan, Eigen's headers switch to their own aligned
  # allocator, and a vector made here is freed there with the other one. Keep the library's.
  target_compile_definitions(riasmc_pagmo PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
set_target_properties(riasmc_pagmo PROPERTIES PREFIX ""
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
riasmc_hardened(riasmc_pagmo)
install(TARGETS riasmc_pagmo LIBRARY DESTINATION lib/riasmc-tuner)
add_dependencies(riasmc_app riasmc_pagmo)

add_subdirectory(main)
