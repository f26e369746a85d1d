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

// Cheap truncation test that reads only the last 12 bytes: true when the file
// ends with the IEND chunk every whole PNG ends with. For checking many files
// (a sequence being resumed) where check_png_structure would read them all.
bool png_ends_with_iend(const std::string& path);

}  // namespace noctua::io
