#pragma once
// Structural check of OpenEXR headers before OpenImageIO opens them. OpenEXR
// allocates an attribute's declared size, and a line-offset table sized by the
// data window, while it opens a file: a 63-byte file declaring a 1.8 GB
// attribute or a 2^31-line image exhausts memory before any of our checks runs.
// Walking the header first bounds both by the file's size and the pixel budget.
#include <string>

namespace noctua::io {

// No-op for files that do not start with the EXR magic number. Otherwise throws a
// runtime Error "<path>: corrupt EXR: ..." when an attribute's size runs past the
// end of the file, a name is unterminated, or the header never ends; and
// check_pixel_budget's error when a part's data window times its channels (at 4
// bytes a sample, what Noctua decodes to) is over the image limit.
void check_exr_header(const std::string& path);

}  // namespace noctua::io
