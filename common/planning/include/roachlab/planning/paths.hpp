// Paths the controllers follow: polylines of waypoints in the world frame [m].
//
// The paper's four paths (method.md "Paths", from its code) are defined in the frame of a start
// pose (x, y, yaw): +x forward, +y to the left of the robot at the start. make_path() places
// them in the world with that pose and an optional scale factor (1 = the paper's metres; the lab
// arena may be smaller than the paper's, e.g. scale 0.5 halves every coordinate, see
// docs/planner.md "Paths"). Arbitrary waypoint lists and a tiny text format are accepted too.
//
// Text format (read_waypoints / parse_waypoints): one waypoint per line, "x y" (two numbers,
// whitespace separated, metres); blank lines and lines starting with '#' are ignored, a '#'
// after the numbers starts a comment. Anything else is an error naming the line.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace roachlab::planning {

struct Point2 {
  double x = 0.0;
  double y = 0.0;
};

// A planar pose: position [m] and heading [rad] (yaw about +z, 0 = world +x, CCW positive).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

// Weights of the paper's cost c = fp * p + ff * f + fh * h (Eqn. 1).
struct CostWeights {
  double fp = 50.0;  // perpendicular distance to the current segment
  double ff = 10.0;  // forward progress (negative when moving forward)
  double fh = 5.0;   // heading error
  bool operator==(const CostWeights& o) const { return fp == o.fp && ff == o.ff && fh == o.fh; }
};

// The paper's weights (50, 10, 5): the generic default for any path.
inline constexpr CostWeights kPaperWeights{50.0, 10.0, 5.0};

enum class PathKind { kStraight, kLeft, kRight, kZigzag, kCustom };

// "straight", "left", "right", "zigzag", "custom".
const char* path_kind_name(PathKind kind);
// Inverse of path_kind_name (not "custom"); nothing for an unknown name.
std::optional<PathKind> path_kind_from_name(const std::string& name);

// Per-path weights of the paper's code: straight and left (30, 10, 5), zigzag (60, 10, 5),
// right (75, 5, 5); custom paths get the paper's (50, 10, 5).
CostWeights default_weights(PathKind kind);

class Path {
 public:
  Path() = default;
  // World-frame waypoints. Throws std::invalid_argument for fewer than 2 waypoints, a
  // non-finite coordinate or two consecutive equal waypoints (a zero-length segment has no
  // direction and no projection parameter).
  explicit Path(std::vector<Point2> waypoints, PathKind kind = PathKind::kCustom);

  PathKind kind() const { return kind_; }
  const std::vector<Point2>& waypoints() const { return waypoints_; }
  bool empty() const { return waypoints_.empty(); }
  int segment_count() const { return static_cast<int>(waypoints_.size()) - 1; }
  // Segment i runs from waypoint i to waypoint i + 1 (0 <= i < segment_count()).
  const Point2& segment_start(int i) const { return waypoints_[static_cast<std::size_t>(i)]; }
  const Point2& segment_end(int i) const { return waypoints_[static_cast<std::size_t>(i) + 1]; }
  // Direction of segment i [rad], atan2(dy, dx).
  double segment_heading(int i) const { return headings_[static_cast<std::size_t>(i)]; }
  double segment_length(int i) const { return lengths_[static_cast<std::size_t>(i)]; }
  const Point2& goal() const { return waypoints_.back(); }
  double length() const;

 private:
  std::vector<Point2> waypoints_;
  std::vector<double> headings_;
  std::vector<double> lengths_;
  PathKind kind_ = PathKind::kCustom;
};

// Waypoints given in the frame of `start` (+x forward, +y left), multiplied by `scale`, placed
// in the world: p_world = start.xy + R(start.yaw) * scale * p_local. Throws std::invalid_argument
// for a scale that is not finite and > 0 (and as Path() does).
Path path_relative_to(const std::vector<Point2>& local, const Pose2& start, double scale = 1.0,
                      PathKind kind = PathKind::kCustom);

// The paper's waypoints of a path in the start frame, unscaled (not for kCustom: throws
// std::invalid_argument).
std::vector<Point2> paper_waypoints(PathKind kind);

// The paper's path `kind` from `start`, scaled.
Path make_path(PathKind kind, const Pose2& start = {}, double scale = 1.0);

class PathFormatError : public std::runtime_error {
 public:
  PathFormatError(const std::string& source, int line, const std::string& message);
  const std::string& source() const { return source_; }
  int line() const { return line_; }  // 1-based; 0 for a file-level problem

 private:
  std::string source_;
  int line_;
};

// Parses the text format above. `source` names the text in error messages ("<text>" by
// default, the path for files). Throws PathFormatError for a bad line, fewer than 2 points or
// more than kMaxWaypoints.
std::vector<Point2> parse_waypoints(const std::string& text, const std::string& source = "<text>");
// Path length left after a point on `segment` with projection parameter t (clamped to [0, 1]):
// (1 - t) * length(segment) + the lengths of the segments after it [m]. Throws std::out_of_range
// for a segment outside the path.
double remaining_length(const Path& path, int segment, double t);

// Limits of a waypoint file / text: beyond them it is refused, not read on (a path given by
// mistake as /dev/zero or a log file must not grow the planner's memory).
inline constexpr std::size_t kMaxWaypointFileBytes = 1 << 20;  // 1 MiB
inline constexpr std::size_t kMaxWaypoints = 10000;
// Reads a waypoint file at a path the caller gives, at most kMaxWaypointFileBytes. Throws
// PathFormatError (line 0) when the file cannot be read or is larger than that.
std::vector<Point2> read_waypoints(const std::filesystem::path& file);

}  // namespace roachlab::planning
