// Geometric and numerical properties of every registry method on both domains: unit outputs
// in their cell, cells that partition the domain, pdf normalisation, the corners of the unit
// square, inverse maps, and the errors for bad input.
#include <cmath>
#include <set>
#include <stdexcept>

#include <gtest/gtest.h>

#include "tests/common/chi2.h"
#include "tests/samplers/params.h"
#include "samplers/pointset.h"
#include "tests/support/support.h"

namespace sph::test::samplers {
using sph::Domain;
using sph::Method;
using sph::Point2;
using sph::Vec3;
using sph::test::samplers::MethodDomain;

namespace {

using sph::test::support::kPi;
constexpr double kUnitTol = 1e-12;  // |‖w‖ - 1| for every output
constexpr double kOneMinus = 0x1.fffffffffffffp-1;  // 1 - 2^-53

double norm(Vec3 w) { return std::sqrt(w.x * w.x + w.y * w.y + w.z * w.z); }
bool finite(Vec3 w) { return std::isfinite(w.x) && std::isfinite(w.y) && std::isfinite(w.z); }
bool inDomain(Vec3 w, Domain d) { return d == Domain::Sphere || w.z >= 0; }
double maxAbsDiff(Vec3 a, Vec3 b) {
  return std::max({std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)});
}

class MethodTest : public ::testing::TestWithParam<MethodDomain> {
 protected:
  const Method& m() const { return *GetParam().method; }
  Domain d() const { return GetParam().domain; }
};

std::string paramName(const ::testing::TestParamInfo<MethodDomain>& info) {
  return sph::test::samplers::methodDomainName(info.param);
}

// map(): every slot, random (u, v): unit, in the domain, in the slot's cell.
TEST_P(MethodTest, MapGivesUnitVectorsInTheSlotsCell) {
  sph::test::samplers::Rng rng(11);
  for (int n : sph::test::samplers::setSizes()) {
    const int slots = m().slots(d(), n);
    ASSERT_GE(slots, 1);
    for (int k = 0; k < 20000; ++k) {
      const int slot = rng.below(slots);
      const Point2 uv = rng.point();
      const Vec3 w = m().map(slot, uv, d(), n);
      ASSERT_TRUE(finite(w)) << "slot " << slot << " uv " << uv.u << "," << uv.v;
      ASSERT_LE(std::abs(norm(w) - 1), kUnitTol) << "slot " << slot << " n " << n;
      ASSERT_TRUE(inDomain(w, d())) << "z = " << w.z;
      const int cell = m().cellOfSlot(slot, d(), n);
      ASSERT_TRUE(cell >= 0 && cell < m().cells(d(), n));
      ASSERT_TRUE(m().inCell(cell, w, d(), n))
          << "slot " << slot << " (cell " << cell << ") uv " << uv.u << "," << uv.v << " -> " << w.x << ","
          << w.y << "," << w.z << " n " << n;
    }
  }
}

// setSample(): both fills, random offsets: unit, in the domain, in the cell of slotOf().
TEST_P(MethodTest, SetSamplesAreUnitAndInTheirSlotsCell) {
  sph::test::samplers::Rng rng(12);
  for (sph::Fill fill : {sph::Fill::Independent, sph::Fill::Symmetric}) {
    for (int n : sph::test::samplers::setSizes()) {
      std::vector<Point2> pts(static_cast<size_t>(n));
      const int slots = m().slots(d(), n);
      for (int set = 0; set < 200; ++set) {
        for (Point2& p : pts) p = rng.point();
        const int off = rng.below(slots);
        for (int i = 0; i < n; ++i) {
          const Vec3 w = m().setSample(i, n, d(), pts, off, fill);
          ASSERT_TRUE(finite(w));
          ASSERT_LE(std::abs(norm(w) - 1), kUnitTol);
          ASSERT_TRUE(inDomain(w, d()));
          const int slot = m().slotOf(i, n, d(), off, fill);
          ASSERT_TRUE(slot >= 0 && slot < slots);
          ASSERT_TRUE(m().inCell(m().cellOfSlot(slot, d(), n), w, d(), n))
              << "sample " << i << " of " << n << ", slot " << slot << ", fill " << sph::toString(fill);
        }
      }
    }
  }
}

// A full set with offset 0 visits every slot equally often (the paper's point set).
// smallestFullSet(n): a full set, not below n, and no full set lies between n and it.
TEST_P(MethodTest, SmallestFullSetIsTheFirstFullSizeAtOrAboveN) {
  for (int n : {-3, 0, 1, 2, 4, 7, 64, 96, 100, 256}) {
    const int f = m().smallestFullSet(d(), n);
    ASSERT_GT(f, 0) << "n " << n;
    EXPECT_TRUE(m().fullSet(d(), f)) << "n " << n << " -> " << f;
    EXPECT_GE(f, std::max(n, 1));
    for (int c = std::max(n, 1); c < f; ++c) EXPECT_FALSE(m().fullSet(d(), c)) << "n " << n << ": " << c << " is full";
  }
}

TEST_P(MethodTest, FullSetVisitsEverySlotEqually) {
  for (sph::Fill fill : {sph::Fill::Independent, sph::Fill::Symmetric}) {
    const int n = 96;
    ASSERT_TRUE(m().fullSet(d(), n)) << "96 is the paper's smallest N";
    const int slots = m().slots(d(), n);
    std::vector<int> count(size_t(slots), 0);
    for (int i = 0; i < n; ++i) ++count[size_t(m().slotOf(i, n, d(), 0, fill))];
    for (int s = 0; s < slots; ++s) EXPECT_EQ(count[size_t(s)], n / slots) << "slot " << s;
  }
}

// Random directions away from boundaries lie in exactly one cell; directions below the
// hemisphere lie in none.
TEST_P(MethodTest, CellsPartitionTheDomain) {
  sph::test::samplers::Rng rng(13);
  for (int n : sph::test::samplers::setSizes()) {
    const int cells = m().cells(d(), n);
    for (int k = 0; k < 20000; ++k) {
      const Vec3 w = rng.direction(Domain::Sphere);
      int hits = 0;
      for (int c = 0; c < cells; ++c) hits += m().inCell(c, w, d(), n);
      if (d() == Domain::Hemisphere && w.z < -1e-9) {
        ASSERT_EQ(hits, 0) << "a cell extends below the hemisphere at z = " << w.z;
      } else if (inDomain(w, d())) {
        ASSERT_EQ(hits, 1) << "direction " << w.x << "," << w.y << "," << w.z << " in " << hits
                           << " cells (n " << n << ")";
      }
    }
  }
}

// No gap on the seams: directions on cell boundaries (cube edges and diagonals, poles,
// equator, phi = 0) lie in at least one cell.
TEST_P(MethodTest, BoundaryDirectionsAreCovered) {
  const double c[] = {-1, -0.5, 0, 0.5, 1};
  for (int n : sph::test::samplers::setSizes()) {
    const int cells = m().cells(d(), n);
    for (double x : c)
      for (double y : c)
        for (double z : c) {
          if (x == 0 && y == 0 && z == 0) continue;
          const Vec3 w = sph::normalize(Vec3{x, y, z});
          if (!inDomain(w, d())) continue;
          int hits = 0;
          for (int k = 0; k < cells; ++k) hits += m().inCell(k, w, d(), n);
          EXPECT_GE(hits, 1) << "gap at " << w.x << "," << w.y << "," << w.z << " (n " << n << ")";
        }
  }
}

// The pdf is a density on the domain: finite, >= 0, zero below the hemisphere, integral 1.
TEST_P(MethodTest, PdfIntegratesToOne) {
  auto pdf = [&](const Vec3& w) { return m().pdf(w, d()); };
  const auto region = d() == Domain::Sphere ? sph::test::common::Region::Sphere : sph::test::common::Region::Hemisphere;
  // Tolerance 1e-5: adaptive cubature to 1e-7 per bin over 16 x 32 bins (measured error of the
  // cubature itself <= 2e-6 here; the paper's triangle map has an integrable 1/r singularity
  // at every face centre and the separation pdfs jump across cube edges).
  const double integral = sph::test::common::integrate(pdf, region, 1e-7, 16, 32);
  EXPECT_NEAR(integral, 1.0, 1e-5);
  sph::test::samplers::Rng rng(14);
  for (int k = 0; k < 20000; ++k) {
    const Vec3 w = rng.direction(Domain::Sphere);
    const double p = m().pdf(w, d());
    ASSERT_TRUE(std::isfinite(p) && p >= 0) << p;
    if (d() == Domain::Hemisphere && w.z < 0) {
      ASSERT_EQ(p, 0.0) << "pdf below the hemisphere";
    }
  }
}

// uniform() is exactly the claim that pdf() is constant 1/|domain|.
TEST_P(MethodTest, UniformFlagMatchesPdf) {
  const double area = d() == Domain::Sphere ? 4 * kPi : 2 * kPi;
  sph::test::samplers::Rng rng(15);
  double lo = INFINITY, hi = 0;
  for (int k = 0; k < 20000; ++k) {
    const double p = m().pdf(rng.direction(d()), d());
    lo = std::min(lo, p), hi = std::max(hi, p);
  }
  if (m().uniform()) {
    EXPECT_NEAR(lo * area, 1.0, 1e-12);
    EXPECT_NEAR(hi * area, 1.0, 1e-12);
  } else {
    EXPECT_GT(hi / lo, 1.01) << "claims non-uniform but pdf is constant";
  }
}

// u, v in {0, 1 - 2^-53, 1} for every slot: finite, unit, in the domain and the cell.
TEST_P(MethodTest, CornersAndEdgesOfTheUnitSquare) {
  const double e[] = {0.0, kOneMinus, 1.0};
  for (int n : sph::test::samplers::setSizes()) {
    const int slots = m().slots(d(), n);
    for (int slot = 0; slot < slots; ++slot)
      for (double u : e)
        for (double v : e) {
          const Vec3 w = m().map(slot, {u, v}, d(), n);
          ASSERT_TRUE(finite(w)) << "slot " << slot << " uv " << u << "," << v;
          ASSERT_LE(std::abs(norm(w) - 1), kUnitTol) << "slot " << slot << " uv " << u << "," << v;
          ASSERT_TRUE(inDomain(w, d())) << "slot " << slot << " uv " << u << "," << v << " z " << w.z;
          ASSERT_TRUE(m().inCell(m().cellOfSlot(slot, d(), n), w, d(), n))
              << "slot " << slot << " uv " << u << "," << v << " -> " << w.x << "," << w.y << "," << w.z << " (n " << n
              << "): the pole belongs to every cell that touches it";
          const double p = m().pdf(w, d());
          // The paper's triangle map is singular at the face centre (v = 0): +inf is its exact
          // density there; NaN or negative never is.
          ASSERT_FALSE(std::isnan(p)) << "pdf NaN at slot " << slot << " uv " << u << "," << v;
          ASSERT_GE(p, 0.0);
        }
  }
}

// Local area scale of map() at (u, v) by central differences; near zero where the map is
// degenerate (a pole of a polar map, the apex of the paper's triangle map).
double jacobianArea(const Method& m, int slot, Point2 uv, Domain d, int n) {
  const double h = 1e-6;
  const Vec3 du = m.map(slot, {uv.u + h, uv.v}, d, n) - m.map(slot, {uv.u - h, uv.v}, d, n);
  const Vec3 dv = m.map(slot, {uv.u, uv.v + h}, d, n) - m.map(slot, {uv.u, uv.v - h}, d, n);
  return norm(sph::cross(du, dv)) / (4 * h * h);
}

// pdf() is the inverse Jacobian of map(): for a sample in slot s of S, pdf(w) * |dw/du x dw/dv|
// * S counts the slots whose image contains w (1, or 2 for a cell with two slots), so it must be
// a small positive integer. Central differences (h = 1e-6): relative tolerance 1e-5. Skipped
// where the map is degenerate (area scale < 1e-3) and near the square's edges.
TEST_P(MethodTest, PdfIsTheInverseJacobianOfMap) {
  sph::test::samplers::Rng rng(18);
  int checked = 0;
  for (int n : sph::test::samplers::setSizes()) {
    const int slots = m().slots(d(), n);
    for (int k = 0; k < 5000; ++k) {
      const int slot = rng.below(slots);
      const Point2 uv{1e-3 + (1 - 2e-3) * rng.u01(), 1e-3 + (1 - 2e-3) * rng.u01()};
      const double jac = jacobianArea(m(), slot, uv, d(), n);
      if (jac < 1e-3) continue;
      const double mult = m().pdf(m().map(slot, uv, d(), n), d()) * jac * slots;
      const double nearest = std::max(1.0, std::round(mult));
      ASSERT_NEAR(mult / nearest, 1.0, 1e-5) << "slot " << slot << " of " << slots << ", uv " << uv.u << "," << uv.v
                                             << ": pdf * jacobian * slots = " << mult;
      ASSERT_LE(nearest, 2.0);
      ++checked;
    }
  }
  EXPECT_GT(checked, 10000);
}

// invert(map(slot, uv)) returns a preimage of the same direction (tolerance 1e-9 per
// component), in the same cell; where the map is well conditioned (area scale >= 1e-3) and the
// slot is the one sampled, the (u, v) itself comes back to 1e-7. Skipped: methods without an
// inverse (checked to return nullopt consistently).
TEST_P(MethodTest, InverseOfMapIsIdentity) {
  sph::test::samplers::Rng rng(16);
  int inverted = 0, compared = 0;
  for (int n : sph::test::samplers::setSizes()) {
    const int slots = m().slots(d(), n);
    for (int k = 0; k < 5000; ++k) {
      const int slot = rng.below(slots);
      // Away from the square's edges, where clamping and seams make preimages ambiguous.
      const Point2 uv{1e-6 + (1 - 2e-6) * rng.u01(), 1e-6 + (1 - 2e-6) * rng.u01()};
      const Vec3 w = m().map(slot, uv, d(), n);
      const auto r = m().invert(w, d(), n);
      if (!r) continue;
      ++inverted;
      ASSERT_TRUE(r->slot >= 0 && r->slot < slots);
      const Vec3 back = m().map(r->slot, r->uv, d(), n);
      ASSERT_LE(maxAbsDiff(back, w), 1e-9) << "slot " << slot << " uv " << uv.u << "," << uv.v << " -> slot "
                                           << r->slot << " uv " << r->uv.u << "," << r->uv.v;
      ASSERT_EQ(m().cellOfSlot(r->slot, d(), n), m().cellOfSlot(slot, d(), n))
          << "uv " << uv.u << "," << uv.v;
      if (r->slot == slot && jacobianArea(m(), slot, uv, d(), n) >= 1e-3) {
        ++compared;
        ASSERT_NEAR(r->uv.u, uv.u, 1e-7) << "slot " << slot << " uv " << uv.u << "," << uv.v;
        ASSERT_NEAR(r->uv.v, uv.v, 1e-7) << "slot " << slot << " uv " << uv.u << "," << uv.v;
      }
    }
  }
  if (inverted == 0) GTEST_SKIP() << m().name() << " has no inverse map";
  EXPECT_GT(compared, inverted / 2) << "too few well-conditioned round trips";
}

// map(invert(w)) = w for random directions of the domain (not only images of map()).
TEST_P(MethodTest, MapOfInverseIsIdentity) {
  sph::test::samplers::Rng rng(17);
  int inverted = 0;
  for (int n : sph::test::samplers::setSizes()) {
    for (int k = 0; k < 5000; ++k) {
      const Vec3 w = rng.direction(d());
      const auto r = m().invert(w, d(), n);
      if (!r) continue;
      ++inverted;
      ASSERT_TRUE(r->uv.u >= 0 && r->uv.u <= 1 && r->uv.v >= 0 && r->uv.v <= 1);
      const Vec3 back = m().map(r->slot, r->uv, d(), n);
      ASSERT_LE(maxAbsDiff(back, w), 1e-9) << "w " << w.x << "," << w.y << "," << w.z << " n " << n;
    }
  }
  if (inverted == 0) GTEST_SKIP() << m().name() << " has no inverse map";
}

// The paper's experiment: same seed, same points; another seed, other points; invalid sizes
// are refused with a message that states the valid sizes.
TEST_P(MethodTest, PointSetsAreDeterministicAndCheckTheirSize) {
  const int n = 96;
  const auto a = sph::generatePoints(m().name(), "pcg32", n, 5, d());
  const auto b = sph::generatePoints(m().name(), "pcg32", n, 5, d());
  const auto c = sph::generatePoints(m().name(), "pcg32", n, 6, d());
  ASSERT_EQ(a.size(), size_t(n));
  int same = 0, differ = 0;
  for (int i = 0; i < n; ++i) {
    same += maxAbsDiff(a[size_t(i)], b[size_t(i)]) == 0;
    differ += maxAbsDiff(a[size_t(i)], c[size_t(i)]) > 1e-6;
  }
  EXPECT_EQ(same, n);
  EXPECT_GT(differ, n / 2);

  for (int bad : {0, -1, -96}) {
    try {
      sph::generatePoints(m().name(), "pcg32", bad, 5, d());
      ADD_FAILURE() << "N = " << bad << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(m().validSizes(d())), std::string::npos) << e.what();
    }
  }
  // The smallest size that is not a full set, if the method has one.
  for (int k = 1; k <= 200; ++k) {
    if (m().fullSet(d(), k)) continue;
    try {
      sph::generatePoints(m().name(), "pcg32", k, 5, d());
      ADD_FAILURE() << "N = " << k << " accepted though not a full set";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(m().validSizes(d())), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(std::to_string(k)), std::string::npos) << e.what();
    }
    break;
  }
}

INSTANTIATE_TEST_SUITE_P(AllMethods, MethodTest, ::testing::ValuesIn(sph::test::samplers::allMethodDomains()), paramName);

TEST(Registry, UnknownMethodListsValidNames) {
  try {
    sph::findMethod("tri-sepp");
    FAIL() << "unknown method accepted";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("tri-sepp"), std::string::npos) << msg;
    for (const std::string& name : sph::methodNames()) EXPECT_NE(msg.find(name), std::string::npos) << msg;
  }
}

TEST(Registry, UnknownGeneratorListsValidNames) {
  for (auto call : {+[] { sph::findGenerator("mersenne"); }, +[] { sph::makeGenerator("mersenne", 1, 2); },
                    +[] { sph::generatePoints("uniform", "mersenne", 96, 1, Domain::Sphere); }}) {
    try {
      call();
      ADD_FAILURE() << "unknown generator accepted";
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      for (const std::string& name : sph::generatorNames()) EXPECT_NE(msg.find(name), std::string::npos) << msg;
    }
  }
}

TEST(Registry, UnknownDomainAndFillAreRefused) {
  EXPECT_THROW(sph::parseDomain("hemi"), std::invalid_argument);
  EXPECT_THROW(sph::parseFill("mirror"), std::invalid_argument);
  EXPECT_EQ(sph::parseDomain("hemisphere"), Domain::Hemisphere);
}

TEST(Registry, NamesAreUniqueAndPaperListsResolve) {
  const auto names = sph::methodNames();
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  const auto gens = sph::generatorNames();
  EXPECT_EQ(std::set<std::string>(gens.begin(), gens.end()).size(), gens.size());
  for (const auto& n : sph::paperMethodNames()) EXPECT_NO_THROW(sph::findMethod(n));
  for (const auto& n : sph::paperGeneratorNames()) EXPECT_NO_THROW(sph::findGenerator(n));
  EXPECT_EQ(sph::paperMethodNames().size(), 6u);
  EXPECT_EQ(sph::paperGeneratorNames().size(), 4u);
}

TEST(Registry, BadSlotIsAnErrorNotUndefinedBehaviour) {
  // The separation methods index tables by slot; an out-of-range slot must throw.
  const Method& m = sph::findMethod("tri-sep");
  EXPECT_THROW(m.map(48, {0.5, 0.5}, Domain::Sphere, 96), std::out_of_range);
  EXPECT_THROW(m.map(-1, {0.5, 0.5}, Domain::Sphere, 96), std::out_of_range);
}

}  // namespace
}  // namespace sph::test::samplers
