# mimic_core: geometry, spline mask, solvers, IO. Never GL, windows or HID.
file(GLOB_RECURSE MIMIC_CORE_SOURCES CONFIGURE_DEPENDS
  geometry/*.cpp mask/*.cpp io/*.cpp util/*.cpp bulge/*.cpp sim/*.cpp anim/*.cpp transfer/*.cpp)
add_library(mimic_core STATIC ${MIMIC_CORE_SOURCES})
target_include_directories(mimic_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_compile_definitions(mimic_core PUBLIC MIMIC_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                                              _USE_MATH_DEFINES)
target_link_libraries(mimic_core
  PUBLIC glm::glm nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE mimic_warnings Ceres::ceres OpenMeshCore OpenSubdiv::osdCPU TinyGLTF::TinyGLTF)
set_target_properties(mimic_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(MIMIC_BUILD_RENDER)
  file(GLOB MIMIC_RENDER_SOURCES CONFIGURE_DEPENDS render/*.cpp)
  if(MIMIC_RENDER_SOURCES)
    find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
    add_library(mimic_render STATIC ${MIMIC_RENDER_SOURCES})
    target_link_libraries(mimic_render PUBLIC mimic_core PRIVATE mimic_warnings OpenGL::OpenGL OpenGL::EGL)
    target_compile_definitions(mimic_render PUBLIC MIMIC_SHADER_DIR="${PROJECT_SOURCE_DIR}/shaders"
                                                   MIMIC_HAVE_RENDER=1)
  endif()
endif()

file(GLOB MIMIC_APP_SOURCES CONFIGURE_DEPENDS app/*.cpp)
add_executable(mimic ${MIMIC_APP_SOURCES})
target_link_libraries(mimic PRIVATE mimic_core mimic_warnings CLI11::CLI11)
if(TARGET mimic_render)
  target_link_libraries(mimic PRIVATE mimic_render)
endif()
