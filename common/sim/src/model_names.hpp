// Names shared by the MJCF generator and the simulator (private header).
#pragma once

#include <string>

namespace roachlab::sim::detail {

inline constexpr const char* kTorso = "torso";
// Left front, middle, rear; right front, middle, rear. The front joints carry the motors.
inline constexpr const char* kLegs[6] = {"leg_lf", "leg_lm", "leg_lr",
                                         "leg_rf", "leg_rm", "leg_rr"};

inline std::string cell_geom_name(int i) {
  return "cell" + std::to_string(i);
}
inline std::string hfield_name(int i) {
  return "hf" + std::to_string(i);
}

}  // namespace roachlab::sim::detail
