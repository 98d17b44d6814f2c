# The simulated-plant backend (configured with a typed PlantConfig): testable logic in a static
# library, the plugin a thin factory.
add_library(riasmc_sim STATIC sim_device.cpp sim_device.h)
target_link_libraries(riasmc_sim PUBLIC riasmc_device PRIVATE riasmc_warnings)

riasmc_add_device_plugin(riasmc_device_sim SOURCES sim_plugin.cpp sim.json LIBS riasmc_sim)
