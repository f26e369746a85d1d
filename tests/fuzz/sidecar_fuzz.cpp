// Sidecars (lib/io/sidecar): read_sidecar, then the blocks downstream tools take
// from it: the camera model (noctua-disparity, -filter, -detect, -grid) and the
// disparity encoding (read_disparity).
#include "core/error.hpp"
#include "fuzz_input.hpp"
#include "io/disparity_codec.hpp"
#include "io/sidecar.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace noctua;
  // read_sidecar(F) reads F.json; F itself need not exist.
  const std::string side = fuzz::write_input(fuzz::as_text(data, size), ".exr.json");
  const std::string file = side.substr(0, side.size() - 5);
  try {
    const auto j = io::read_sidecar(file);
    if (!j) return 0;
    try {
      if (j->contains("camera")) io::CameraModel::from_json((*j)["camera"], side);
    } catch (const Error&) {
    }
    if (j->contains("encoding")) io::DisparityEncoding::from_json((*j)["encoding"], side);
  } catch (const Error&) {
  }
  return 0;
}
