// PNG decoding through lib/io/image_io: the header probe, the OpenImageIO read
// every tool uses, and the decoder-grey read (PNG structure check, then OpenCV).
#include "fuzz_input.hpp"
#include "image_warm_up.hpp"
#include "io/image_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace noctua;
  const std::string path = fuzz::write_input(fuzz::as_text(data, size), ".png");
  fuzz::each_may_fail([&] { io::probe_image(path); }, [&] { io::read_image(path); },
                      [&] { io::read_gray_like_decoder(path); });
  return 0;
}
