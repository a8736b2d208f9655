find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# One executable per test file (tests/<module>_test.cpp), so a crash names its module.
file(GLOB MIMIC_TEST_SOURCES CONFIGURE_DEPENDS *_test.cpp)
foreach(src ${MIMIC_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mimic_core mimic_warnings GTest::gtest_main GTest::gmock)
  if(TARGET mimic_render)
    target_link_libraries(${name} PRIVATE mimic_render)
  endif()
  if(TARGET mimic_viewer)
    target_link_libraries(${name} PRIVATE mimic_viewer)
  endif()
  if(TARGET mimic_hid)
    target_link_libraries(${name} PRIVATE mimic_hid)
  endif()
  target_compile_definitions(${name} PRIVATE
    MIMIC_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    MIMIC_BINARY="$<TARGET_FILE:mimic>"
    MIMIC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(MIMIC_SANITIZE)
    target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src/app/sanitizer_defaults.cpp)
  endif()
  add_dependencies(${name} mimic)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# The EXR test reads files back with OpenEXR's own API, independently of the writer.
if(TARGET render_exr_test)
  find_package(OpenEXR CONFIG REQUIRED)
  target_link_libraries(render_exr_test PRIVATE OpenEXR::OpenEXR)
endif()
