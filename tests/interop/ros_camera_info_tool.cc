// The ROS parser itself (camera_calibration_parsers, Debian libcamera-calibration-parsers-dev):
// reads a camera_info YAML and writes it back with ROS's own writer, printing what it read.
//   ros_camera_info_tool IN OUT  ->  "name width height K[9] D[n]" on stdout; exit 1 if ROS fails.
#include <camera_calibration_parsers/parse.h>
#include <sensor_msgs/CameraInfo.h>

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: ros_camera_info_tool IN OUT\n");
    return 2;
  }
  sensor_msgs::CameraInfo info;
  std::string name;
  if (!camera_calibration_parsers::readCalibration(argv[1], name, info)) return 1;
  std::printf("%s %u %u", name.c_str(), info.width, info.height);
  for (double k : info.K) std::printf(" %.17g", k);
  for (double d : info.D) std::printf(" %.17g", d);
  std::printf("\n");
  return camera_calibration_parsers::writeCalibration(argv[2], name, info) ? 0 : 1;
}
