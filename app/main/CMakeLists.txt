# main(): the executable above everything: starts the GUI with no command, else the command line.
add_executable(riasmc-tuner main.cpp)
# The built-in backend plugins must exist for a run: build them with the executable.
add_dependencies(riasmc-tuner riasmc_device_sim)
target_link_libraries(riasmc-tuner PRIVATE riasmc_app riasmc_warnings)
# The GUI (ui/) when it is part of the build: main() starts it with no command.
if(RIASMC_BUILD_GUI)
  target_link_libraries(riasmc-tuner PRIVATE riasmc_ui)
  target_compile_definitions(riasmc-tuner PRIVATE RIASMC_HAVE_GUI=1)
else()
  target_compile_definitions(riasmc-tuner PRIVATE RIASMC_HAVE_GUI=0)
endif()
riasmc_hardened(riasmc-tuner)
install(TARGETS riasmc-tuner RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
