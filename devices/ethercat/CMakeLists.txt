# EtherCAT backend: a small master for Beckhoff analog terminals (riasmc_ethercat, Qt-free),
# the virtual segment that emulates them (riasmc_ethercat_sim + riasmc-ethercat-sim) and the
# Qt plugin (riasmc_device_ethercat), a thin factory over the library.
find_package(Threads REQUIRED)

add_library(riasmc_ethercat STATIC
  ec_protocol.h
  ec_frame.cpp ec_frame.h
  ec_ethernet.cpp ec_ethernet.h
  ec_transport.cpp ec_transport.h
  ec_udp_transport.cpp ec_udp_transport.h
  ec_raw_transport.cpp ec_raw_transport.h
  ec_slave.h
  ec_master.cpp ec_master.h
  ec_coe.cpp ec_coe.h
  ec_scan.cpp ec_scan.h
  ec_process_mapping.cpp ec_process_mapping.h
  ethercat_device.cpp ethercat_device.h
)
target_include_directories(riasmc_ethercat PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(riasmc_ethercat PUBLIC riasmc_device Threads::Threads PRIVATE riasmc_warnings)
set_target_properties(riasmc_ethercat PROPERTIES AUTOMOC OFF)

# The virtual segment. It needs only the header-only core/plant.h, not riasmc_core.
add_library(riasmc_ethercat_sim STATIC
  sim/virtual_esc.cpp sim/virtual_esc.h
  sim/sii_image.cpp sim/sii_image.h
  sim/coe_server.cpp sim/coe_server.h
  sim/virtual_terminal.cpp sim/virtual_terminal.h
  sim/virtual_segment.cpp sim/virtual_segment.h
  sim/segment_server.cpp sim/segment_server.h
)
target_link_libraries(riasmc_ethercat_sim PUBLIC riasmc_ethercat riasmc_device_common PRIVATE riasmc_warnings)
set_target_properties(riasmc_ethercat_sim PROPERTIES AUTOMOC OFF)

# The program (--plant sma: the SMA model of core/sma_plant.h). Only the program links
# riasmc_core; the libraries and tests need nothing but core/plant.h.
riasmc_add_simulator(riasmc-ethercat-sim SOURCES sim/sim_main.cpp
  LIBS riasmc_ethercat_sim riasmc_device_common)

riasmc_add_device_plugin(riasmc_device_ethercat
  SOURCES ethercat_plugin.cpp ethercat.json
  LIBS riasmc_ethercat)
