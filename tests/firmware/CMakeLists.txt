# Firmware tests: host unit tests (gtest + CTest), the Eigen reference filter, and the
# log replay / PIL tape tools.
add_library(fw_io STATIC fw_io.cpp)
target_link_libraries(fw_io PUBLIC oscnav_fw oscnav_sim)
target_include_directories(fw_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(fw_replay fw_replay.cpp)
target_link_libraries(fw_replay PRIVATE fw_io)
target_compile_options(fw_replay PRIVATE -Wall -Wextra -Werror)
