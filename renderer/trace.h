// Debug trace of a path as structured events. The integrator is compiled with a trace policy:
// NoTrace (the render loop: every call is empty and its event is never built) or EventTrace
// (--debug-pixel: events are recorded, then printed by formatTrace()). Events are built by a
// lambda so that the render loop does not even compute their fields.
#pragma once
#include <string>
#include <vector>

#include "renderer/vecmath.h"

namespace sph::render {

struct TraceEvent {
  enum Kind {
    SampleBegin,  // x, y, sample
    Miss,         // depth; env: the environment was added with weight `mis`, L
    Hit,          // depth, name (material), p, t, front, beta
    Emitter,      // mis, L
    Direction,    // stream, index, count (spp), domain, slot, uv, w: the pixel sampler's direction; frame (t, b, n)
    Lobe,         // name (lobe), wi, pdf, weight; haveH, h
    Delta,        // name (lobe); fresnel, transmit (dielectric)
    Nee,          // light, outcome, pdfL, pdfB, mis, L (contribution); name, t, tfar, p (blocker)
    SampleEnd,    // L, finite
  } kind;
  enum NeeOutcome { ZeroPdf, BelowSurface, BlackBsdf, Occluded, Contributes };
  explicit TraceEvent(Kind k) : kind(k) {}
  int x = 0, y = 0, sample = 0, depth = 0;
  std::string name;
  V3 p{0.f}, beta{0.f}, L{0.f}, wi{0.f}, weight{0.f}, h{0.f};
  V3 frame[3] = {V3(0.f), V3(0.f), V3(0.f)};  // Direction: the shading frame w is local to (t, b, n)
  double uv[2] = {0, 0}, w[3] = {0, 0, 0};
  float t = 0, tfar = 0, pdf = 0, pdfB = 0, mis = 0, fresnel = -1;
  bool front = true, env = false, stream = false, haveH = false, transmit = false, finite = true, blocked = false;
  bool sphere = false;  // Direction: the sphere domain (else the hemisphere)
  int index = 0, count = 0, slot = 0;
  size_t light = 0;
  NeeOutcome outcome = Contributes;
};

struct NoTrace {
  static constexpr bool kOn = false;
  template <class Make>
  void emit(Make&&) {}
};

struct EventTrace {
  static constexpr bool kOn = true;
  std::vector<TraceEvent> events;
  template <class Make>
  void emit(Make&& make) {
    events.push_back(make());
  }
};

// One line per event (the text --debug-pixel prints).
std::string formatTrace(const std::vector<TraceEvent>& events);

}  // namespace sph::render
