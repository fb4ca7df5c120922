// The analytic sphere/box - height-field contacts of roachlab_sim against geometry with known
// answers and against MuJoCo's own prism/MPR collider.
#include "hfield_contact.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace rd = roachlab::sim::detail;

namespace {

// A 0.4 m square height field (21 x 21 vertices, 2 cm grid, top 10 mm), rotated 0.3 rad about z
// and shifted, a free sphere (r = 3 mm) and a free box (5 x 2 x 0.5 cm half sizes 2.5/1/0.25).
constexpr const char* kXml = R"(<mujoco>
  <asset><hfield name="hf" nrow="21" ncol="21" size="0.2 0.2 0.01 0.01"/></asset>
  <worldbody>
    <geom name="field" type="hfield" hfield="hf" pos="0.03 -0.02 0.001" euler="0 0 0.3"/>
    <body name="ball" pos="0 0 0.05"><freejoint/><geom name="ball" type="sphere" size="0.003"/></body>
    <body name="brick" pos="0.5 0.5 0.05"><freejoint/>
      <geom name="brick" type="box" size="0.025 0.01 0.0025"/></body>
  </worldbody>
</mujoco>)";

struct Scene {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int field = -1, ball = -1, brick = -1;
  Scene() {
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    const std::string xml = kXml;
    mj_makeEmptyFileVFS(vfs.get(), "t.xml", static_cast<int>(xml.size()));
    std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), "t.xml")], xml.data(), xml.size());
    char err[512] = {0};
    m = mj_loadXML("t.xml", vfs.get(), err, sizeof(err));
    mj_deleteVFS(vfs.get());
    if (m == nullptr) {
      throw std::runtime_error(err);
    }
    d = mj_makeData(m);
    field = mj_name2id(m, mjOBJ_GEOM, "field");
    ball = mj_name2id(m, mjOBJ_GEOM, "ball");
    brick = mj_name2id(m, mjOBJ_GEOM, "brick");
  }
  ~Scene() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  float* heights() { return m->hfield_data + m->hfield_adr[0]; }
  int n() const { return m->hfield_nrow[0] * m->hfield_ncol[0]; }
  // Places a body (0 ball, 1 brick) at a point given in the field's frame; quaternion in world.
  void place(int body, const double local[3], const double quat[4] = nullptr) {
    const mjtNum* fp = d->geom_xpos + 3 * field;
    const mjtNum* fm = d->geom_xmat + 9 * field;
    double* q = d->qpos + 7 * body;
    for (int i = 0; i < 3; ++i) {
      q[i] = fp[i] + fm[3 * i] * local[0] + fm[3 * i + 1] * local[1] + fm[3 * i + 2] * local[2];
    }
    const double unit[4] = {1, 0, 0, 0};
    std::copy(quat ? quat : unit, (quat ? quat : unit) + 4, q + 3);
    mj_kinematics(m, d);
  }
  // World vector -> field frame.
  void to_local(const mjtNum* w, double* l) const {
    const mjtNum* fm = d->geom_xmat + 9 * field;
    for (int i = 0; i < 3; ++i) {
      l[i] = fm[i] * w[0] + fm[3 + i] * w[1] + fm[6 + i] * w[2];
    }
  }
};

double deepest(const mjContact* c, int n) {
  double best = 1.0;
  for (int i = 0; i < n; ++i) {
    best = std::min(best, c[i].dist);
  }
  return best;
}

TEST(HFieldContact, SphereOnAFlatFieldHasOneContactLikeAPlane) {
  Scene s;
  mj_kinematics(s.m, s.d);
  std::fill(s.heights(), s.heights() + s.n(), 0.5F);  // surface 5 mm above the field origin
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> xy(-0.19, 0.19);
  std::uniform_real_distribution<double> gap(-0.002, 0.0029);
  mjContact con[mjMAXCONPAIR];
  int touching = 0;
  for (int k = 0; k < 400; ++k) {
    // Every 4th point on a grid vertex or a cell diagonal, where triangles meet.
    double x = xy(rng);
    double y = xy(rng);
    if (k % 4 == 1) {
      x = std::round(x / 0.02) * 0.02;
      y = std::round(y / 0.02) * 0.02;
    } else if (k % 4 == 2) {
      y = x;
    }
    const double g = gap(rng);
    const double p[3] = {x, y, 0.005 + 0.003 + g};
    s.place(0, p);
    const int n = rd::sphere_hfield_collide(s.m, s.d, con, s.field, s.ball, 0.0);
    ASSERT_EQ(n, g < 0.0 ? 1 : 0) << "x " << x << " y " << y << " gap " << g;
    if (n == 1) {
      ++touching;
      EXPECT_NEAR(con[0].dist, g, 1e-9);
      double nl[3];
      s.to_local(con[0].frame, nl);
      EXPECT_NEAR(nl[2], 1.0, 1e-9);
      double pl[3];
      const mjtNum rel[3] = {con[0].pos[0] - s.d->geom_xpos[3 * s.field],
                             con[0].pos[1] - s.d->geom_xpos[3 * s.field + 1],
                             con[0].pos[2] - s.d->geom_xpos[3 * s.field + 2]};
      s.to_local(rel, pl);
      EXPECT_NEAR(pl[0], x, 1e-9);
      EXPECT_NEAR(pl[1], y, 1e-9);
      EXPECT_NEAR(pl[2], 0.005 + 0.5 * g, 1e-9);  // midway between the surfaces
    }
  }
  EXPECT_GT(touching, 100);
}

TEST(HFieldContact, SphereOnRandomStonesAgreesWithMujocoPrisms) {
  Scene s;
  mj_kinematics(s.m, s.d);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> h(0.0F, 1.0F);
  for (int i = 0; i < s.n(); ++i) {
    s.heights()[i] = h(rng);
  }
  const mjfCollision mujoco = rd::original_hfield_collision(mjGEOM_SPHERE);
  ASSERT_NE(mujoco, nullptr);
  ASSERT_NE(mujoco, &rd::sphere_hfield_collide);
  std::uniform_real_distribution<double> xy(-0.18, 0.18);
  std::uniform_real_distribution<double> sink(0.0, 0.0005);
  mjContact ours[mjMAXCONPAIR];
  mjContact theirs[mjMAXCONPAIR];
  int compared = 0;
  int close = 0;
  for (int k = 0; k < 500; ++k) {
    const double x = xy(rng);
    const double y = xy(rng);
    // Drop the sphere onto the surface: bisect for the height where MuJoCo's contact starts.
    double hi = 0.02;  // clear of the 10 mm top
    double lo = -0.005;
    double p[3] = {x, y, hi};
    for (int it = 0; it < 30; ++it) {
      p[2] = 0.5 * (lo + hi);
      s.place(0, p);
      (mujoco(s.m, s.d, theirs, s.field, s.ball, 0.0) > 0 ? lo : hi) = p[2];
    }
    p[2] = lo;
    p[2] -= sink(rng);
    s.place(0, p);
    const int nt = mujoco(s.m, s.d, theirs, s.field, s.ball, 0.0);
    const int no = rd::sphere_hfield_collide(s.m, s.d, ours, s.field, s.ball, 0.0);
    ASSERT_GT(nt, 0);
    ASSERT_GT(no, 0) << "x " << x << " y " << y;
    ASSERT_LE(no, rd::kMaxSphereHFieldContacts);
    ++compared;
    // Same penetration of the deepest contact (MPR stops at its tolerance), except on ridges:
    // MuJoCo takes each triangle's prism alone as a convex solid, and beside a ridge a prism is
    // penetrated more deeply than the surface is. Never less deeply.
    const double dour = deepest(ours, no);
    const double dmj = deepest(theirs, nt);
    EXPECT_GT(dour, dmj - 5e-5) << "x " << x << " y " << y;
    if (std::abs(dour - dmj) < 5e-5) {
      ++close;
    }
    for (int i = 0; i < no; ++i) {
      EXPECT_LT(ours[i].dist, 0.0);
      EXPECT_GT(ours[i].dist, -0.001);
      const double nn =
          std::sqrt(ours[i].frame[0] * ours[i].frame[0] + ours[i].frame[1] * ours[i].frame[1] +
                    ours[i].frame[2] * ours[i].frame[2]);
      EXPECT_NEAR(nn, 1.0, 1e-9);
      double nl[3];
      s.to_local(ours[i].frame, nl);
      EXPECT_GT(nl[2], 0.0);  // pushes the sphere up, out of the ground
    }
  }
  EXPECT_EQ(compared, 500);
  EXPECT_GE(close, 475) << "deepest contacts within 50 um of MuJoCo's in " << close << " of 500";
}

TEST(HFieldContact, SphereBelowTheSurfaceIsPushedOutAlongTheFaceNormal) {
  Scene s;
  mj_kinematics(s.m, s.d);
  // A plane tilted along the field's x: z = 0.5 * (1 + x / 0.2) * top (slope 0.025).
  for (int r = 0; r < 21; ++r) {
    for (int c = 0; c < 21; ++c) {
      s.heights()[r * 21 + c] = static_cast<float>(c / 20.0);
    }
  }
  const double slope = 0.01 / 0.4;
  const double x = 0.031;
  const double y = -0.047;
  const double surface = 0.01 * (x + 0.2) / 0.4;
  const double p[3] = {x, y, surface - 0.004};  // centre 4 mm under the surface
  s.place(0, p);
  mjContact con[mjMAXCONPAIR];
  ASSERT_EQ(rd::sphere_hfield_collide(s.m, s.d, con, s.field, s.ball, 0.0), 1);
  const double nz = 1.0 / std::sqrt(1.0 + slope * slope);
  // (heights are floats: 1e-7 relative)
  EXPECT_NEAR(con[0].dist, -0.004 * nz - 0.003, 1e-8);
  double nl[3];
  s.to_local(con[0].frame, nl);
  EXPECT_NEAR(nl[0], -slope * nz, 1e-7);
  EXPECT_NEAR(nl[1], 0.0, 1e-7);
  EXPECT_NEAR(nl[2], nz, 1e-7);
}

TEST(HFieldContact, SphereInACreaseTouchesBothFaces) {
  Scene s;
  mj_kinematics(s.m, s.d);
  // A V-shaped valley along y at column 10 (x = 0), slopes 0.25 (5 mm per 2 cm column).
  for (int r = 0; r < 21; ++r) {
    for (int c = 0; c < 21; ++c) {
      s.heights()[r * 21 + c] = static_cast<float>(std::min(1.0, 0.5 * std::abs(c - 10)));
    }
  }
  // The 3 mm sphere's centre 3 mm above the valley line: 2.91 mm from each face.
  const double p[3] = {0.0, 0.011, 0.003};
  s.place(0, p);
  mjContact con[mjMAXCONPAIR];
  const int n = rd::sphere_hfield_collide(s.m, s.d, con, s.field, s.ball, 0.0);
  ASSERT_EQ(n, 2);
  EXPECT_NEAR(con[0].dist, 0.003 / std::sqrt(1.0 + 0.0625) - 0.003, 1e-9);
  double a[3];
  double b[3];
  s.to_local(con[0].frame, a);
  s.to_local(con[1].frame, b);
  EXPECT_LT(a[0] * b[0], 0.0);  // the two normals lean towards each other
  EXPECT_NEAR(con[0].dist, con[1].dist, 1e-9);
  // A flat field gives a single contact.
  std::fill(s.heights(), s.heights() + s.n(), 0.0F);
  const double low[3] = {0.0, 0.011, 0.0029};
  s.place(0, low);
  EXPECT_EQ(rd::sphere_hfield_collide(s.m, s.d, con, s.field, s.ball, 0.0), 1);
}

TEST(HFieldContact, SphereBesideTheFieldHitsItsSideWall) {
  Scene s;
  mj_kinematics(s.m, s.d);
  std::fill(s.heights(), s.heights() + s.n(), 0.6F);  // edge 6 mm high
  // Beyond the +x edge by 2 mm, 2 mm below the edge's top: the wall, not the top edge.
  const double p[3] = {0.2 + 0.002, 0.05, 0.004};
  s.place(0, p);
  mjContact con[mjMAXCONPAIR];
  ASSERT_EQ(rd::sphere_hfield_collide(s.m, s.d, con, s.field, s.ball, 0.0), 1);
  EXPECT_NEAR(con[0].dist, 0.002 - 0.003, 1e-9);
  double nl[3];
  s.to_local(con[0].frame, nl);
  EXPECT_NEAR(nl[0], 1.0, 1e-9);
  EXPECT_NEAR(nl[2], 0.0, 1e-9);
  // Above the edge: the top edge, normal up and out.
  const double q[3] = {0.2 + 0.001, 0.05, 0.006 + 0.002};
  s.place(0, q);
  ASSERT_EQ(rd::sphere_hfield_collide(s.m, s.d, con, s.field, s.ball, 0.0), 1);
  s.to_local(con[0].frame, nl);
  EXPECT_GT(nl[0], 0.0);
  EXPECT_GT(nl[2], 0.0);
  EXPECT_NEAR(con[0].dist, std::sqrt(0.001 * 0.001 + 0.002 * 0.002) - 0.003, 1e-7);
}

TEST(HFieldContact, BoxRestsOnStonePeaksWithItsFaceNormal) {
  Scene s;
  mj_kinematics(s.m, s.d);
  std::fill(s.heights(), s.heights() + s.n(), 0.0F);
  // One stone: vertex (10, 10) (field origin) 8 mm high.
  s.heights()[10 * 21 + 10] = 0.8F;
  // Box tilted 0.1 rad about its x axis, bottom face 0.5 mm into the stone tip.
  const double ang = 0.1;
  const double quat_local[4] = {std::cos(0.5 * ang), std::sin(0.5 * ang), 0.0, 0.0};
  // World orientation: field rotation (0.3 about z) times the local tilt.
  mjtNum fq[4];
  mju_mat2Quat(fq, s.d->geom_xmat + 9 * s.field);
  mjtNum q[4];
  mju_mulQuat(q, fq, quat_local);
  const double c[3] = {0.0, 0.0, 0.008 + 0.0025 / std::cos(ang) - 0.0005 / std::cos(ang)};
  s.place(1, c, q);
  mjContact con[mjMAXCONPAIR];
  const int n = rd::box_hfield_collide(s.m, s.d, con, s.field, s.brick, 0.0);
  ASSERT_EQ(n, 1);
  EXPECT_NEAR(con[0].dist, -0.0005, 1e-9);
  double nl[3];
  s.to_local(con[0].frame, nl);
  EXPECT_NEAR(nl[0], 0.0, 1e-9);
  EXPECT_NEAR(nl[1], -std::sin(ang), 1e-9);  // the box's own z axis
  EXPECT_NEAR(nl[2], std::cos(ang), 1e-9);
  // Raised 1 mm: no contact; MuJoCo's collider agrees on both.
  const mjfCollision mujoco = rd::original_hfield_collision(mjGEOM_BOX);
  mjContact theirs[mjMAXCONPAIR];
  EXPECT_GT(mujoco(s.m, s.d, theirs, s.field, s.brick, 0.0), 0);
  const double up[3] = {c[0], c[1], c[2] + 0.001};
  s.place(1, up, q);
  EXPECT_EQ(rd::box_hfield_collide(s.m, s.d, con, s.field, s.brick, 0.0), 0);
  EXPECT_EQ(mujoco(s.m, s.d, theirs, s.field, s.brick, 0.0), 0);
}

TEST(HFieldContact, BoxSunkIntoAFlatFieldReportsItsDeepestPoints) {
  Scene s;
  mj_kinematics(s.m, s.d);
  std::fill(s.heights(), s.heights() + s.n(), 0.5F);            // surface at 5 mm
  const double c[3] = {0.013, -0.021, 0.005 + 0.0025 - 0.001};  // 1 mm into the surface
  s.place(1, c, nullptr);
  // The box is aligned with the world, the field is rotated: its corners and the vertices under
  // it all sit 1 mm deep.
  // Vertices under the box's footprint (box frame = world frame here), all well inside it.
  int under = 0;
  const mjtNum* bp = s.d->geom_xpos + 3 * s.brick;
  for (int r = 0; r < 21; ++r) {
    for (int col = 0; col < 21; ++col) {
      const double lx = 0.02 * col - 0.2;
      const double ly = 0.02 * r - 0.2;
      const double th = 0.3;
      const double wx = 0.03 + std::cos(th) * lx - std::sin(th) * ly - bp[0];
      const double wy = -0.02 + std::sin(th) * lx + std::cos(th) * ly - bp[1];
      if (std::abs(wx) < 0.025 && std::abs(wy) < 0.01) {
        ASSERT_TRUE(0.025 - std::abs(wx) > 0.001 && 0.01 - std::abs(wy) > 0.001);
        ++under;
      }
    }
  }
  ASSERT_GE(under, 1);
  mjContact con[mjMAXCONPAIR];
  const int n = rd::box_hfield_collide(s.m, s.d, con, s.field, s.brick, 0.0);
  EXPECT_EQ(n, std::min(rd::kMaxBoxHFieldContacts, 4 + under));  // 4 bottom corners + vertices
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(con[i].dist, -0.001, 1e-9);
    double nl[3];
    s.to_local(con[i].frame, nl);
    EXPECT_NEAR(nl[2], 1.0, 1e-9);
  }
}

TEST(HFieldContact, InstalledInMujocosTable) {
  rd::install_hfield_collision();
  EXPECT_EQ(mjCOLLISIONFUNC[mjGEOM_HFIELD][mjGEOM_SPHERE], &rd::sphere_hfield_collide);
  EXPECT_EQ(mjCOLLISIONFUNC[mjGEOM_HFIELD][mjGEOM_BOX], &rd::box_hfield_collide);
  EXPECT_NE(rd::original_hfield_collision(mjGEOM_BOX), &rd::box_hfield_collide);
}

}  // namespace
