#include "samplers/path_sampler.h"

#include <array>
#include <bit>
#include <stdexcept>

#include "samplers/hash.h"
#include "samplers/owen.h"

namespace sph {
namespace {

constexpr uint64_t kGolden = 0x9e3779b97f4a7c15ull;

// The renderer's historical hash dimensions within one bounce (independent kind).
enum HashDim : uint32_t {
  kHashLobe = 0, kHashBsdfU, kHashBsdfV, kHashLight, kHashLightU, kHashLightV, kHashRR, kHashFresnel,
  kHashCameraU, kHashCameraV,
};
constexpr uint32_t kHash1[kPathDims1] = {kHashLight, kHashLobe, kHashRR, kHashFresnel};
constexpr uint32_t kHash2[kPathDims2][2] = {{kHashLightU, kHashLightV}, {kHashBsdfU, kHashBsdfV}};

// Second Sobol' dimension (primitive polynomial x + 1): direction numbers v_0 = 2^31,
// v_k = v_{k-1} ^ (v_{k-1} >> 1). The first is the van der Corput sequence, reverseBits(i).
uint32_t sobolDim1(uint32_t index) {
  uint32_t result = 0, v = 0x80000000u;
  for (; index; index >>= 1, v ^= v >> 1)
    if (index & 1) result ^= v;
  return result;
}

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

void PathSampler::startPixelSample(int x, int y, uint32_t index) {
  if (x < 0 || x >= width_ || y < 0 || y >= height_ || index >= uint32_t(spp_))
    throw std::out_of_range("path sampler: sample " + std::to_string(index) + " of pixel (" + std::to_string(x) +
                            ", " + std::to_string(y) + ") outside the " + std::to_string(width_) + "x" +
                            std::to_string(height_) + " image at " + std::to_string(spp_) + " spp");
  if (x != x_ || y != y_) {
    x_ = x, y_ = y;
    const uint64_t pixel = uint64_t(y) * uint64_t(width_) + uint64_t(x);
    // independent: the historical per-pixel key; sobol-owen: a separate key for the scrambles.
    pixelKey_ = kind_ == PathSamplerKind::SobolOwen ? hashWords({seed_, pixel, 0x50b0e11ull}) : hashWords({seed_, pixel});
  }
  index_ = index;
  cachedBounce_ = -2;
  if (kind_ == PathSamplerKind::Independent) sampleKey_ = mix64(pixelKey_ + uint64_t(index) * kGolden);
  if (kind_ == PathSamplerKind::ZSobol) morton_ = (morton2(uint32_t(x), uint32_t(y)) << log2Spp_) | index;
}

void PathSampler::checkBounce(int bounce) const {
  if (bounce < 0 || bounce > kMaxBounce)
    throw std::out_of_range("path sampler: bounce " + std::to_string(bounce) + " outside 0.." +
                            std::to_string(kMaxBounce));
}

// ---- independent -------------------------------------------------------------------------------
// Bounce key mix64(sample key ^ bounce * c) with the camera at bounce -1, then one splitmix64 step
// per dimension: the streams the renderer has always used (so images stay bit for bit).
uint64_t PathSampler::bounceKey(int bounce) {
  if (bounce != cachedBounce_) {
    cachedBounce_ = bounce;
    cachedBounceKey_ = mix64(sampleKey_ ^ (uint64_t(int64_t(bounce)) * 0xd1b54a32d192ed03ull));
  }
  return cachedBounceKey_;
}
uint64_t PathSampler::hashBits(int bounce, uint32_t hashDim) {
  return mix64(bounceKey(bounce) + uint64_t(hashDim) * kGolden);
}
float PathSampler::hashFloat(int bounce, uint32_t hashDim) {
  return float(hashBits(bounce, hashDim) >> 40) * 0x1.0p-24f;
}

// ---- sobol-owen and zsobol ---------------------------------------------------------------------
// The global Sobol' index of the current sample in dimension `id` (zsobol), digit by digit from
// the top: each base-4 digit goes through the permutation that a hash of (all higher digits, id)
// selects, so a digit's permutation is shared by exactly the samples that agree above it. That
// keeps every aligned block of indices an aligned block: the pixel prefix stays a pixel prefix.
uint64_t PathSampler::zIndex(uint32_t id) const {
  const uint64_t dimKey = mix64(seed_ ^ mix64(uint64_t(id) + 0x2d50b01ull));
  const bool oddBits = (log2Spp_ & 1) != 0;
  const int digits = log2Res_ + (log2Spp_ + 1) / 2;
  uint64_t out = 0;
  for (int i = digits - 1; i >= (oddBits ? 1 : 0); --i) {
    const int shift = 2 * i - (oddBits ? 1 : 0);
    const uint64_t digit = (morton_ >> shift) & 3;
    const uint64_t higher = morton_ >> (shift + 2);
    const uint32_t p = uint32_t((mix64(higher ^ dimKey) >> 32) % 24);
    out |= uint64_t((kPermutations[p] >> (2 * digit)) & 3) << shift;
  }
  if (oddBits) out |= (morton_ & 1) ^ (mix64((morton_ >> 1) ^ dimKey ^ 0x0dd) & 1);
  return out;
}

uint32_t PathSampler::sample1D(uint32_t id) {
  if (kind_ == PathSamplerKind::SobolOwen) {
    const uint64_t h = mix64(pixelKey_ + uint64_t(id) * kGolden);
    const uint32_t i = owenScramble(index_, uint32_t(h));
    return owenScramble(reverseBits(i), uint32_t(h >> 32));
  }
  const uint64_t z = zIndex(id);
  // Index bits above 32 do not reach a 32-bit fraction of the first two Sobol' dimensions; they
  // select the scramble instead, so blocks beyond 2^32 do not repeat the first ones.
  const uint64_t h = mix64(seed_ ^ mix64((uint64_t(id) << 32) ^ (z >> 32) ^ 0x1d5eedull));
  return owenScramble(reverseBits(uint32_t(z)), uint32_t(h));
}

PathSampler::Bits2 PathSampler::sample2D(uint32_t id) {
  uint32_t i;
  uint64_t h1;
  if (kind_ == PathSamplerKind::SobolOwen) {
    h1 = mix64(pixelKey_ + uint64_t(id) * kGolden);
    i = owenScramble(index_, uint32_t(h1 >> 32));
  } else {
    const uint64_t z = zIndex(id);
    h1 = mix64(seed_ ^ mix64((uint64_t(id) << 32) ^ (z >> 32) ^ 0x2d5eedull));
    i = uint32_t(z);
  }
  const uint64_t h2 = mix64(h1);
  return {owenScramble(reverseBits(i), uint32_t(h1)), owenScramble(sobolDim1(i), uint32_t(h2)),
          mix64(h2 ^ i)};
}

// ---- public ------------------------------------------------------------------------------------
Float2 PathSampler::getPixel2D() {
  if (kind_ == PathSamplerKind::Independent) return {hashFloat(-1, kHashCameraU), hashFloat(-1, kHashCameraV)};
  const Bits2 b = sample2D(0);
  return {toFloat24(b.x), toFloat24(b.y)};
}

float PathSampler::get1D(int bounce, PathDim1 d) {
  checkBounce(bounce);
  if (kind_ == PathSamplerKind::Independent) return hashFloat(bounce, kHash1[int(d)]);
  return toFloat24(sample1D(id1(bounce, d)));
}

Float2 PathSampler::get2D(int bounce, PathDim2 d) {
  checkBounce(bounce);
  if (kind_ == PathSamplerKind::Independent)
    return {hashFloat(bounce, kHash2[int(d)][0]), hashFloat(bounce, kHash2[int(d)][1])};
  const Bits2 b = sample2D(id2(bounce, d));
  return {toFloat24(b.x), toFloat24(b.y)};
}

Point2 PathSampler::get2DPrecise(int bounce, PathDim2 d) {
  checkBounce(bounce);
  if (kind_ == PathSamplerKind::Independent)
    return {toUnit53(hashBits(bounce, kHash2[int(d)][0])), toUnit53(hashBits(bounce, kHash2[int(d)][1]))};
  const Bits2 b = sample2D(id2(bounce, d));
  return {fractionWithLowBits(b.x, b.low), fractionWithLowBits(b.y, b.low >> 21)};
}

}  // namespace sph
