# libFuzzer targets (clang only: configure with -DOSCNAV_FUZZ=ON and CC/CXX = clang; see
# tools/fuzz.sh). Each links the code under test built with ASan + UBSan + fuzzer coverage.
foreach(target fuzz_firmware_api fuzz_sil_decode fuzz_can)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_firmware_api PRIVATE fw_io)
target_include_directories(fuzz_firmware_api PRIVATE ${PROJECT_SOURCE_DIR}/tests/firmware)
target_compile_definitions(fuzz_firmware_api PRIVATE OSCNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(fuzz_sil_decode PRIVATE oscnav_sil_port)
target_link_libraries(fuzz_can PRIVATE oscnav_fw)
