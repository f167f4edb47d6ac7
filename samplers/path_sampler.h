// Path sampler: the random numbers of every dimension of a camera path (pixel jitter, and per
// bounce: light choice, point on the light, lobe choice, BSDF direction, Russian roulette,
// dielectric reflect/refract), in the spirit of pbrt-v4's Sampler (Get1D / Get2D / GetPixel2D).
//
// Use: one PathSampler per thread (copies are cheap; the object holds the current sample's
// state). startPixelSample(x, y, i) selects sample i of pixel (x, y); then getPixel2D(),
// get1D(bounce, dim) and get2D(bounce, dim) return that sample's numbers, in any order and as
// often as asked: each named dimension of each bounce is a pure function of
// (kind, seed, image size, spp, pixel, sample index, bounce, dimension), so results do not
// depend on call order, threads or tiles.
//
// Kinds:
//  * independent: counter-based hashes (splitmix64) of (seed, pixel, sample, bounce, dimension),
//    every number independent of all others. The golden images and the library's
//    default settings use it, so its streams are fixed bit for bit (tests/samplers).
//  * sobol-owen: every named dimension of every bounce is its own padded stream — 1-D: the
//    van der Corput sequence, 2-D: the Sobol' (0,2)-sequence — with the sample index shuffled by
//    a nested uniform (Owen) scramble of its bits and each coordinate Owen-scrambled, all seeds
//    hashed from (seed, pixel, bounce, dimension): Burley 2020, "Practical Hash-based Owen
//    Scrambling", JCGT 9(4), sec. 4-5. The index shuffle maps the first 2^k indices onto an
//    aligned block of 2^k Sobol' indices, so the first 2^k samples of a pixel form a (0,k,2)-net
//    in every 2-D pair (one point in each of the 2^k elementary intervals of every shape) and
//    are stratified in every 1-D dimension; distinct dimensions use independent shuffles, so
//    they are not correlated with each other.
//  * zsobol: Ahmed & Wonka 2020, "Screen-Space Blue-Noise Diffusion of Monte Carlo Sampling
//    Error via Hierarchical Ordering of Pixels" (SIGGRAPH Asia), as in pbrt-v4's ZSobolSampler:
//    sample i of pixel (x, y) takes global index (Morton(x, y) << ceil(log2 spp)) | i, whose
//    base-4 digits (a base-2 digit last when log2 spp is odd) are permuted by one of the 24
//    permutations of {0,1,2,3} chosen by a hash of the higher digits and the dimension; the
//    result indexes a Sobol' (0,2)-sequence Owen-scrambled per dimension (not per pixel). A
//    pixel's samples are again an aligned block of Sobol' indices (a (0,k,2)-net when spp = 2^k),
//    and neighbouring pixels take neighbouring blocks, which spreads their errors as blue noise.
//
// Every number is uniform on [0, 1) marginally for every kind, so any estimator that is unbiased
// with independent uniforms stays unbiased.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "samplers/hash.h"
#include "samplers/vec3.h"

namespace sph {

enum class PathSamplerKind : uint8_t { Independent, SobolOwen, ZSobol };
std::string_view toString(PathSamplerKind k);
// "independent" | "sobol-owen" | "zsobol"; throws std::invalid_argument listing the valid names.
PathSamplerKind parsePathSamplerKind(std::string_view s);
std::vector<std::string> pathSamplerNames();

// The named 1-D and 2-D dimensions of one bounce.
enum class PathDim1 : uint8_t { LightChoice, LobeChoice, RussianRoulette, Fresnel };
enum class PathDim2 : uint8_t { LightPoint, BsdfDirection };
inline constexpr int kPathDims1 = 4, kPathDims2 = 2;

struct Float2 {
  float u = 0, v = 0;
};

class PathSampler {
 public:
  // Bounces run from 0 to kMaxBounce (the renderer's depth limit is 1024).
  static constexpr int kMaxBounce = 4095;

  // width, height: the image (zsobol orders its pixels); spp: samples per pixel (zsobol sizes a
  // pixel's index block from it). Throws std::invalid_argument on sizes outside
  // 1..32768 (image) and 1..2^30 (spp).
  PathSampler(PathSamplerKind kind, uint64_t seed, int width, int height, int spp);

  PathSamplerKind kind() const { return kind_; }
  int width() const { return width_; }
  int height() const { return height_; }
  int spp() const { return spp_; }

  // Selects sample `index` (0 <= index < spp) of pixel (x, y) (0 <= x < width, 0 <= y < height).
  // Throws std::out_of_range otherwise.
  void startPixelSample(int x, int y, uint32_t index) {
    if (x < 0 || x >= width_ || y < 0 || y >= height_ || index >= uint32_t(spp_)) [[unlikely]]
      throwOutsideImage(x, y, index);
    if (x != x_ || y != y_) startPixel(x, y);
    index_ = index;
    cachedBounce_ = -2;
    if (kind_ == PathSamplerKind::Independent) sampleKey_ = mix64(pixelKey_ + uint64_t(index) * kGolden);
    else startSobolSample();
  }

  // Pixel jitter (the camera ray's offset inside the pixel).
  Float2 getPixel2D() {
    checkBounce(0);
    if (kind_ == PathSamplerKind::Independent) return {hashFloat(-1, kHashCameraU), hashFloat(-1, kHashCameraV)};
    return sobolPixel2D();
  }
  // Dimension `d` of bounce `bounce` (0 = the camera ray's hit), in [0, 1) with 24 bits: exact as
  // float, never rounds to 1.
  float get1D(int bounce, PathDim1 d) {
    checkBounce(bounce);
    if (kind_ == PathSamplerKind::Independent) return hashFloat(bounce, kHash1[int(d)]);
    return sobol1D(bounce, d);
  }
  Float2 get2D(int bounce, PathDim2 d) {
    checkBounce(bounce);
    if (kind_ == PathSamplerKind::Independent)
      return {hashFloat(bounce, kHash2[int(d)][0]), hashFloat(bounce, kHash2[int(d)][1])};
    return sobol2D(bounce, d);
  }
  // The same 2-D point as get2D at double precision (its 24-bit truncation is get2D's value), for
  // the sphere maps, which work in double.
  Point2 get2DPrecise(int bounce, PathDim2 d);

 private:
  // Dimension id: 0 for the pixel, then kIdsPerBounce per bounce.
  static constexpr int kIdsPerBounce = kPathDims1 + kPathDims2;
  static uint32_t id1(int bounce, PathDim1 d) { return 1 + uint32_t(bounce) * kIdsPerBounce + uint32_t(d); }
  static uint32_t id2(int bounce, PathDim2 d) {
    return 1 + uint32_t(bounce) * kIdsPerBounce + kPathDims1 + uint32_t(d);
  }
  // The independent kind is inline: the path loop asks for several numbers per bounce, and a call
  // per number costs as much as the hash itself.
  void checkBounce(int bounce) const {  // and that a sample has been started
    if (x_ < 0 || uint32_t(bounce) > uint32_t(kMaxBounce)) [[unlikely]] throwBadBounce(bounce);
  }
  [[noreturn]] void throwBadBounce(int bounce) const;
  [[noreturn]] void throwOutsideImage(int x, int y, uint32_t index) const;
  void startPixel(int x, int y);  // a new pixel: its keys and a fresh dimension generation
  void startSobolSample();        // sobol-owen / zsobol: the current sample's index forms
  Float2 sobolPixel2D();
  float sobol1D(int bounce, PathDim1 d);
  Float2 sobol2D(int bounce, PathDim2 d);

  // independent: the hash of (bounce key, hash dimension). Bounce key mix64(sample key ^ bounce * c)
  // with the camera at bounce -1, then one splitmix64 step per dimension; the golden images fix
  // these streams bit for bit.
  static constexpr uint64_t kGolden = 0x9e3779b97f4a7c15ull;
  enum HashDim : uint32_t {
    kHashLobe = 0, kHashBsdfU, kHashBsdfV, kHashLight, kHashLightU, kHashLightV, kHashRR, kHashFresnel,
    kHashCameraU, kHashCameraV,
  };
  static constexpr uint32_t kHash1[kPathDims1] = {kHashLight, kHashLobe, kHashRR, kHashFresnel};
  static constexpr uint32_t kHash2[kPathDims2][2] = {{kHashLightU, kHashLightV}, {kHashBsdfU, kHashBsdfV}};
  uint64_t bounceKey(int bounce) {
    if (bounce != cachedBounce_) {
      cachedBounce_ = bounce;
      cachedBounceKey_ = mix64(sampleKey_ ^ (uint64_t(int64_t(bounce)) * 0xd1b54a32d192ed03ull));
    }
    return cachedBounceKey_;
  }
  uint64_t hashBits(int bounce, uint32_t hashDim) { return mix64(bounceKey(bounce) + uint64_t(hashDim) * kGolden); }
  float hashFloat(int bounce, uint32_t hashDim) { return float(hashBits(bounce, hashDim) >> 40) * 0x1.0p-24f; }

  // sobol-owen / zsobol. What a dimension needs that does not change within a pixel: its scramble
  // seeds and, for zsobol, the permuted pixel digits of its index. Made on first use in a pixel.
  struct DimState {
    uint32_t stamp = 0;      // pixel generation it was made for
    uint32_t sIndex = 0;     // sobol-owen: the index shuffle
    uint32_t sX = 0, sY = 0;  // the Owen scrambles of the two coordinates
    uint64_t lowKey = 0;     // hash key of the bits below 2^-32 (precise values)
    uint64_t prefix = 0;     // zsobol: permuted digits above the sample digits
    uint64_t permKey = 0;    // zsobol: key of the digit permutations
  };
  const DimState& dimState(uint32_t id);
  // The dimension's Sobol' index of the current sample, in digit-reversed form for sobol-owen
  // (see the .cpp); plain for zsobol.
  uint32_t sobolIndex(uint32_t id, const DimState& st) const;
  uint32_t sample1D(uint32_t id);
  void sample2D(uint32_t id, uint32_t& x, uint32_t& y, uint64_t* low);
  // zsobol: permuted digits of the current global index from digit `lowDigit` up to `highDigit`.
  uint64_t zDigits(uint32_t id, int lowDigit, int highDigit) const;

  PathSamplerKind kind_;
  uint64_t seed_;
  int width_, height_, spp_;
  int log2Spp_ = 0, log2Res_ = 0;  // zsobol

  // Current sample.
  int x_ = -1, y_ = -1;
  uint32_t index_ = 0;
  uint32_t reversedIndex_ = 0;  // sobol-owen: reverseBits(index)
  uint64_t pixelKey_ = 0;   // independent: hashWords({seed, pixel}); sobol-owen: the pixel's scramble key
  uint64_t sampleKey_ = 0;  // independent
  int cachedBounce_ = -2;   // independent: the bounce whose key is cached
  uint64_t cachedBounceKey_ = 0;
  uint64_t morton_ = 0;     // zsobol: Morton(x, y) << log2Spp | index
  uint32_t stamp_ = 0;      // pixel generation
  std::vector<DimState> dims_;
};

}  // namespace sph
