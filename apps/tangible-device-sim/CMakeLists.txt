# tangible-device-sim: a simulated haptic device on the far side of the UDP protocol.
add_executable(tangible-device-sim main.cpp)
target_link_libraries(tangible-device-sim PRIVATE tangible::core CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json tangible_warnings)
