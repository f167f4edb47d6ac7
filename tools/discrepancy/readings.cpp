// Readings of the paper's point-set constructions (hypotheses, see readings.h).
#include "tools/discrepancy/readings.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "samplers/pointset.h"
#include "samplers/registry.h"

namespace sph::readings {
namespace {
constexpr double kPi = std::numbers::pi;

std::vector<Point2> draw(std::string_view rng, uint64_t seed, int count) {
  auto g = makeGenerator(rng, seed, 0);
  std::vector<Point2> p(static_cast<size_t>(count));
  g->fill(p);
  return p;
}

// --- systematic / stratified ----------------------------------------------------------------------
// n1 x n2 = N with n2 the largest divisor <= sqrt N ("balanced", as the library) or swapped.
void factor(int n, bool swapped, int& n1, int& n2) {
  n2 = 1;
  for (int d = int(std::sqrt(double(n))); d >= 1; --d)
    if (n % d == 0) {
      n2 = d;
      break;
    }
  n1 = n / n2;
  if (swapped) std::swap(n1, n2);
}

struct GridReading {
  bool swapped = false;      // n1 <= n2 instead of n1 >= n2
  bool t2OverN = false;      // t2 = 1/N instead of 1/n2 (theta rows crowd a polar cap)
  bool t2IntDiv = false;     // t2 = 1/n2 in integer arithmetic = 0 (all points at the pole)
  bool phiDegrees = false;   // t1 = 360/n1, passed to cos/sin as if radians
  bool thetaDegrees = false; // theta from arcsin (radians) converted again as if degrees
  bool mirror = false;       // half the set on the upper hemisphere, the other half mirrored (z -> -z)
  bool singleLoop = false;   // one loop k < N pairing phi_{k mod n1} with theta_{k mod n2}
  // One loop k < N over (phi_k, theta_k), the two 1-D arrays of the paper's loops (n1 azimuths,
  // n2 polar angles) indexed by the point index and zero past their ends: every point beyond
  // min(n1, n2) sits at the pole (theta = 0) or on the meridian phi = 0.
  bool indexedArrays = false;
};

std::vector<Vec3> gridSet(const GridReading& r, bool stratified, std::string_view rng, int n, uint64_t seed) {
  const int halves = r.mirror ? 2 : 1;
  if (n % halves) throw std::invalid_argument("mirrored grid needs an even N");
  const int m = n / halves;
  int n1, n2;
  factor(m, r.swapped, n1, n2);
  const auto pts = draw(rng, seed, std::max({n, 2 * (n1 + n2), 2}));
  std::vector<Vec3> out;
  out.reserve(size_t(n));
  for (int h = 0; h < halves; ++h) {
    const size_t base = stratified ? size_t(h) * size_t(std::max(n1, n2)) : size_t(h);
    const double t1 = r.phiDegrees ? 360.0 / n1 : 2 * kPi / n1;
    // t2IntDiv: the quotient 1 / n2 in integer arithmetic, 1 for n2 = 1 and 0 above.
    const double t2 = r.t2IntDiv ? (n2 == 1 ? 1.0 : 0.0) : r.t2OverN ? 1.0 / n : 1.0 / n2;
    // Column i's azimuth and row j's polar angle; an index past its array's end reads 0 (only the
    // indexed-arrays reading goes there).
    auto point = [&](int i, int j) {
      const double u = stratified ? pts[base + size_t(std::min(i, n1 - 1))].u : pts[base].u;
      const double v = stratified ? pts[base + size_t(std::min(j, n2 - 1))].v : pts[base].v;
      const double phi = i < n1 ? t1 * (u + i) : 0.0;
      double theta = j < n2 ? std::asin(std::sqrt(std::min(1.0, t2 * (v + j)))) : 0.0;
      if (r.thetaDegrees) theta *= kPi / 180;
      Vec3 w = sphericalDirection(theta, phi);
      if (h == 1) w.z = -w.z;
      out.push_back(w);
    };
    if (r.indexedArrays) {
      for (int k = 0; k < m; ++k) point(k, k);
    } else if (r.singleLoop)
      for (int k = 0; k < m; ++k) point(k % n1, k % n2);
    else
      for (int i = 0; i < n1; ++i)
        for (int j = 0; j < n2; ++j) point(i, j);
  }
  return out;
}

// --- the paper's printed quadrangle map ----------------------------------------------------------
// Canonical quadrangle Q = {x >= y >= 0, x >= z >= 0} (quarter of the face x = 1); its 24 images
// are (face axis, sign) x (signs of the two other coordinates).
Vec3 quadImage(int cell, Vec3 q) {
  const int axis = cell / 8, s = cell % 8;
  const double sa = (s & 1) ? -1 : 1, sb = (s & 2) ? -1 : 1, sc = (s & 4) ? -1 : 1;
  const int b = (axis + 1) % 3, c = (axis + 2) % 3;
  Vec3 w;
  w[axis] = sa * q.x;
  w[b] = sb * q.y;
  w[c] = sc * q.z;
  return w;
}

// Printed: phi0 = u pi/4, theta = arccot(v / cos phi0); it leaves Q for phi0 > 0 (at u = v = 1,
// theta = 35.3 deg, inside T, whose edge is at 54.7 deg).
// Consistent: theta = arccot(v cos phi0), the face point (1, tan phi0, v).
Vec3 quadCanonical(Point2 uv, bool printed) {
  const double phi0 = uv.u * kPi / 4, c = std::cos(phi0);
  const double theta = printed ? std::atan2(c, uv.v) : std::atan2(1.0, uv.v * c);
  return sphericalDirection(theta, phi0);
}

std::vector<Vec3> quadSet(bool printed, bool symmetric, std::string_view rng, int n, uint64_t seed) {
  if (n % 24) throw std::invalid_argument("quad-sep needs N a multiple of 24");
  const int per = n / 24;
  const auto pts = draw(rng, seed, symmetric ? per : n);
  std::vector<Vec3> out;
  out.reserve(size_t(n));
  for (int cell = 0; cell < 24; ++cell)
    for (int k = 0; k < per; ++k)  // independent: cell c takes points [c per, (c+1) per)
      out.push_back(quadImage(cell, quadCanonical(pts[size_t(symmetric ? k : cell * per + k)], printed)));
  return out;
}

Reading lib(std::string id, std::string paper, std::string desc, std::string method, Domain d, Fill f) {
  return {std::move(id), std::move(paper), std::move(desc),
          [method = std::move(method), d, f](std::string_view rng, int n, uint64_t seed) {
            return generatePoints(method, rng, n, seed, d, f);
          }};
}

Reading grid(std::string id, std::string paper, std::string desc, GridReading g) {
  const bool strat = paper == "stratified";
  return {std::move(id), std::move(paper), std::move(desc),
          [g, strat](std::string_view rng, int n, uint64_t seed) { return gridSet(g, strat, rng, n, seed); }};
}

std::vector<Reading> build() {
  std::vector<Reading> r;
  const Domain S = Domain::Sphere, H = Domain::Hemisphere;
  const Fill I = Fill::Independent, Y = Fill::Symmetric;
  r.push_back(lib("cosine: hemisphere only", "cosine",
                  "library cosine on the hemisphere, scored with the sphere kernel (no z inversion)", "cosine", H, I));
  r.push_back(lib("cosine: sphere, z inverted", "cosine",
                  "library cosine on the sphere: half the points mirrored to z < 0", "cosine", S, I));
  for (std::string m : {"systematic", "stratified"}) {
    r.push_back(grid(m + ": as printed, hemisphere", m, "n1 x n2 = N (n1 >= n2), t2 = 1/n2, upper hemisphere", {}));
    GridReading g;
    g.mirror = true;
    r.push_back(grid(m + ": as printed, z inverted", m, "N/2 grid on each hemisphere (library's sphere)", g));
    g = {};
    g.swapped = true;
    r.push_back(grid(m + ": n1 <= n2", m, "factorisation swapped (more theta rows than phi columns)", g));
    g = {};
    g.t2OverN = true;
    r.push_back(grid(m + ": t2 = 1/N", m, "theta_j = arcsin sqrt((v + j)/N): rows crowd the cap sin^2 theta < 1/n1", g));
    g.swapped = true;
    r.push_back(grid(m + ": t2 = 1/N, n1 <= n2", m, "as above with the factorisation swapped", g));
    g = {};
    g.t2IntDiv = true;
    r.push_back(grid(m + ": t2 = 1/n2 integer", m, "integer division makes t2 = 0: every point at the pole", g));
    g = {};
    g.phiDegrees = true;
    r.push_back(grid(m + ": phi in degrees", m, "t1 = 360/n1 given to cos/sin as radians", g));
    g = {};
    g.thetaDegrees = true;
    r.push_back(grid(m + ": theta as degrees", m, "theta (radians) converted to radians again: cap of 1.57 deg", g));
    g = {};
    g.singleLoop = true;
    r.push_back(grid(m + ": single loop", m, "one loop k < N over (phi_{k mod n1}, theta_{k mod n2})", g));
    g = {};
    g.indexedArrays = true;
    r.push_back(grid(m + ": indexed arrays", m,
                     "points (phi_k, theta_k), k < N, from the n1 phi's and n2 theta's indexed by k and 0 past their "
                     "ends: all but min(n1, n2) points collapse to the pole or the phi = 0 meridian", g));
    g.swapped = true;
    r.push_back(grid(m + ": indexed arrays, n1 <= n2", m, "as above with the factorisation swapped", g));
  }
  r.push_back(lib("tri-sep: independent", "tri-sep", "paper's triangle map, own points per cell (library)", "tri-sep", S, I));
  r.push_back(lib("tri-sep: symmetric copies", "tri-sep", "one (u, v) copied into all 48 cells", "tri-sep", S, Y));
  r.push_back(lib("tri-sep-ea: independent", "tri-sep", "exact equal-area triangle (Arvo)", "tri-sep-ea", S, I));
  r.push_back(lib("quad-sep: consistent, independent", "quad-sep", "theta = arccot(v cos phi0) (library)", "quad-sep", S, I));
  r.push_back(lib("quad-sep: consistent, symmetric copies", "quad-sep", "one (u, v) for all 24 cells", "quad-sep", S, Y));
  r.push_back({"quad-sep: PRINTED formula, independent", "quad-sep",
               "READING ONLY: theta = arccot(v / cos phi0) as printed (leaves the cell)",
               [](std::string_view rng, int n, uint64_t seed) { return quadSet(true, false, rng, n, seed); }});
  r.push_back({"quad-sep: PRINTED formula, symmetric copies", "quad-sep",
               "READING ONLY: printed formula, one (u, v) for all 24 cells",
               [](std::string_view rng, int n, uint64_t seed) { return quadSet(true, true, rng, n, seed); }});
  r.push_back(lib("quad-sep-ea: independent", "quad-sep", "exact equal-area quadrangle (Urena et al.)", "quad-sep-ea", S, I));
  r.push_back(lib("combined-sep: equal count", "combined-sep", "N/32 points in each of 16 T + 16 Q", "combined-sep-equal", S, I));
  r.push_back(lib("combined-sep: equal count, symmetric", "combined-sep", "equal count, one (u, v) per shape copied",
                  "combined-sep-equal", S, Y));
  r.push_back(lib("combined-sep: area-proportional", "combined-sep", "Q cells get twice the points of T cells",
                  "combined-sep", S, I));
  r.push_back(lib("combined-sep-ea: independent", "combined-sep", "exact equal-area cells, area-proportional",
                  "combined-sep-ea", S, I));
  return r;
}
}  // namespace

const std::vector<Reading>& allReadings() {
  static const std::vector<Reading> r = build();
  return r;
}

std::optional<ReproducingReading> reproducingReading(std::string_view paperMethod) {
  std::string id, what, why;
  if (paperMethod == "cosine") {
    id = "cosine: hemisphere only";
    what = "cosine-weighted points on the upper hemisphere only, scored with the sphere kernel";
    why = "the library mirrors half the points to z < 0, as the paper's text says; its numbers do not";
  } else if (paperMethod == "systematic" || paperMethod == "stratified") {
    id = std::string(paperMethod) + ": indexed arrays, n1 <= n2";
    what = "the N points take the two 1-D arrays of the paper's loops (n1 <= n2 azimuths and polar angles) indexed "
           "by the point index, 0 past their ends";
    why = "the library's grid covers the sphere; the paper's values rise towards the one-point 0.2821, as sets "
          "collapsing onto the pole do (within 1.5 %, not 1e-3)";
  } else {
    return std::nullopt;
  }
  for (const Reading& r : allReadings())
    if (r.id == id) return ReproducingReading{&r, what, why};
  return std::nullopt;
}

}  // namespace sph::readings
