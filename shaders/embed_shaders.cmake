# Writes every shaders/*.glsl into a C++ initializer list ({"name", R"(...)"},) that
# src/render/shader_library.cpp includes, so an installed binary has its shaders without the
# source tree. Run as: cmake -DSHADER_DIR=<dir> -DOUT=<file> -P embed_shaders.cmake
file(GLOB shaders RELATIVE "${SHADER_DIR}" "${SHADER_DIR}/*.glsl")
list(SORT shaders)
set(delimiter "mimic_glsl")
set(content "// Generated from ${SHADER_DIR} by embed_shaders.cmake: do not edit.\n")
foreach(name ${shaders})
  file(READ "${SHADER_DIR}/${name}" text)
  string(FIND "${text}" ")${delimiter}\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${name} contains the raw-string delimiter )${delimiter}\"")
  endif()
  string(APPEND content "{\"${name}\", R\"${delimiter}(${text})${delimiter}\"},\n")
endforeach()
file(WRITE "${OUT}" "${content}")
