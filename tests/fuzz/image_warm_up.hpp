#pragma once
// OpenImageIO loads its format plugins on the first open: a quarter of a second of
// CPU that would otherwise be charged to the first input of every run (and, on a
// loaded machine, pass the 1 s limit). The image targets pay it in
// LLVMFuzzerInitialize instead, by writing and reading a tiny PNG and EXR.
#include <opencv2/core.hpp>

#include "fuzz_input.hpp"
#include "io/image_io.hpp"

namespace noctua::fuzz {

inline void warm_up_image_io() {
  for (const char* ext : {".png", ".exr"}) {
    const std::string path = write_input("", ext, 9);
    io::write_image(path, cv::Mat(4, 4, std::string(ext) == ".png" ? CV_8U : CV_32F, cv::Scalar(1)));
    io::read_image(path);
  }
}

}  // namespace noctua::fuzz

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  noctua::fuzz::warm_up_image_io();
  return 0;
}
