// The paper's uniform separation methods (tri-sep, quad-sep, combined-sep) and their exact
// equal-area variants. One (u, v) point per sample, dealt over the cells' slots.
#include <algorithm>
#include <cmath>
#include <string>

#include "samplers/cube_cells.h"
#include "samplers/method.h"

namespace sph {
namespace {
using cube::Cell;
using cube::CellMap;
using cube::Shape;

enum class Family { Triangles, Quadrangles, Combined };

class Separation final : public Method {
 public:
  Separation(std::string_view name, std::string_view summary, Family f, CellMap m, bool areaProportional)
      : name_(name), summary_(summary), family_(f), map_(m) {
    for (Domain d : {Domain::Sphere, Domain::Hemisphere}) {
      Layout& l = layout(d);
      l.cells = f == Family::Triangles     ? cube::triangles(d)
                : f == Family::Quadrangles ? cube::quadrangles(d)
                                           : cube::combined(d, areaProportional);
      for (int c = 0; c < int(l.cells.size()); ++c)
        for (int k = 0; k < l.cells[c].slots; ++k) l.slotCell.push_back(c);
      // Slot weight of a cell shape (all cells of one shape get the same number of slots).
      for (const Cell& c : l.cells) l.shapeSlots[int(c.shape)] = c.slots;
    }
  }
  std::string_view name() const override { return name_; }
  std::string_view summary() const override { return summary_; }
  int slots(Domain d, int) const override { return int(layout(d).slotCell.size()); }
  int cells(Domain d, int) const override { return int(layout(d).cells.size()); }
  int cellOfSlot(int slot, Domain d, int) const override { return layout(d).slotCell.at(slot); }
  bool inCell(int cell, Vec3 w, Domain d, int) const override {
    const Cell& c = layout(d).cells.at(cell);
    return cube::inCanonical(c.shape, cube::toCanonical(c, w));
  }
  Vec3 map(int slot, Point2 uv, Domain d, int) const override {
    const Cell& c = layout(d).cells[size_t(layout(d).slotCell.at(size_t(slot)))];  // at(): a bad slot throws, never UB
    return cube::toWorld(c, cube::mapCanonical(c.shape, map_, uv));
  }
  double pdf(Vec3 w, Domain d) const override {
    if (d == Domain::Hemisphere && w.z < 0) return 0;
    const Layout& l = layout(d);
    // The containing cell follows from the ordering of |x|, |y|, |z| (no search on the hot path).
    const double a[3] = {std::fabs(w.x), std::fabs(w.y), std::fabs(w.z)};
    const int face = a[0] >= a[1] ? (a[0] >= a[2] ? 0 : 2) : (a[1] >= a[2] ? 1 : 2);
    const int lo = face == 0 ? 1 : 0, hi = face == 2 ? 1 : 2;
    const Shape shape = family_ == Family::Triangles     ? Shape::Triangle
                        : family_ == Family::Quadrangles ? Shape::Quadrangle
                        : face == 2                      ? Shape::Triangle
                                                         : Shape::Quadrangle;
    Vec3 q;
    if (shape == Shape::Triangle)
      q = {std::max(a[lo], a[hi]), std::min(a[lo], a[hi]), a[face]};
    else
      q = {a[face], a[lo], a[hi]};
    const double weight = double(l.shapeSlots[int(shape)]) / double(l.slotCell.size());
    return weight * cube::densityCanonical(shape, map_, q);
  }
  std::optional<SlotUv> invert(Vec3 w, Domain d, int) const override {
    const Layout& l = layout(d);
    const int c = cube::locate(l.cells, w);
    if (c < 0) return std::nullopt;
    const Cell& cell = l.cells[c];
    const int slot = int(std::find(l.slotCell.begin(), l.slotCell.end(), c) - l.slotCell.begin());
    return SlotUv{slot, cube::invertCanonical(cell.shape, map_, cube::toCanonical(cell, w))};
  }
  bool uniform() const override {
    // The equal-count combined allocation over-weights triangles even with equal-area cell maps;
    // only the area-proportional families are uniform.
    return map_ == CellMap::EqualArea;
  }
  std::string validSizes(Domain d) const override {
    const std::string k = std::to_string(slots(d, 1));
    return "N a positive multiple of " + k + " (the " + k + " slots of " + std::string(name_) + " on the " +
           std::string(toString(d)) + ")";
  }

 private:
  struct Layout {
    std::vector<Cell> cells;
    std::vector<int> slotCell;
    int shapeSlots[2] = {1, 1};
  };
  const Layout& layout(Domain d) const { return d == Domain::Sphere ? sphere_ : hemi_; }
  Layout& layout(Domain d) { return d == Domain::Sphere ? sphere_ : hemi_; }

  std::string_view name_, summary_;
  Family family_;
  CellMap map_;
  Layout sphere_, hemi_;
};
}  // namespace

const Method& method_tri_sep() {
  static const Separation m("tri-sep",
                            "uniform triangle separation (paper): 48 (24 on the hemisphere) spherical triangles, "
                            "phi0 = u pi/4, theta = atan(v / cos phi0); not equal-area",
                            Family::Triangles, CellMap::Paper, false);
  return m;
}
const Method& method_quad_sep() {
  static const Separation m("quad-sep",
                            "uniform quadrangle separation (paper, consistent reading): 24 (12) spherical "
                            "quadrangles, theta = arccot(v cos phi0); the printed arccot(v / cos phi0) leaves "
                            "the cell; not equal-area",
                            Family::Quadrangles, CellMap::Paper, false);
  return m;
}
const Method& method_combined_sep() {
  static const Separation m("combined-sep",
                            "combined uniform separation (paper maps), area-proportional: 16 triangles on the "
                            "z faces (1 slot each) + 16 side quadrangles (2 slots each), 48 slots (24)",
                            Family::Combined, CellMap::Paper, true);
  return m;
}
const Method& method_combined_sep_equal() {
  static const Separation m("combined-sep-equal",
                            "combined uniform separation (paper maps), equal count per cell as the paper likely "
                            "did: 32 (16) slots; triangles get twice their share of the sphere",
                            Family::Combined, CellMap::Paper, false);
  return m;
}
const Method& method_tri_sep_ea() {
  static const Separation m("tri-sep-ea",
                            "triangle separation with an exact equal-area map of each cell (closed-form "
                            "Arvo-1995-type inversion): uniform",
                            Family::Triangles, CellMap::EqualArea, false);
  return m;
}
const Method& method_quad_sep_ea() {
  static const Separation m("quad-sep-ea",
                            "quadrangle separation with an exact equal-area map of each cell (closed-form "
                            "spherical-rectangle inversion, Urena et al. 2013): uniform",
                            Family::Quadrangles, CellMap::EqualArea, false);
  return m;
}
const Method& method_combined_sep_ea() {
  static const Separation m("combined-sep-ea",
                            "combined separation, area-proportional slots, exact equal-area cell maps: uniform",
                            Family::Combined, CellMap::EqualArea, true);
  return m;
}

}  // namespace sph
