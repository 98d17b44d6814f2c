# The device interface (Qt-free) and one folder per backend plugin.
add_library(riasmc_device STATIC device.cpp device.h latest_value.h)
target_include_directories(riasmc_device PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(riasmc_device PUBLIC riasmc_core PRIVATE riasmc_warnings)

# Shared by the device simulators and the Qt-free device programs: the one first-order test
# plant (needs only the header core/plant.h) and the one option parser.
add_library(riasmc_device_common STATIC
  common/first_order_plant.cpp common/first_order_plant.h
  common/option_parser.cpp common/option_parser.h)
target_include_directories(riasmc_device_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(riasmc_device_common PUBLIC riasmc_core PRIVATE riasmc_warnings)
set_target_properties(riasmc_device_common PROPERTIES AUTOMOC OFF)

# The Qt plugin interface (header only) for backends and the loader.
add_library(riasmc_device_plugin INTERFACE)
target_link_libraries(riasmc_device_plugin INTERFACE riasmc_device Qt6::Core)

# Plugin discovery (Qt Core: QPluginLoader).
add_library(riasmc_device_loader STATIC plugin_loader.cpp plugin_loader.h)
target_link_libraries(riasmc_device_loader PUBLIC riasmc_device_plugin PRIVATE riasmc_warnings)
target_compile_definitions(riasmc_device_loader PRIVATE
  RIASMC_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/lib/riasmc-tuner/plugins")

# riasmc_add_device_plugin(NAME SOURCES ... LIBS ...): a backend as a Qt MODULE in bin/plugins.
function(riasmc_add_device_plugin name)
  cmake_parse_arguments(P "" "" "SOURCES;LIBS" ${ARGN})
  add_library(${name} MODULE ${P_SOURCES})
  target_link_libraries(${name} PRIVATE riasmc_device_plugin riasmc_warnings ${P_LIBS})
  set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${RIASMC_PLUGIN_OUTPUT_DIR} PREFIX "")
  riasmc_hardened(${name})
  install(TARGETS ${name} LIBRARY DESTINATION lib/riasmc-tuner/plugins)
endfunction()

add_subdirectory(sim)
add_subdirectory(serial)
add_subdirectory(ethercat)
