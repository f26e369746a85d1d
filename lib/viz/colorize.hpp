#pragma once
// Preview images for people: a disparity (or any scalar field) mapped through the
// perceptually ordered Turbo colour map, invalid pixels black, with a colour bar
// and labelled ticks in the field's unit underneath.
#include <opencv2/core.hpp>
#include <string>

namespace noctua::viz {

// `field`: CV_32FC1, NaN invalid. Values are clipped to [vmin, vmax] (vmax > vmin).
// Returns CV_8UC3 in RGB order, height = field.rows + legend strip.
cv::Mat colorize_with_legend(const cv::Mat& field, double vmin, double vmax, const std::string& unit);

// Height in pixels of the legend strip added below the image for a given width.
int legend_height(int width);

}  // namespace noctua::viz
