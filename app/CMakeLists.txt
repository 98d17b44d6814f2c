# main(): the GUI, the headless runner and the command line.
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/app/version.h @ONLY)

add_library(riasmc_app STATIC
  run_config.cpp run_config.h
  runner.cpp runner.h
  run_session.cpp run_session.h
  plot_common.cpp plot_common.h
  plot_renderer.cpp plot_renderer.h
  compare.cpp compare.h
  identify.cpp identify.h
  commands.cpp commands.h
  output_paths.cpp output_paths.h
  commands_sma.cpp commands_sma.h
)
target_include_directories(riasmc_app PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/include)
target_link_libraries(riasmc_app PUBLIC riasmc_core riasmc_engine riasmc_device riasmc_device_loader riasmc_sim
  riasmc_resources Qt6::Core Qt6::Gui
  PRIVATE riasmc_warnings)

add_executable(riasmc-tuner main.cpp)
# The built-in backend plugins must exist for a run: build them with the executable.
add_dependencies(riasmc-tuner riasmc_device_sim)
target_link_libraries(riasmc-tuner PRIVATE riasmc_app riasmc_warnings)
# The GUI (ui/) when it is part of the build: main() starts it with no command.
if(TARGET riasmc_ui)
  target_link_libraries(riasmc-tuner PRIVATE riasmc_ui)
  target_compile_definitions(riasmc-tuner PRIVATE RIASMC_HAVE_GUI=1)
else()
  target_compile_definitions(riasmc-tuner PRIVATE RIASMC_HAVE_GUI=0)
endif()
install(TARGETS riasmc-tuner RUNTIME DESTINATION bin)
