# Firmware core: portable C11, no heap, no stdio. Host builds: double (default) and float.
set(FW_SOURCES
  src/on_config.c
  src/on_ephemeris.c
  src/on_filter.c
  src/on_geodesy.c
  src/on_model.c
  src/on_select.c
  src/on_ud.c
  src/on_can.c)
set(FW_WARNINGS -Wall -Wextra -Werror -Wshadow -Wvla -Wstrict-prototypes -Wmissing-prototypes)

add_library(oscnav_fw STATIC ${FW_SOURCES})
target_include_directories(oscnav_fw PUBLIC include)
target_compile_options(oscnav_fw PRIVATE ${FW_WARNINGS} -std=c11)
target_link_libraries(oscnav_fw PUBLIC m)

add_library(oscnav_fw_float STATIC ${FW_SOURCES})
target_include_directories(oscnav_fw_float PUBLIC include)
target_compile_definitions(oscnav_fw_float PUBLIC OSCNAV_USE_FLOAT)
target_compile_options(oscnav_fw_float PRIVATE ${FW_WARNINGS} -std=c11 -Wconversion -Wdouble-promotion)
target_link_libraries(oscnav_fw_float PUBLIC m)
set_target_properties(oscnav_fw oscnav_fw_float PROPERTIES C_EXTENSIONS OFF)
