// The material rules shared by the scene readers.
#include "renderer/readers/material_rules.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "renderer/readers/text_input.h"

namespace sph::render::readers {

namespace {
const Material& defaults() {
  static const Material m;
  return m;
}
// Built by appending: GCC 12 warns (-Wrestrict, a false positive) on "[" + std::string + ...
std::string range(float lo, float hi) {
  std::string r(1, '[');
  r.append(fmtNum(lo)).append(", ").append(fmtNum(hi)).append("]");
  return r;
}
}  // namespace

std::string energyKeys() {
  std::string out;
  std::set<std::string_view> seen;
  forEachParam(defaults(), [&](const ParamInfo& info, const Param<V3>*, const Param<float>*) {
    if (info.energy && seen.insert(info.key).second) out.append(out.empty() ? "" : "+").append(info.key);
  });
  return out;
}

const std::vector<ParamKey>& paramKeys() {
  static const std::vector<ParamKey> keys = [] {
    std::vector<ParamKey> out;
    std::set<std::string_view> seen;
    // A key shared by several lobes reads in the union of their ranges; checkMaterial then holds
    // each present lobe to its own (the rough dielectric takes ior = 40, the smooth one does not).
    forEachParam(defaults(), [&](const ParamInfo& i, const Param<V3>*, const Param<float>*) {
      if (seen.insert(i.key).second) {
        out.push_back({i.key, i.what, i.colour, i.lo, i.hi});
        return;
      }
      for (ParamKey& k : out)
        if (std::string_view(k.key) == i.key) k.lo = std::min(k.lo, i.lo), k.hi = std::max(k.hi, i.hi);
    });
    return out;
  }();
  return keys;
}

std::string parameterTable() {
  std::string out = "| key | lobe | type | range | default | role | MTL | meaning |\n|---|---|---|---|---|---|---|---|\n";
  const auto lobes = lobeInfos();
  forEachParam(defaults(), [&](const ParamInfo& i, const Param<V3>*, const Param<float>*) {
    const char* role = i.role == ParamRole::Presence ? "gives the lobe" : i.role == ParamRole::Required ? "required" : "optional";
    std::string row = "| `";
    row.append(i.key).append("` | ").append(lobes[i.lobe].name).append(" | ").append(i.colour ? "colour" : "number");
    row.append(" | ").append(range(i.lo, i.hi)).append(" | ").append(i.role == ParamRole::Required ? "-" : fmtNum(i.def));
    row.append(" | ").append(role).append(" | ");
    row.append(i.mtlKey ? std::string("`") + i.mtlKey + "`" : std::string("-")).append(" | ").append(i.doc).append(" |\n");
    out += row;
  });
  return out;
}

namespace {

// The first presence key of lobe `lobe` ("" if it has none).
const char* presenceKey(size_t lobe) {
  const char* key = "";
  forEachParam(defaults(), [&](const ParamInfo& i, const Param<V3>*, const Param<float>*) {
    if (i.lobe == lobe && i.role == ParamRole::Presence && !*key) key = i.key;
  });
  return key;
}

}  // namespace

void checkRequests(const Material& m, const std::function<bool(std::string_view)>& given, const FieldFail& fail) {
  const auto lobes = lobeInfos();
  for (size_t i = 0; i < lobes.size(); ++i) {
    // Lobes requested by the same presence key are alternatives of one material (the smooth and
    // the rough conductor), not a combination.
    uint32_t same = 0;
    for (size_t k = 0; k < lobes.size(); ++k)
      if (std::string_view(presenceKey(k)) == presenceKey(i)) same |= 1u << k;
    if (!lobes[i].alone || !((m.requested >> i) & 1u) || (m.requested & ~same) == 0) continue;
    std::string others;
    std::set<std::string_view> listed;
    for (size_t k = 0; k < lobes.size(); ++k)
      if (!((same >> k) & 1u) && *presenceKey(k) && listed.insert(presenceKey(k)).second)
        others.append(others.empty() ? "" : "/").append(presenceKey(k));
    fail(presenceKey(i), std::string(lobes[i].description) + " ('" + presenceKey(i) + "') cannot be combined with " +
                             others + " lobes");
  }
  // Keys that request a lobe somewhere are never out of place.
  std::set<std::string_view> presence;
  forEachParam(m, [&](const ParamInfo& info, const Param<V3>*, const Param<float>*) {
    if (info.role == ParamRole::Presence) presence.insert(info.key);
  });
  forEachParam(m, [&](const ParamInfo& info, const Param<V3>*, const Param<float>*) {
    const bool requested = (m.requested >> info.lobe) & 1u;
    if (!requested || info.role != ParamRole::Required || given(info.key)) return;
    std::string msg(lobes[info.lobe].description);
    msg.append(" needs '").append(info.key).append("' (").append(info.what).append(" in ").append(range(info.lo, info.hi)).append(")");
    fail(presenceKey(info.lobe), msg);
  });
  std::set<std::string_view> placed;  // keys of requested lobes
  forEachParam(m, [&](const ParamInfo& info, const Param<V3>*, const Param<float>*) {
    if ((m.requested >> info.lobe) & 1u) placed.insert(info.key);
  });
  forEachParam(m, [&](const ParamInfo& info, const Param<V3>*, const Param<float>*) {
    if (!given(info.key) || presence.count(info.key) || placed.count(info.key)) return;
    std::string msg(1, '\'');
    msg.append(info.key).append("' applies only to ").append(lobes[info.lobe].description).append(" (set '");
    msg.append(presenceKey(info.lobe)).append("')");
    fail(info.key, msg);
  });
}

void checkMaterial(const Material& m, const FieldFail& fail) {
  V3 total(0.f);
  forEachParam(m, [&](const ParamInfo& info, const Param<V3>* colour, const Param<float>* scalar) {
    const bool present = (m.lobeSet >> info.lobe) & 1u;
    if (info.perMaterial && (colour ? colour->texture != nullptr : scalar->texture != nullptr))
      fail(info.key, std::string(info.what) + " is one value per material (the lobe is tabulated from it): a texture is not supported");
    if (colour) {
      const V3 v = colour->value;
      for (int c = 0; c < 3; ++c)
        if (!std::isfinite(v[c]) || v[c] < info.lo || v[c] > info.hi)
          fail(info.key, std::string(info.what) + " component " + fmtNum(v[c]) + " is out of range " + range(info.lo, info.hi));
      if (present && info.energy) total += v;
    } else if (present && !(scalar->value >= info.lo && scalar->value <= info.hi)) {
      fail(info.key, std::string(info.what) + " " + fmtNum(scalar->value) + " is out of range " + range(info.lo, info.hi));
    }
  });
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(m.emission[c]) || m.emission[c] < 0 || m.emission[c] > kMaxEmitted)
      fail("emission", "emission component " + fmtNum(m.emission[c]) + " is out of range " + range(0, kMaxEmitted));
  if (maxComp(total) > 1.0f + 1e-6f)
    fail("", "reflects/transmits more than it receives (" + energyKeys() + " = " + fmtNum(maxComp(total)) +
                 " > 1 in a channel)");
}

}  // namespace sph::render::readers
