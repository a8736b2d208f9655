// libFuzzer target: readMeshFromBytes as STL (see mesh_fuzz_common.h for what it checks).
#include "mesh_fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return mimic::fuzz::readMeshInput(data, size, mimic::MeshFormat::Stl);
}
