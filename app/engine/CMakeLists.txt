# The control engine: the loop on its own thread with mailbox, safety layer, watchdog,
# telemetry rings, and the crash-safe recorder. Qt-free; it sits above the device interface
# (devices/), so it lives in app/, not in core/.
add_library(riasmc_engine STATIC
  engine.cpp engine.h
  safety_layer.cpp safety_layer.h
  device_io.cpp device_io.h
  recorder.cpp recorder.h
  udp_stream.cpp udp_stream.h
)
target_link_libraries(riasmc_engine PUBLIC riasmc_core riasmc_device PRIVATE riasmc_warnings)
