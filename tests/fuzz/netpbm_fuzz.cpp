// Netpbm reader (lib/io/netpbm): P5/P6 8/16-bit and Pf/PF float, through
// read_image's dispatch on the extension, as every tool reads them.
#include "fuzz_input.hpp"
#include "io/image_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace noctua;
  // The reader goes by the magic, not the extension: one name serves PGM, PPM and PFM.
  const std::string path = fuzz::write_input(fuzz::as_text(data, size), ".pfm");
  fuzz::each_may_fail([&] { io::read_image(path); });
  return 0;
}
