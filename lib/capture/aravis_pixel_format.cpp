#include "capture/aravis_pixel_format.hpp"

#include <arv.h>

#include <opencv2/core.hpp>

namespace noctua::capture {

namespace {

// Bayer mosaics stay raw (one sample per pixel): demosaicing is a processing
// step, not capture. Mono10/12/14 keep their values (not shifted to 16 bits).
const AravisPixelFormat kFormats[] = {
    {"Mono8", ARV_PIXEL_FORMAT_MONO_8, CV_8UC1, 8},
    {"Mono10", ARV_PIXEL_FORMAT_MONO_10, CV_16UC1, 10},
    {"Mono12", ARV_PIXEL_FORMAT_MONO_12, CV_16UC1, 12},
    {"Mono14", ARV_PIXEL_FORMAT_MONO_14, CV_16UC1, 14},
    {"Mono16", ARV_PIXEL_FORMAT_MONO_16, CV_16UC1, 16},
    {"BayerRG8", ARV_PIXEL_FORMAT_BAYER_RG_8, CV_8UC1, 8},
    {"BayerGR8", ARV_PIXEL_FORMAT_BAYER_GR_8, CV_8UC1, 8},
    {"BayerGB8", ARV_PIXEL_FORMAT_BAYER_GB_8, CV_8UC1, 8},
    {"BayerBG8", ARV_PIXEL_FORMAT_BAYER_BG_8, CV_8UC1, 8},
    {"BayerRG10", ARV_PIXEL_FORMAT_BAYER_RG_10, CV_16UC1, 10},
    {"BayerGR10", ARV_PIXEL_FORMAT_BAYER_GR_10, CV_16UC1, 10},
    {"BayerGB10", ARV_PIXEL_FORMAT_BAYER_GB_10, CV_16UC1, 10},
    {"BayerBG10", ARV_PIXEL_FORMAT_BAYER_BG_10, CV_16UC1, 10},
    {"BayerRG12", ARV_PIXEL_FORMAT_BAYER_RG_12, CV_16UC1, 12},
    {"BayerGR12", ARV_PIXEL_FORMAT_BAYER_GR_12, CV_16UC1, 12},
    {"BayerGB12", ARV_PIXEL_FORMAT_BAYER_GB_12, CV_16UC1, 12},
    {"BayerBG12", ARV_PIXEL_FORMAT_BAYER_BG_12, CV_16UC1, 12},
    {"BayerRG16", ARV_PIXEL_FORMAT_BAYER_RG_16, CV_16UC1, 16},
    {"BayerGR16", ARV_PIXEL_FORMAT_BAYER_GR_16, CV_16UC1, 16},
    {"BayerGB16", ARV_PIXEL_FORMAT_BAYER_GB_16, CV_16UC1, 16},
    {"BayerBG16", ARV_PIXEL_FORMAT_BAYER_BG_16, CV_16UC1, 16},
    {"RGB8", ARV_PIXEL_FORMAT_RGB_8_PACKED, CV_8UC3, 8},
};

}  // namespace

const AravisPixelFormat* pixel_format_by_name(const std::string& name) {
  for (const auto& f : kFormats)
    if (name == f.name) return &f;
  return nullptr;
}

const AravisPixelFormat* pixel_format_by_value(uint32_t value) {
  for (const auto& f : kFormats)
    if (value == f.value) return &f;
  return nullptr;
}

}  // namespace noctua::capture
