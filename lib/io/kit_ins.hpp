#pragma once
// KITTI / Karlsruhe sequence INS text (insdata.txt) to camera poses.
//
// One line per frame: "timestamp lat lon alt x y z a1 a2 a3": the time stamp
// (`time_unit`), WGS84 latitude / longitude in degrees, altitude in metres, a
// local metric position (verified on kit-2010_03_09_drive_0023: x grows with
// longitude = east, y with latitude = north, z equals alt = up) and three
// angles in radians whose order is `angle_order`. The vehicle frame is x
// forward, y left, z up (OXTS / KITTI); its attitude is
// world_from_vehicle = Rz(yaw) Ry(pitch) Rx(roll): yaw = heading from east,
// counter-clockwise; pitch positive = nose down; roll positive = left side up.
//
// The angle columns cannot be trusted blindly: the converter checks the yaw
// against the direction of travel (from the neighbouring frames' positions) and
// rejects a tilt no road vehicle has. On drive_0023 the third angle is the
// heading (within 3 degrees of the travel direction while it turns by 90
// degrees), the first a plausible roll (-1 to -2.5 degrees), and the second is
// no pitch (about 119 degrees, a few frames near 0); from frame 97 on the third
// jumps by +118 degrees while the car keeps turning smoothly. `attitude`
// "travel" takes heading and pitch from the motion instead (a car does not
// drift sideways at these speeds), keeping the roll column.
#include <string>
#include <vector>

#include "core/option_binding.hpp"
#include "io/tum_poses.hpp"

namespace noctua::io {

struct InsOptions {
  std::string time_unit = "ns";
  std::string angle_order = "rpy";  // which of roll, pitch, yaw columns a1, a2, a3 hold
  std::string attitude = "ins";     // "ins": the angle columns (checked); "travel": heading and pitch from the motion
  double max_heading_error_deg = 10;
  double max_tilt_deg = 30;
  double min_travel_m = 0.2;
  std::string origin = "first";  // "first": positions relative to the first frame's; "input": as in the file
  // The left camera on the vehicle (vehicle_from_camera): position and the
  // rotation of the camera's forward/left/up axes, as noctua-synth's mount_m /
  // mount_rpy_deg (camera x right, y down, z forward at zero angles = vehicle
  // -y, -z, x).
  double mount_x_m = 0, mount_y_m = 0, mount_z_m = 0;
  double mount_roll_deg = 0, mount_pitch_deg = 0, mount_yaw_deg = 0;

  template <class V>
  void visit(V& v) {
    v("time_unit", time_unit, Meta("Unit of the first column").one_of({"ns", "s"}));
    v("angle_order", angle_order,
      Meta("Order of the three angle columns (r roll, p pitch, y yaw)").one_of({"rpy", "ryp", "pry", "pyr", "yrp", "ypr"}));
    v("attitude", attitude,
      Meta("ins: roll, pitch, yaw from the angle columns (yaw checked against the travel direction); "
           "travel: yaw and pitch from the direction of travel, roll from its column")
          .one_of({"ins", "travel"}));
    v("max_heading_error_deg", max_heading_error_deg,
      Meta("attitude ins: largest allowed angle between yaw and the direction of travel").in("deg").range(0, 180));
    v("max_tilt_deg", max_tilt_deg, Meta("Largest allowed |roll| and |pitch|").in("deg").range(0, 90));
    v("min_travel_m", min_travel_m,
      Meta("Travel between a frame's neighbours below which it has no direction of travel (standing)").in("m").range(0, 100));
    v("origin", origin, Meta("first: positions relative to the first frame; input: as in the file").one_of({"first", "input"}));
    v("mount_x_m", mount_x_m, Meta("Left camera position on the vehicle, forward").in("m"));
    v("mount_y_m", mount_y_m, Meta("Left camera position on the vehicle, left").in("m"));
    v("mount_z_m", mount_z_m, Meta("Left camera position on the vehicle, up").in("m"));
    v("mount_roll_deg", mount_roll_deg, Meta("Left camera roll on the vehicle (about forward)").in("deg").range(-180, 180));
    v("mount_pitch_deg", mount_pitch_deg, Meta("Left camera pitch on the vehicle (positive = looking down)").in("deg").range(-90, 90));
    v("mount_yaw_deg", mount_yaw_deg, Meta("Left camera yaw on the vehicle (positive = to the left)").in("deg").range(-180, 180));
  }
};

struct InsRecord {
  double t = 0;                     // seconds
  double lat = 0, lon = 0, alt = 0;  // degrees, metres
  cv::Vec3d position;               // x east, y north, z up, metres
  double angle[3] = {0, 0, 0};      // a1, a2, a3, radians
  int line = 0;                     // 1-based
};

// Throws a usage Error naming the file and line on a line that is not at least
// 10 finite numbers; '#' lines and blank lines are skipped.
std::vector<InsRecord> read_kit_ins(const std::string& path, const std::string& time_unit);

struct InsConversion {
  std::vector<StampedPose> poses;  // world_from_left_camera; world = x east, y north, z up
  int moving_frames = 0;           // frames with a direction of travel
  // The yaw column against the direction of travel over the moving frames
  // (reported in both attitude modes): largest and median absolute angle, how
  // many frames exceed max_heading_error_deg, and the first such line (0: none).
  double yaw_error_max_deg = 0, yaw_error_median_deg = 0;
  int yaw_disagreeing = 0, first_disagreeing_line = 0;
};

// Throws a usage Error "<source>: line <n> = <value>: <why>" when attitude is
// "ins" and a yaw disagrees with the travel direction, when a tilt exceeds
// max_tilt_deg, or (attitude "travel") when no frame moves.
InsConversion ins_to_camera_poses(const std::vector<InsRecord>& records, const InsOptions& o, const std::string& source);

}  // namespace noctua::io
