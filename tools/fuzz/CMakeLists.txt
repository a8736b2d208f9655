# libFuzzer targets, one per parser of outside data (tools/fuzz/<parser>_fuzz.cpp).
# Configure with CC=clang CXX=clang++ -DMIMIC_FUZZ=ON; tools/run-fuzzers.sh runs them for a bounded time.
file(GLOB MIMIC_FUZZ_SOURCES CONFIGURE_DEPENDS *_fuzz.cpp)
foreach(src ${MIMIC_FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mimic_core)
  if(TARGET mimic_hid)
    target_link_libraries(${name} PRIVATE mimic_hid)
  endif()
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
