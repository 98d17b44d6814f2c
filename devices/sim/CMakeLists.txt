# The simulated-plant backend: testable logic in a static library, the plugin a thin factory.
add_library(riasmc_sim STATIC plant_factory.cpp plant_factory.h sim_device.cpp sim_device.h)
target_link_libraries(riasmc_sim PUBLIC riasmc_core riasmc_device Qt6::Core PRIVATE riasmc_warnings)

riasmc_add_device_plugin(riasmc_device_sim SOURCES sim_plugin.cpp sim.json LIBS riasmc_sim)
