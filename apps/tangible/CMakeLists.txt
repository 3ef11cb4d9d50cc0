add_executable(tangible main.cpp)
target_link_libraries(tangible PRIVATE tangible::core CLI11::CLI11 fmt::fmt tangible_warnings)
