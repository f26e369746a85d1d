// Sequence manifests (lib/io/manifest): read_manifest, then the camera poses the
// filter, detect and grid tools derive from it.
#include "core/error.hpp"
#include "fuzz_input.hpp"
#include "io/manifest.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace noctua;
  const std::string path = fuzz::write_input(fuzz::as_text(data, size), ".json");
  try {
    const io::Sequence seq = io::read_manifest(path);
    io::camera_poses(seq);
  } catch (const Error&) {
  }
  return 0;
}
