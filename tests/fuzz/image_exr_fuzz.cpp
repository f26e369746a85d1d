// OpenEXR decoding through lib/io/image_io (OpenImageIO): header probe and read.
#include "fuzz_input.hpp"
#include "image_warm_up.hpp"
#include "io/image_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace noctua;
  const std::string path = fuzz::write_input(fuzz::as_text(data, size), ".exr");
  fuzz::each_may_fail([&] { io::probe_image(path); }, [&] { io::read_image(path); });
  return 0;
}
