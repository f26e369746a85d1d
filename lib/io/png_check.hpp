#pragma once
// Structural check of PNG files before decoding. libpng reports truncation and
// CRC errors by printing "libpng error: ..." to stderr itself, outside our error
// path; walking the chunks first turns those into one clean Error naming the file.
#include <string>

namespace noctua::io {

// No-op for files that do not start with the PNG signature. Otherwise throws a
// runtime Error "<path>: corrupt PNG: ..." when a chunk is cut short, its CRC does
// not match, or the file ends before IEND.
void check_png_structure(const std::string& path);

}  // namespace noctua::io
