# mimic_core: geometry, spline mask, solvers, IO. Never GL, windows or HID.
file(GLOB_RECURSE MIMIC_CORE_SOURCES CONFIGURE_DEPENDS
  geometry/*.cpp mask/*.cpp io/*.cpp util/*.cpp bulge/*.cpp sim/*.cpp anim/*.cpp transfer/*.cpp)
# The reference mask is compiled in, so the binary works without the source tree.
set(MIMIC_EMBEDDED_MASK ${CMAKE_CURRENT_BINARY_DIR}/embedded_reference_mask.cpp)
add_custom_command(OUTPUT ${MIMIC_EMBEDDED_MASK}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/data/masks/reference.json
          -DOUTPUT=${MIMIC_EMBEDDED_MASK} -DSYMBOL=kEmbeddedReferenceMask
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/data/masks/reference.json ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  COMMENT "Embedding the reference wrinkle mask")
add_library(mimic_core STATIC ${MIMIC_CORE_SOURCES} ${MIMIC_EMBEDDED_MASK})
target_include_directories(mimic_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_compile_definitions(mimic_core PUBLIC _USE_MATH_DEFINES)
target_link_libraries(mimic_core
  PUBLIC glm::glm nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE mimic_warnings Ceres::ceres OpenMeshCore OpenSubdiv::osdCPU TinyGLTF::TinyGLTF)
set_target_properties(mimic_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The spring solver's sweep, once per instruction set, chosen at run time. No FMA contraction in
# any of them: every kernel must round exactly as the portable one does (same bits everywhere).
set_source_files_properties(sim/spring_sweep_portable.cpp sim/spring_solver.cpp sim/spring_hinges.cpp
  PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  set_source_files_properties(sim/spring_sweep_avx2.cpp
    PROPERTIES COMPILE_OPTIONS "-mavx2;-ffp-contract=off")
  set_source_files_properties(sim/spring_sweep_avx512.cpp
    PROPERTIES COMPILE_OPTIONS "-mavx512f;-ffp-contract=off")
endif()

if(MIMIC_BUILD_RENDER)
  file(GLOB MIMIC_RENDER_SOURCES CONFIGURE_DEPENDS render/*.cpp)
  if(MIMIC_RENDER_SOURCES)
    find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
    find_package(OpenEXR CONFIG REQUIRED)
    # Shaders are read at run time (see shader_library.h) and embedded as a fallback: the
    # generated .inc holds every shaders/*.glsl as a raw string literal.
    file(GLOB MIMIC_SHADER_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.glsl)
    set(MIMIC_GENERATED_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
    set(MIMIC_EMBEDDED_SHADERS ${MIMIC_GENERATED_DIR}/mimic/render/embedded_shaders.inc)
    add_custom_command(OUTPUT ${MIMIC_EMBEDDED_SHADERS}
      COMMAND ${CMAKE_COMMAND} -DSHADER_DIR=${PROJECT_SOURCE_DIR}/shaders
              -DOUT=${MIMIC_EMBEDDED_SHADERS} -P ${PROJECT_SOURCE_DIR}/shaders/embed_shaders.cmake
      DEPENDS ${MIMIC_SHADER_FILES} ${PROJECT_SOURCE_DIR}/shaders/embed_shaders.cmake
      COMMENT "Embedding shaders/*.glsl" VERBATIM)
    add_library(mimic_render STATIC ${MIMIC_RENDER_SOURCES} ${MIMIC_EMBEDDED_SHADERS})
    target_include_directories(mimic_render PRIVATE ${MIMIC_GENERATED_DIR})
    target_link_libraries(mimic_render PUBLIC mimic_core
                          PRIVATE mimic_warnings OpenGL::OpenGL OpenGL::EGL PkgConfig::STB
                                  OpenEXR::OpenEXR)
    target_compile_definitions(mimic_render PUBLIC MIMIC_HAVE_RENDER=1)
    # Only the shader library needs the source tree's path; keeping it off every other
    # translation unit keeps their compile commands independent of where the tree lives.
    set_source_files_properties(render/shader_library.cpp PROPERTIES
      COMPILE_DEFINITIONS MIMIC_SHADER_DIR="${PROJECT_SOURCE_DIR}/shaders")
  endif()
endif()

# mimic_viewer: the interactive viewer (GLFW window, Dear ImGui panels) over mimic_render.
if(TARGET mimic_render)
  find_package(glfw3 CONFIG)
  pkg_check_modules(IMGUI IMPORTED_TARGET imgui)
  if(glfw3_FOUND AND IMGUI_FOUND)
    file(GLOB MIMIC_VIEWER_SOURCES CONFIGURE_DEPENDS viewer/*.cpp)
    add_library(mimic_viewer STATIC ${MIMIC_VIEWER_SOURCES})
    target_link_libraries(mimic_viewer PUBLIC mimic_render mimic_core
                          PRIVATE mimic_warnings glfw PkgConfig::IMGUI OpenGL::OpenGL
                                  OpenGL::EGL ${CMAKE_DL_LIBS})
    target_compile_definitions(mimic_viewer PUBLIC MIMIC_HAVE_VIEWER=1)
  endif()
endif()

# mimic_hid: USB HID dial and button boxes (issue 8). The descriptor parser, recordings,
# profiles, mapping and take recording are pure code; only the device transport uses hidapi
# (hidraw backend) and libusb (hotplug), both private.
file(GLOB MIMIC_HID_SOURCES CONFIGURE_DEPENDS hid/*.cpp)
if(MIMIC_HID_SOURCES)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
  pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
  # The keymap and the virtual dial box's profile are compiled in, like the reference mask.
  set(MIMIC_HID_EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/embedded_keymap.cpp
                         ${CMAKE_CURRENT_BINARY_DIR}/embedded_virtual_dial_box.cpp)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_keymap.cpp
    COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/data/keymap.json
            -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/embedded_keymap.cpp -DSYMBOL=kEmbeddedKeymap
            -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
    DEPENDS ${PROJECT_SOURCE_DIR}/data/keymap.json ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
    COMMENT "Embedding the default keymap")
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_virtual_dial_box.cpp
    COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/data/devices/mimic_virtual_dial_box.json
            -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/embedded_virtual_dial_box.cpp
            -DSYMBOL=kEmbeddedVirtualDialBoxProfile -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
    DEPENDS ${PROJECT_SOURCE_DIR}/data/devices/mimic_virtual_dial_box.json
            ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
    COMMENT "Embedding the virtual dial box's profile")
  add_library(mimic_hid STATIC ${MIMIC_HID_SOURCES} ${MIMIC_HID_EMBEDDED})
  target_link_libraries(mimic_hid PUBLIC mimic_core
                        PRIVATE mimic_warnings PkgConfig::HIDAPI PkgConfig::LIBUSB)
  # The viewer drives its document from devices (viewer_devices.h); the shipped profiles are
  # found in the source tree unless --profiles says otherwise.
  if(TARGET mimic_viewer)
    target_link_libraries(mimic_viewer PUBLIC mimic_hid)
    target_compile_definitions(mimic_viewer PUBLIC MIMIC_VIEWER_HAVE_HID=1)
    set_source_files_properties(viewer/viewer_devices.cpp PROPERTIES
      COMPILE_DEFINITIONS MIMIC_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  endif()
endif()

file(GLOB MIMIC_APP_SOURCES CONFIGURE_DEPENDS app/*.cpp)
add_executable(mimic ${MIMIC_APP_SOURCES})
target_link_libraries(mimic PRIVATE mimic_core mimic_warnings CLI11::CLI11)
if(TARGET mimic_render)
  target_link_libraries(mimic PRIVATE mimic_render)
endif()
if(TARGET mimic_viewer)
  target_link_libraries(mimic PRIVATE mimic_viewer)
endif()
if(TARGET mimic_hid)
  target_link_libraries(mimic PRIVATE mimic_hid)
endif()
