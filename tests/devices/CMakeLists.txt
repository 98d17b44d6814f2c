# Test plugins: a working fake backend (its own folder, RIASMC_FAKE_PLUGIN_DIR: cmake/
# riasmc.cmake) and broken ones (another folder).
set(BROKEN_PLUGIN_DIR ${CMAKE_BINARY_DIR}/bin/broken-plugins)

add_library(riasmc_test_fake_plugin MODULE fake_plugin.cpp fake.json fake_device.h)
target_link_libraries(riasmc_test_fake_plugin PRIVATE riasmc_device_plugin)
set_target_properties(riasmc_test_fake_plugin PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${RIASMC_FAKE_PLUGIN_DIR} PREFIX "")

add_library(riasmc_test_wrong_iid MODULE wrong_iid_plugin.cpp)
target_link_libraries(riasmc_test_wrong_iid PRIVATE Qt6::Core)
add_library(riasmc_test_missing_symbol MODULE missing_symbol_plugin.cpp)
target_link_libraries(riasmc_test_missing_symbol PRIVATE riasmc_device_plugin)
# The unresolved symbol is the point of this plugin: let the linker leave it undefined.
target_link_options(riasmc_test_missing_symbol PRIVATE -Wl,--unresolved-symbols=ignore-all)
set_target_properties(riasmc_test_wrong_iid riasmc_test_missing_symbol PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${BROKEN_PLUGIN_DIR} PREFIX "")
file(WRITE ${BROKEN_PLUGIN_DIR}/not_a_plugin.so "this is not an ELF file\n")

riasmc_add_qtest(tst_plugin_loader SOURCES tst_plugin_loader.cpp LIBS riasmc_device_loader LABELS devices)
target_compile_definitions(tst_plugin_loader PRIVATE BROKEN_PLUGIN_DIR="${BROKEN_PLUGIN_DIR}")
add_dependencies(tst_plugin_loader riasmc_test_fake_plugin riasmc_test_wrong_iid riasmc_test_missing_symbol riasmc_device_sim)

riasmc_add_qtest(tst_device_lifecycle SOURCES tst_device_lifecycle.cpp LIBS riasmc_engine riasmc_sim LABELS devices)
add_dependencies(tst_device_lifecycle riasmc_test_fake_plugin riasmc-tuner riasmc_test_platform_plugin)
# Under file capabilities no environment variable chooses code (RIASMC_PLUGIN_PATH, Qt's
# QT_PLUGIN_PATH, QT_QPA_*), and plugin files are checked like their folders.
add_library(riasmc_test_platform_plugin MODULE platform_plugin.cpp platform_plugin.json)
target_link_libraries(riasmc_test_platform_plugin PRIVATE Qt6::Core ${CMAKE_DL_LIBS})
set_target_properties(riasmc_test_platform_plugin PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin/planted-plugins PREFIX "")
add_test(NAME tst_plugin_path_secure
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plugin_path_secure_test.sh ${CMAKE_BINARY_DIR}/bin
    ${RIASMC_FAKE_PLUGIN_DIR} ${CMAKE_BINARY_DIR}/bin/planted-plugins)
set_tests_properties(tst_plugin_path_secure PROPERTIES LABELS devices TIMEOUT 60 SKIP_RETURN_CODE 77)

# devices/common: the one first-order test plant and the option parser of the simulators.
riasmc_add_qtest(tst_device_common SOURCES tst_device_common.cpp LIBS riasmc_device_common
  LABELS devices TIMEOUT 30)

if(TARGET tst_run_controller) # tests/app: the run controller's fault paths
  add_dependencies(tst_run_controller riasmc_test_fake_plugin)
endif()
