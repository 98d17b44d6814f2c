# The plant section of a preset read into core's typed plant configuration (Qt Core): used by
# the run configuration and identify (app/); the sim backend takes the typed value.
add_library(riasmc_plant_section STATIC plant_section.cpp plant_section.h)
target_link_libraries(riasmc_plant_section PUBLIC riasmc_core Qt6::Core PRIVATE riasmc_warnings)

# The simulated-plant backend (configured with a typed PlantConfig): testable logic in a static
# library, the plugin a thin factory.
add_library(riasmc_sim STATIC sim_device.cpp sim_device.h)
target_link_libraries(riasmc_sim PUBLIC riasmc_device PRIVATE riasmc_warnings)

riasmc_add_device_plugin(riasmc_device_sim SOURCES sim_plugin.cpp sim.json LIBS riasmc_sim)
