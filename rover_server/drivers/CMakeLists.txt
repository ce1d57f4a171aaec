# The rover's drivers (docs/api.md, "Drivers"): narrow interfaces, simulated implementations over
# common/sim, serial devices over Boost.Asio (the only place Asio is used), recorded-scan replay
# (a folder of scan files, or an archived mission read through db/).
tm_add_library(tm_rover_drivers
  SOURCES driver_health.cpp lidar_driver.cpp sim_body.cpp nmea.cpp imu_packet.cpp
          serial_port.cpp serial_sensors.cpp archive_scans.cpp
  DEPS tm_core tm_sim tm_sim_motion tm_estimation tm_guidance Threads::Threads
  PRIVATE_DEPS tm_io tm_db)
