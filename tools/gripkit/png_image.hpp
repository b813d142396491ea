#pragma once
// Writes an OpenCV image to a PNG file for the figures of gripkit's commands. Throws std::runtime_error
// "cannot write 'PATH'" when OpenCV cannot encode or write it. Not real-time code.

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>

namespace gk::tools {

inline void write_png_image(const std::string& path, const cv::Mat& img) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw std::runtime_error("cannot write '" + path + "'");
}

}  // namespace gk::tools
