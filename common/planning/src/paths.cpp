#include "roachlab/planning/paths.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace roachlab::planning {

const char* path_kind_name(PathKind kind) {
  switch (kind) {
    case PathKind::kStraight:
      return "straight";
    case PathKind::kLeft:
      return "left";
    case PathKind::kRight:
      return "right";
    case PathKind::kZigzag:
      return "zigzag";
    case PathKind::kCustom:
      return "custom";
  }
  return "custom";
}

std::optional<PathKind> path_kind_from_name(const std::string& name) {
  for (PathKind k : {PathKind::kStraight, PathKind::kLeft, PathKind::kRight, PathKind::kZigzag}) {
    if (name == path_kind_name(k))
      return k;
  }
  return std::nullopt;
}

CostWeights default_weights(PathKind kind) {
  switch (kind) {
    case PathKind::kStraight:
    case PathKind::kLeft:
      return {30.0, 10.0, 5.0};
    case PathKind::kZigzag:
      return {60.0, 10.0, 5.0};
    case PathKind::kRight:
      return {75.0, 5.0, 5.0};
    case PathKind::kCustom:
      break;
  }
  return kPaperWeights;
}

Path::Path(std::vector<Point2> waypoints, PathKind kind)
    : waypoints_(std::move(waypoints)), kind_(kind) {
  if (waypoints_.size() < 2)
    throw std::invalid_argument("path: needs at least 2 waypoints, got " +
                                std::to_string(waypoints_.size()));
  for (std::size_t i = 0; i < waypoints_.size(); ++i) {
    if (!std::isfinite(waypoints_[i].x) || !std::isfinite(waypoints_[i].y))
      throw std::invalid_argument("path: waypoint " + std::to_string(i) + " is not finite");
  }
  headings_.reserve(waypoints_.size() - 1);
  lengths_.reserve(waypoints_.size() - 1);
  for (std::size_t i = 0; i + 1 < waypoints_.size(); ++i) {
    const double dx = waypoints_[i + 1].x - waypoints_[i].x;
    const double dy = waypoints_[i + 1].y - waypoints_[i].y;
    const double len = std::hypot(dx, dy);
    if (!(len > 0.0))
      throw std::invalid_argument("path: waypoints " + std::to_string(i) + " and " +
                                  std::to_string(i + 1) + " are equal (zero-length segment)");
    headings_.push_back(std::atan2(dy, dx));
    lengths_.push_back(len);
  }
}

double Path::length() const {
  double sum = 0.0;
  for (double l : lengths_)
    sum += l;
  return sum;
}

Path path_relative_to(const std::vector<Point2>& local, const Pose2& start, double scale,
                      PathKind kind) {
  if (!std::isfinite(scale) || !(scale > 0.0))
    throw std::invalid_argument("path: scale must be finite and > 0");
  const double c = std::cos(start.yaw);
  const double s = std::sin(start.yaw);
  std::vector<Point2> world;
  world.reserve(local.size());
  for (const Point2& p : local) {
    const double lx = scale * p.x;
    const double ly = scale * p.y;
    world.push_back({start.x + c * lx - s * ly, start.y + s * lx + c * ly});
  }
  return Path(std::move(world), kind);
}

std::vector<Point2> paper_waypoints(PathKind kind) {
  std::vector<Point2> p;
  switch (kind) {
    case PathKind::kStraight:
      for (int i = 0; i <= 39; ++i)
        p.push_back({static_cast<double>(i), 0.0});
      break;
    case PathKind::kLeft:
      p = {{0, 0}, {1, 0}, {1.8, 0.2}};
      for (int i = 1; i <= 7; ++i)
        p.push_back({2.0, static_cast<double>(i)});
      break;
    case PathKind::kRight:
      p = {{0, 0}, {1, 0}, {1.8, -0.2}, {2, -1}, {2, -2}};
      break;
    case PathKind::kZigzag:
      p = {{0, 0}, {1, 1}, {2, 0}, {3, 1}, {4, 0}};
      break;
    case PathKind::kCustom:
      throw std::invalid_argument("path: a custom path has no paper waypoints");
  }
  return p;
}

Path make_path(PathKind kind, const Pose2& start, double scale) {
  return path_relative_to(paper_waypoints(kind), start, scale, kind);
}

PathFormatError::PathFormatError(const std::string& source, int line, const std::string& message)
    : std::runtime_error(line > 0 ? source + ":" + std::to_string(line) + ": " + message
                                  : source + ": " + message),
      source_(source),
      line_(line) {}

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos)
    return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

}  // namespace

std::vector<Point2> parse_waypoints(const std::string& text, const std::string& source) {
  std::vector<Point2> points;
  std::istringstream in(text);
  std::string raw;
  int line_no = 0;
  while (std::getline(in, raw)) {
    ++line_no;
    std::string line = raw;
    const auto hash = line.find('#');
    if (hash != std::string::npos)
      line.erase(hash);
    line = trim(line);
    if (line.empty())
      continue;
    std::istringstream fields(line);
    double x = 0.0, y = 0.0;
    std::string extra;
    if (!(fields >> x >> y) || (fields >> extra))
      throw PathFormatError(source, line_no,
                            "expected two numbers \"x y\" (metres), got \"" + trim(raw) + "\"");
    if (!std::isfinite(x) || !std::isfinite(y))
      throw PathFormatError(source, line_no,
                            "coordinates must be finite, got \"" + trim(raw) + "\"");
    if (!points.empty() && points.back().x == x && points.back().y == y)
      throw PathFormatError(source, line_no, "waypoint repeats the previous one");
    if (points.size() >= kMaxWaypoints)
      throw PathFormatError(source, line_no,
                            "more than " + std::to_string(kMaxWaypoints) + " waypoints");
    points.push_back({x, y});
  }
  if (points.size() < 2)
    throw PathFormatError(source, 0,
                          "needs at least 2 waypoints, got " + std::to_string(points.size()));
  return points;
}

double remaining_length(const Path& path, int segment, double t) {
  if (segment < 0 || segment >= path.segment_count())
    throw std::out_of_range("path: segment outside the path");
  double rest = (1.0 - std::clamp(t, 0.0, 1.0)) * path.segment_length(segment);
  for (int j = segment + 1; j < path.segment_count(); ++j)
    rest += path.segment_length(j);
  return rest;
}

std::vector<Point2> read_waypoints(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw PathFormatError(file.string(), 0, "is a directory, not a waypoint file");
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw PathFormatError(file.string(), 0, "cannot open the file");
  // Read at most one byte more than the limit (a device such as /dev/zero never ends).
  std::string text(kMaxWaypointFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad())
    throw PathFormatError(file.string(), 0, "read error");
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxWaypointFileBytes)
    throw PathFormatError(
        file.string(), 0,
        "larger than " + std::to_string(kMaxWaypointFileBytes) + " bytes: not a waypoint file");
  return parse_waypoints(text, file.string());
}

}  // namespace roachlab::planning
