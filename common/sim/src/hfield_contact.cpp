#include "hfield_contact.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>

namespace roachlab::sim::detail {
namespace {

struct V3 {
  double x, y, z;
};
V3 operator-(V3 a, V3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
V3 operator+(V3 a, V3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
V3 operator*(double s, V3 a) {
  return {s * a.x, s * a.y, s * a.z};
}
double dot(V3 a, V3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// Closest point to p on triangle (a, b, c), by Voronoi region of the vertices, edges and face.
// *interior is true when the point lies inside the face (not on an edge or a vertex).
V3 closest_on_triangle(V3 p, V3 a, V3 b, V3 c, bool* interior) {
  *interior = false;
  const V3 ab = b - a;
  const V3 ac = c - a;
  const V3 ap = p - a;
  const double d1 = dot(ab, ap);
  const double d2 = dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) {
    return a;
  }
  const V3 bp = p - b;
  const double d3 = dot(ab, bp);
  const double d4 = dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) {
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    return a + (d1 / (d1 - d3)) * ab;
  }
  const V3 cp = p - c;
  const double d5 = dot(ab, cp);
  const double d6 = dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) {
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    return a + (d2 / (d2 - d6)) * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double den = 1.0 / (va + vb + vc);
  *interior = true;
  return a + (vb * den) * ab + (vc * den) * ac;
}

struct Candidate {
  double s;  // distance centre - closest point [m]
  V3 q;      // closest point (height-field frame)
  V3 n;      // unit normal, surface -> sphere
  bool interior;
};

// Upward unit normal of triangle (a, b, c) (any winding).
V3 face_normal(V3 a, V3 b, V3 c) {
  V3 n = cross(b - a, c - a);
  if (n.z < 0.0) {
    n = -1.0 * n;
  }
  const double len = std::sqrt(dot(n, n));
  return len > 0.0 ? (1.0 / len) * n : V3{0.0, 0.0, 1.0};
}

void write_contact(mjContact* c, const mjtNum* mat, const mjtNum* pos, V3 p, V3 n, double s,
                   double radius) {
  // Local frame -> world: world = mat * local + pos (mat row-major).
  const double dist = s - radius;
  const V3 lp = p - (0.5 * (s + radius)) * n;
  c->dist = dist;
  c->frame[0] = mat[0] * n.x + mat[1] * n.y + mat[2] * n.z;
  c->frame[1] = mat[3] * n.x + mat[4] * n.y + mat[5] * n.z;
  c->frame[2] = mat[6] * n.x + mat[7] * n.y + mat[8] * n.z;
  c->frame[3] = c->frame[4] = c->frame[5] = 0.0;
  c->frame[6] = c->frame[7] = c->frame[8] = 0.0;
  c->pos[0] = mat[0] * lp.x + mat[1] * lp.y + mat[2] * lp.z + pos[0];
  c->pos[1] = mat[3] * lp.x + mat[4] * lp.y + mat[5] * lp.z + pos[1];
  c->pos[2] = mat[6] * lp.x + mat[7] * lp.y + mat[8] * lp.z + pos[2];
}

// A height field in its own frame: vertex (r, c) at (dx*c - sx, dy*r - sy, data*sz).
struct Field {
  int nrow = 0, ncol = 0;
  double sx = 0, sy = 0, sz = 0, base = 0, dx = 0, dy = 0;
  const float* data = nullptr;

  Field(const mjModel* m, int hid)
      : nrow(m->hfield_nrow[hid]),
        ncol(m->hfield_ncol[hid]),
        sx(m->hfield_size[4 * hid + 0]),
        sy(m->hfield_size[4 * hid + 1]),
        sz(m->hfield_size[4 * hid + 2]),
        base(m->hfield_size[4 * hid + 3]),
        data(m->hfield_data + m->hfield_adr[hid]) {
    dx = ncol > 1 ? 2.0 * sx / (ncol - 1) : 0.0;
    dy = nrow > 1 ? 2.0 * sy / (nrow - 1) : 0.0;
  }
  V3 vert(int r, int c) const {
    return V3{dx * c - sx, dy * r - sy, static_cast<double>(data[r * ncol + c]) * sz};
  }
  // Surface height and upward normal under (x, y); false outside the grid.
  bool surface(double x, double y, double* h, V3* n) const {
    if (std::abs(x) > sx || std::abs(y) > sy) {
      return false;
    }
    const double fu = (x + sx) / dx;
    const double fv = (y + sy) / dy;
    const int c0 = std::clamp(static_cast<int>(std::floor(fu)), 0, ncol - 2);
    const int r0 = std::clamp(static_cast<int>(std::floor(fv)), 0, nrow - 2);
    const double u = fu - c0;
    const double v = fv - r0;
    const V3 v00 = vert(r0, c0);
    const V3 v10 = vert(r0, c0 + 1);
    const V3 v01 = vert(r0 + 1, c0);
    const V3 v11 = vert(r0 + 1, c0 + 1);
    if (v >= u) {  // triangle (c, r+1), (c, r), (c+1, r+1)
      *h = v00.z + v * (v01.z - v00.z) + u * (v11.z - v01.z);
      *n = face_normal(v01, v00, v11);
    } else {  // triangle (c, r), (c+1, r+1), (c+1, r)
      *h = v00.z + u * (v10.z - v00.z) + v * (v11.z - v10.z);
      *n = face_normal(v00, v11, v10);
    }
    return true;
  }
};

// World -> height-field frame (local = mat^T (world - pos)) and back.
V3 to_local(const mjtNum* mat, const mjtNum* pos, const mjtNum* w) {
  const double x = w[0] - pos[0];
  const double y = w[1] - pos[1];
  const double z = w[2] - pos[2];
  return {mat[0] * x + mat[3] * y + mat[6] * z, mat[1] * x + mat[4] * y + mat[7] * z,
          mat[2] * x + mat[5] * y + mat[8] * z};
}

// One contact from a surface point `q` (local frame), unit normal `n` (surface -> other geom) and
// penetration `depth` (> 0 when overlapping).
void write_point_contact(mjContact* c, const mjtNum* mat, const mjtNum* pos, V3 q, V3 n,
                         double depth) {
  const V3 lp = q - (0.5 * depth) * n;
  c->dist = -depth;
  c->frame[0] = mat[0] * n.x + mat[1] * n.y + mat[2] * n.z;
  c->frame[1] = mat[3] * n.x + mat[4] * n.y + mat[5] * n.z;
  c->frame[2] = mat[6] * n.x + mat[7] * n.y + mat[8] * n.z;
  for (int i = 3; i < 9; ++i) {
    c->frame[i] = 0.0;
  }
  c->pos[0] = mat[0] * lp.x + mat[1] * lp.y + mat[2] * lp.z + pos[0];
  c->pos[1] = mat[3] * lp.x + mat[4] * lp.y + mat[5] * lp.z + pos[1];
  c->pos[2] = mat[6] * lp.x + mat[7] * lp.y + mat[8] * lp.z + pos[2];
}

mjfCollision g_original_sphere = nullptr;
mjfCollision g_original_box = nullptr;
std::once_flag g_once;

}  // namespace

int sphere_hfield_collide(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2,
                          mjtNum margin) {
  const Field f(m, m->geom_dataid[g1]);
  if (f.nrow < 2 || f.ncol < 2) {
    return 0;
  }
  const mjtNum* pos1 = d->geom_xpos + 3 * g1;
  const mjtNum* mat1 = d->geom_xmat + 9 * g1;
  const double radius = m->geom_size[3 * g2];
  const double reach = radius + margin;
  const V3 p = to_local(mat1, pos1, d->geom_xpos + 3 * g2);
  const double sx = f.sx;
  const double sy = f.sy;
  if (p.x - reach > sx || p.x + reach < -sx || p.y - reach > sy || p.y + reach < -sy ||
      p.z - reach > f.sz || p.z + reach < -f.base) {
    return 0;
  }
  const double dx = f.dx;
  const double dy = f.dy;
  const int ncol = f.ncol;
  const int nrow = f.nrow;
  auto vert = [&f](int r, int c) { return f.vert(r, c); };

  // Centre below the surface (deep penetration): one contact along the normal of the triangle
  // under the centre.
  {
    double h = 0.0;
    V3 n{0.0, 0.0, 1.0};
    if (f.surface(p.x, p.y, &h, &n) && p.z < h) {
      write_contact(con, mat1, pos1, p, n, (p.z - h) * n.z, radius);
      return 1;
    }
  }

  // Candidate closest points on the triangles of the cells the sphere's box overlaps.
  const int cmin = std::max(0, static_cast<int>(std::floor((p.x - reach + sx) / dx)));
  const int cmax = std::min(ncol - 2, static_cast<int>(std::floor((p.x + reach + sx) / dx)));
  const int rmin = std::max(0, static_cast<int>(std::floor((p.y - reach + sy) / dy)));
  const int rmax = std::min(nrow - 2, static_cast<int>(std::floor((p.y + reach + sy) / dy)));
  constexpr int kMaxCand = 16;
  Candidate cand[kMaxCand];
  int ncand = 0;
  const double zfloor = p.z - reach;
  const double reach2 = reach * reach;
  auto consider = [&](V3 a, V3 b, V3 c) {
    if (a.z < zfloor && b.z < zfloor && c.z < zfloor) {
      return;
    }
    bool interior = false;
    const V3 q = closest_on_triangle(p, a, b, c, &interior);
    const V3 diff = p - q;
    const double s2 = dot(diff, diff);
    if (s2 >= reach2) {
      return;
    }
    const double s = std::sqrt(s2);
    const V3 n = s > 1e-12 ? (1.0 / s) * diff : face_normal(a, b, c);
    const Candidate k{s, q, n, interior};
    // Keep the kMaxCand nearest, sorted by distance.
    int at = ncand < kMaxCand ? ncand++ : kMaxCand;
    if (at == kMaxCand) {
      if (s >= cand[kMaxCand - 1].s) {
        return;
      }
      at = kMaxCand - 1;
    }
    while (at > 0 && cand[at - 1].s > s) {
      cand[at] = cand[at - 1];
      --at;
    }
    cand[at] = k;
  };
  for (int r = rmin; r <= rmax; ++r) {
    for (int c = cmin; c <= cmax; ++c) {
      const V3 v00 = vert(r, c);
      const V3 v10 = vert(r, c + 1);
      const V3 v01 = vert(r + 1, c);
      const V3 v11 = vert(r + 1, c + 1);
      consider(v01, v00, v11);
      consider(v00, v11, v10);
    }
  }
  // Beside the field and below its edge: the solid's vertical side wall (horizontal normal).
  const double wx = std::clamp(p.x, -sx, sx);
  const double wy = std::clamp(p.y, -sy, sy);
  if (wx != p.x || wy != p.y) {
    double h = 0.0;
    V3 n{0.0, 0.0, 1.0};
    const double s = std::hypot(p.x - wx, p.y - wy);
    if (f.surface(wx, wy, &h, &n) && p.z < h && s < reach) {
      const Candidate k{s, V3{wx, wy, p.z}, V3{(p.x - wx) / s, (p.y - wy) / s, 0.0}, true};
      int at = ncand < kMaxCand ? ncand++ : kMaxCand - 1;
      while (at > 0 && cand[at - 1].s > s) {
        cand[at] = cand[at - 1];
        --at;
      }
      cand[at] = k;
    }
  }
  if (ncand == 0) {
    return 0;
  }

  // The nearest point always; others only where the sphere meets another face elsewhere (the
  // other local minima of the distance). Edge and vertex points of other triangles are the same
  // surface point as a neighbour's, or not a minimum at all.
  const double sep2 = (0.25 * radius) * (0.25 * radius);
  V3 kept[kMaxSphereHFieldContacts];
  int n = 0;
  for (int i = 0; i < ncand && n < kMaxSphereHFieldContacts; ++i) {
    if (i > 0 && !cand[i].interior) {
      continue;
    }
    bool dup = false;
    for (int j = 0; j < n && !dup; ++j) {
      const V3 e = cand[i].q - kept[j];
      dup = dot(e, e) < sep2;
    }
    if (dup) {
      continue;
    }
    kept[n] = cand[i].q;
    write_contact(con + n, mat1, pos1, p, cand[i].n, cand[i].s, radius);
    ++n;
  }
  return n;
}

int box_hfield_collide(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2,
                       mjtNum margin) {
  const Field f(m, m->geom_dataid[g1]);
  if (f.nrow < 2 || f.ncol < 2) {
    return 0;
  }
  const mjtNum* pos1 = d->geom_xpos + 3 * g1;
  const mjtNum* mat1 = d->geom_xmat + 9 * g1;
  const mjtNum* size = m->geom_size + 3 * g2;
  const double hs[3] = {size[0] + margin, size[1] + margin, size[2] + margin};
  const V3 b = to_local(mat1, pos1, d->geom_xpos + 3 * g2);
  // Box axes in the height-field frame: axis[i] = mat1^T * (column i of the box's world matrix).
  const mjtNum* mb = d->geom_xmat + 9 * g2;
  V3 axis[3];
  for (int i = 0; i < 3; ++i) {
    const mjtNum w[3] = {mb[i], mb[3 + i], mb[6 + i]};
    axis[i] = {mat1[0] * w[0] + mat1[3] * w[1] + mat1[6] * w[2],
               mat1[1] * w[0] + mat1[4] * w[1] + mat1[7] * w[2],
               mat1[2] * w[0] + mat1[5] * w[1] + mat1[8] * w[2]};
  }
  // Axis-aligned extent of the box in the height-field frame; nothing below the field's top.
  double ext[3] = {0.0, 0.0, 0.0};
  for (int i = 0; i < 3; ++i) {
    ext[0] += std::abs(axis[i].x) * hs[i];
    ext[1] += std::abs(axis[i].y) * hs[i];
    ext[2] += std::abs(axis[i].z) * hs[i];
  }
  if (b.z - ext[2] > f.sz || b.z + ext[2] < -f.base || b.x - ext[0] > f.sx ||
      b.x + ext[0] < -f.sx || b.y - ext[1] > f.sy || b.y + ext[1] < -f.sy) {
    return 0;
  }

  struct Hit {
    double depth;
    V3 q;
    V3 n;
  };
  Hit hit[kMaxBoxHFieldContacts];
  int nhit = 0;
  auto add = [&](double depth, V3 q, V3 n) {
    int at = nhit < kMaxBoxHFieldContacts ? nhit++ : kMaxBoxHFieldContacts;
    if (at == kMaxBoxHFieldContacts) {
      if (depth <= hit[kMaxBoxHFieldContacts - 1].depth) {
        return;
      }
      at = kMaxBoxHFieldContacts - 1;
    }
    while (at > 0 && hit[at - 1].depth < depth) {
      hit[at] = hit[at - 1];
      --at;
    }
    hit[at] = Hit{depth, q, n};
  };

  // Height-field vertices inside the box: out through the face of least penetration.
  const double zlow = b.z - ext[2];
  const int cmin = std::max(0, static_cast<int>(std::ceil((b.x - ext[0] + f.sx) / f.dx)));
  const int cmax = std::min(f.ncol - 1, static_cast<int>(std::floor((b.x + ext[0] + f.sx) / f.dx)));
  const int rmin = std::max(0, static_cast<int>(std::ceil((b.y - ext[1] + f.sy) / f.dy)));
  const int rmax = std::min(f.nrow - 1, static_cast<int>(std::floor((b.y + ext[1] + f.sy) / f.dy)));
  for (int r = rmin; r <= rmax; ++r) {
    for (int c = cmin; c <= cmax; ++c) {
      const V3 v = f.vert(r, c);
      if (v.z < zlow) {
        continue;
      }
      const V3 rel = v - b;
      double best = 0.0;
      int face = -1;
      double sign = 1.0;
      bool inside = true;
      for (int i = 0; i < 3 && inside; ++i) {
        const double l = dot(rel, axis[i]);
        const double pen = hs[i] - std::abs(l);
        inside = pen > 0.0;
        if (inside && (face < 0 || pen < best)) {
          best = pen;
          face = i;
          sign = l < 0.0 ? 1.0 : -1.0;  // the box moves away from the vertex
        }
      }
      if (inside) {
        add(best - margin, v, sign * axis[face]);
      }
    }
  }
  // Box corners below the surface: out along the normal of the triangle under the corner.
  for (int k = 0; k < 8; ++k) {
    const V3 corner = b + ((k & 1) ? hs[0] : -hs[0]) * axis[0] +
                      ((k & 2) ? hs[1] : -hs[1]) * axis[1] + ((k & 4) ? hs[2] : -hs[2]) * axis[2];
    double h = 0.0;
    V3 n{0.0, 0.0, 1.0};
    if (corner.z < f.sz && f.surface(corner.x, corner.y, &h, &n) && corner.z < h) {
      const double depth = (h - corner.z) * n.z;
      add(depth - margin, corner + depth * n, n);
    }
  }
  for (int i = 0; i < nhit; ++i) {
    write_point_contact(con + i, mat1, pos1, hit[i].q, hit[i].n, hit[i].depth);
  }
  return nhit;
}

void install_hfield_collision() {
  std::call_once(g_once, [] {
    g_original_sphere = mjCOLLISIONFUNC[mjGEOM_HFIELD][mjGEOM_SPHERE];
    g_original_box = mjCOLLISIONFUNC[mjGEOM_HFIELD][mjGEOM_BOX];
    mjCOLLISIONFUNC[mjGEOM_HFIELD][mjGEOM_SPHERE] = &sphere_hfield_collide;
    mjCOLLISIONFUNC[mjGEOM_HFIELD][mjGEOM_BOX] = &box_hfield_collide;
  });
}

mjfCollision original_hfield_collision(mjtGeom other) {
  install_hfield_collision();
  return other == mjGEOM_BOX ? g_original_box : g_original_sphere;
}

}  // namespace roachlab::sim::detail
