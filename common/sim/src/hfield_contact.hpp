// Analytic sphere- and box-height-field contacts for MuJoCo 2.2 (replace the prism/MPR path).
//
// MuJoCo's own height-field collider treats every grid triangle as a prism and runs MPR on each
// prism the geom's bounding box overlaps; on the gravel arena that is most of the simulator's
// time, and it reports one contact per touched prism (often two or three for one small foot).
// This collider computes the exact distance from the sphere centre to the triangulated surface
// (MuJoCo's triangulation: cell (c, r) split along the diagonal (c, r)-(c+1, r+1)) and reports the
// true local minima: the closest point, plus further face contacts only where the sphere touches
// another face away from that point (a crease between stones).
#pragma once

#include <mujoco/mujoco.h>

namespace roachlab::sim::detail {

// The mjfCollision for (hfield g1, sphere g2). Contacts in MuJoCo's convention: normal
// (frame[0..2]) from g1 to g2, dist < 0 when penetrating, pos midway between the surfaces, tangents
// left to MuJoCo (frame[3..5] zero). Returns the number of contacts (at most
// kMaxSphereHFieldContacts).
int sphere_hfield_collide(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2,
                          mjtNum margin);

inline constexpr int kMaxSphereHFieldContacts = 4;

// The mjfCollision for (hfield g1, box g2): vertex-face contacts. Height-field vertices inside the
// box (a piecewise-linear surface has its peaks at vertices: the stones under the belly) push out
// through the nearest box face; box corners below the surface push out along that triangle's
// normal. Edge-edge crossings are not reported. At most kMaxBoxHFieldContacts, the deepest.
int box_hfield_collide(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2,
                       mjtNum margin);

inline constexpr int kMaxBoxHFieldContacts = 8;

// Installs sphere_hfield_collide and box_hfield_collide in MuJoCo's (process-wide) collision
// table; idempotent and thread-safe. MuJoCo's original functions stay available for tests.
void install_hfield_collision();
mjfCollision original_hfield_collision(mjtGeom other);

}  // namespace roachlab::sim::detail
