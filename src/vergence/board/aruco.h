// The dictionaries as their libraries' objects, for the drawing and the detectors (OpenCV's
// aruco module, libapriltag). Names as in dictionary.h; throws InputError for others.
#pragma once

#include <memory>
#include <opencv2/aruco.hpp>
#include <string>

struct apriltag_family;

namespace vergence::board {

cv::Ptr<cv::aruco::Dictionary> ArucoDictionary(const std::string& name);
std::shared_ptr<apriltag_family> TagFamily(const std::string& name);

}  // namespace vergence::board
