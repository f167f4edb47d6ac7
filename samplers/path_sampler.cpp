#include "samplers/path_sampler.h"

#include <array>
#include <bit>
#include <stdexcept>

#include "samplers/hash.h"
#include "samplers/owen.h"

namespace sph {
namespace {

// 32-bit fraction -> float in [0, 1) with its top 24 bits (exact, never 1).
inline float toFloat24(uint32_t x) { return float(x >> 8) * 0x1p-24f; }

// Interleaves the bits of x (even positions) and y (odd positions), 16 bits each.
uint64_t morton2(uint32_t x, uint32_t y) {
  auto spread = [](uint64_t v) {
    v &= 0xFFFF;
    v = (v | (v << 8)) & 0x00FF00FFull;
    v = (v | (v << 4)) & 0x0F0F0F0Full;
    v = (v | (v << 2)) & 0x33333333ull;
    v = (v | (v << 1)) & 0x55555555ull;
    return v;
  };
  return spread(x) | (spread(y) << 1);
}

// The 24 permutations of {0, 1, 2, 3}, packed 2 bits per image (digit d maps to bits 2d..2d+1).
constexpr std::array<uint8_t, 24> makePermutations() {
  std::array<uint8_t, 24> out{};
  int n = 0;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      for (int c = 0; c < 4; ++c) {
        const int d = 6 - a - b - c;
        if (a == b || a == c || b == c || d < 0 || d > 3 || d == a || d == b || d == c) continue;
        out[size_t(n++)] = uint8_t(a | (b << 2) | (c << 4) | (d << 6));
      }
  return out;
}
constexpr std::array<uint8_t, 24> kPermutations = makePermutations();
static_assert(kPermutations[23] == uint8_t(3 | (2 << 2) | (1 << 4) | (0 << 6)));

int ceilLog2(uint64_t n) { return n <= 1 ? 0 : 64 - std::countl_zero(n - 1); }

}  // namespace

std::string_view toString(PathSamplerKind k) {
  switch (k) {
    case PathSamplerKind::Independent: return "independent";
    case PathSamplerKind::SobolOwen: return "sobol-owen";
    case PathSamplerKind::ZSobol: return "zsobol";
  }
  return "?";
}

std::vector<std::string> pathSamplerNames() { return {"independent", "sobol-owen", "zsobol"}; }

PathSamplerKind parsePathSamplerKind(std::string_view s) {
  for (PathSamplerKind k : {PathSamplerKind::Independent, PathSamplerKind::SobolOwen, PathSamplerKind::ZSobol})
    if (s == toString(k)) return k;
  throw std::invalid_argument("unknown path sampler '" + std::string(s) +
                              "' (valid: independent, sobol-owen, zsobol)");
}

PathSampler::PathSampler(PathSamplerKind kind, uint64_t seed, int width, int height, int spp)
    : kind_(kind), seed_(seed), width_(width), height_(height), spp_(spp) {
  if (width < 1 || width > 32768 || height < 1 || height > 32768)
    throw std::invalid_argument("path sampler: image size " + std::to_string(width) + "x" + std::to_string(height) +
                                " outside 1..32768");
  if (spp < 1 || spp > (1 << 30))
    throw std::invalid_argument("path sampler: spp " + std::to_string(spp) + " outside 1..2^30");
  log2Spp_ = ceilLog2(uint64_t(spp));
  log2Res_ = ceilLog2(uint64_t(std::max(width, height)));
}

void PathSampler::throwOutsideImage(int x, int y, uint32_t index) const {
  throw std::out_of_range("path sampler: sample " + std::to_string(index) + " of pixel (" + std::to_string(x) + ", " +
                          std::to_string(y) + ") outside the " + std::to_string(width_) + "x" +
                          std::to_string(height_) + " image at " + std::to_string(spp_) + " spp");
}

void PathSampler::startPixel(int x, int y) {
  x_ = x, y_ = y;
  if (++stamp_ == 0) {  // generation counter wrapped: forget every cached dimension
    for (DimState& st : dims_) st.stamp = 0;
    stamp_ = 1;
  }
  const uint64_t pixel = uint64_t(y) * uint64_t(width_) + uint64_t(x);
  // independent: the per-pixel key hashWords(seed, pixel); sobol-owen: a separate key for the scrambles.
  pixelKey_ = kind_ == PathSamplerKind::SobolOwen ? hashWords({seed_, pixel, 0x50b0e11ull}) : hashWords({seed_, pixel});
}

void PathSampler::startSobolSample() {
  reversedIndex_ = reverseBits(index_);
  if (kind_ == PathSamplerKind::ZSobol) morton_ = (morton2(uint32_t(x_), uint32_t(y_)) << log2Spp_) | index_;
}

void PathSampler::throwBadBounce(int bounce) const {
  if (x_ < 0) throw std::logic_error("path sampler: no pixel sample started");
  throw std::out_of_range("path sampler: bounce " + std::to_string(bounce) + " outside 0.." +
                          std::to_string(kMaxBounce));
}

// ---- sobol-owen and zsobol ---------------------------------------------------------------------
// Owen scrambling of a fraction X is laineKarras on its digit-reversed form X~ (owen.h). The
// van der Corput value of index j has X~ = j, and the second Sobol' dimension has
// X~ = kReversedSobolDim1(j), so a scrambled point of index j is
//   x = reverseBits(laineKarras(j, sX)),  y = reverseBits(laineKarras(kReversedSobolDim1(j), sY)).
// sobol-owen shuffles the sample index first: j = owenScramble(i, sIndex)
// = reverseBits(laineKarras(reverseBits(i), sIndex)) (Burley 2020, sec. 4: nested uniform
// scrambling of the index keeps every aligned block of 2^k indices an aligned block, so the first
// 2^k samples stay a (0,k,2)-net).
const PathSampler::DimState& PathSampler::dimState(uint32_t id) {
  if (id >= dims_.size()) dims_.resize(std::max<size_t>(id + 1, 2 * dims_.size()));
  DimState& st = dims_[id];
  if (st.stamp == stamp_) return st;
  st.stamp = stamp_;
  uint64_t h;
  if (kind_ == PathSamplerKind::SobolOwen) {
    h = mix64(pixelKey_ + uint64_t(id) * kGolden);
  } else {
    st.permKey = mix64(seed_ ^ mix64(uint64_t(id) + 0x2d50b01ull));
    const int firstPixelDigit = (log2Spp_ + 1) / 2;
    st.prefix = zDigits(id, firstPixelDigit, log2Res_ + firstPixelDigit);
    // Index bits above 32 do not reach a 32-bit fraction of the first two Sobol' dimensions; they
    // select the scramble instead, so blocks beyond 2^32 do not repeat the first ones. (They are
    // pixel digits: a pixel's sample digits are its lowest log2 spp <= 30 bits.)
    h = mix64(seed_ ^ mix64((uint64_t(id) << 32) ^ (st.prefix >> 32) ^ 0x1d5eedull));
  }
  const uint64_t h2 = mix64(h);
  st.sIndex = uint32_t(h >> 32), st.sX = uint32_t(h), st.sY = uint32_t(h2), st.lowKey = h2;
  return st;
}

// zsobol: the global index of the current sample for dimension id, digit by digit from the top:
// each base-4 digit goes through the permutation of {0,1,2,3} that a hash of (all higher digits,
// the digit's position, the dimension) selects, so a digit's permutation is shared by exactly the
// samples that agree above it. That keeps every aligned block of indices an aligned block: a
// pixel's samples stay a block, and the whole image maps onto the first indices one to one.
// Digits lowDigit..highDigit-1; with log2 spp odd, digit 0 is the base-2 lowest bit.
uint64_t PathSampler::zDigits(uint32_t id, int lowDigit, int highDigit) const {
  const uint64_t key = dims_[id].permKey;
  const int odd = log2Spp_ & 1;
  uint64_t out = 0;
  for (int i = highDigit - 1; i >= lowDigit; --i) {
    if (odd && i == 0) {
      out |= (morton_ & 1) ^ (mix64(((morton_ >> 1) << 6) ^ key ^ 0x3f) & 1);
      break;
    }
    const int shift = 2 * i - odd;
    const uint64_t digit = (morton_ >> shift) & 3;
    const uint64_t higher = morton_ >> (shift + 2);
    const uint32_t p = uint32_t((mix64(((higher << 6) | uint64_t(shift)) ^ key) >> 32) % 24);
    out |= uint64_t((kPermutations[p] >> (2 * digit)) & 3) << shift;
  }
  return out;
}

uint32_t PathSampler::sobolIndex(uint32_t id, const DimState& st) const {
  if (kind_ == PathSamplerKind::SobolOwen) return reverseBits(laineKarras(reversedIndex_, st.sIndex));
  return uint32_t(st.prefix | zDigits(id, 0, (log2Spp_ + 1) / 2));
}

uint32_t PathSampler::sample1D(uint32_t id) {
  const DimState& st = dimState(id);
  return reverseBits(laineKarras(sobolIndex(id, st), st.sX));
}

void PathSampler::sample2D(uint32_t id, uint32_t& x, uint32_t& y, uint64_t* low) {
  const DimState& st = dimState(id);
  const uint32_t j = sobolIndex(id, st);
  x = reverseBits(laineKarras(j, st.sX));
  y = reverseBits(laineKarras(kReversedSobolDim1(j), st.sY));
  if (low) *low = mix64(st.lowKey ^ j);
}

// ---- public ------------------------------------------------------------------------------------
Float2 PathSampler::sobolPixel2D() {
  uint32_t x, y;
  sample2D(0, x, y, nullptr);
  return {toFloat24(x), toFloat24(y)};
}

float PathSampler::sobol1D(int bounce, PathDim1 d) { return toFloat24(sample1D(id1(bounce, d))); }

Float2 PathSampler::sobol2D(int bounce, PathDim2 d) {
  uint32_t x, y;
  sample2D(id2(bounce, d), x, y, nullptr);
  return {toFloat24(x), toFloat24(y)};
}

Point2 PathSampler::get2DPrecise(int bounce, PathDim2 d) {
  checkBounce(bounce);
  if (kind_ == PathSamplerKind::Independent)
    return {toUnit53(hashBits(bounce, kHash2[int(d)][0])), toUnit53(hashBits(bounce, kHash2[int(d)][1]))};
  uint32_t x, y;
  uint64_t low;
  sample2D(id2(bounce, d), x, y, &low);
  return {fractionWithLowBits(x, low), fractionWithLowBits(y, low >> 21)};
}

}  // namespace sph
