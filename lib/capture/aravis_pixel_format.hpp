#pragma once
// The GenICam (PFNC) pixel formats the Aravis backend stores as the camera sends
// them: one sample per 8- or 16-bit word, LSB-aligned, little-endian. Packed
// formats (Mono12Packed, Mono12p, BayerRG12p, ...) would need unpacking first
// and are refused when configuring, as are colour formats other than RGB8.
#include <cstdint>
#include <string>
#include <vector>

namespace noctua::capture {

struct AravisPixelFormat {
  const char* name;  // GenICam name: "Mono14", "BayerRG8"
  uint32_t value;    // PFNC code (ArvPixelFormat)
  int cv_type;       // CV_8UC1, CV_16UC1 (10..16 significant bits) or CV_8UC3 (RGB)
  int bits;          // significant bits per sample
};

// The format of that name or PFNC code, or nullptr when it is not stored as delivered.
const AravisPixelFormat* pixel_format_by_name(const std::string& name);
const AravisPixelFormat* pixel_format_by_value(uint32_t value);

}  // namespace noctua::capture
