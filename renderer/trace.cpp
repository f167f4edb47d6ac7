// Text form of the debug trace: one line per event, indented by level (sample, vertex, event).
#include "renderer/trace.h"

#include <cstdarg>
#include <cstdio>

namespace sph::render {

namespace {

void line(std::string& out, const char* fmt, ...) __attribute__((format(printf, 2, 3)));
void line(std::string& out, const char* fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  out += buf;
  out += '\n';
}

void formatNee(std::string& out, const TraceEvent& e) {
  switch (e.outcome) {
    case TraceEvent::ZeroPdf: return line(out, "    NEE light %zu: zero pdf", e.light);
    case TraceEvent::BelowSurface: return line(out, "    NEE light %zu: direction below the surface", e.light);
    case TraceEvent::BlackBsdf: return line(out, "    NEE light %zu: BSDF is zero for the light direction", e.light);
    case TraceEvent::Occluded:
      if (!e.blocked) return line(out, "    NEE light %zu: occluded", e.light);
      return line(out, "    NEE light %zu: occluded by '%s' at t=%g of %g (origin (%.9g %.9g %.9g))", e.light, e.name.c_str(),
                  e.t, e.tfar, e.p.x, e.p.y, e.p.z);
    case TraceEvent::Contributes:
      return line(out, "    NEE light %zu: pdfL=%.6g pdfB=%.6g weight=%.6g contribution=(%.9g %.9g %.9g)", e.light, e.pdf,
                  e.pdfB, e.mis, e.L.x, e.L.y, e.L.z);
  }
}

}  // namespace

std::string formatTrace(const std::vector<TraceEvent>& events) {
  std::string out;
  for (const TraceEvent& e : events) {
    switch (e.kind) {
      case TraceEvent::SampleBegin: line(out, "pixel (%d, %d) sample %d:", e.x, e.y, e.sample); break;
      case TraceEvent::Miss:
        if (e.env)
          line(out, "  depth %d: miss -> environment, weight %.9g, L = (%.9g %.9g %.9g)", e.depth, e.mis, e.L.x, e.L.y, e.L.z);
        else
          line(out, "  depth %d: miss", e.depth);
        break;
      case TraceEvent::Hit:
        line(out, "  depth %d: hit '%s' at (%g %g %g) t=%g, %s face, beta=(%g %g %g)", e.depth, e.name.c_str(), e.p.x, e.p.y,
             e.p.z, e.t, e.front ? "front" : "back", e.beta.x, e.beta.y, e.beta.z);
        break;
      case TraceEvent::Emitter: line(out, "    emitter, MIS weight %.6g, L = (%g %g %g)", e.mis, e.L.x, e.L.y, e.L.z); break;
      case TraceEvent::Direction:
        if (e.stream)
          line(out, "    method sample (stream, %s): uv=(%.17g %.17g), w=(%.17g %.17g %.17g)", e.sphere ? "sphere" : "hemisphere",
               e.uv[0], e.uv[1], e.w[0], e.w[1], e.w[2]);
        else
          line(out, "    method sample %d of %d (%s): slot %d, uv=(%.17g %.17g), w=(%.17g %.17g %.17g)", e.index, e.count,
               e.sphere ? "sphere" : "hemisphere", e.slot, e.uv[0], e.uv[1], e.w[0], e.w[1], e.w[2]);
        break;
      case TraceEvent::Lobe:
        line(out, "    %s lobe: wi_local=(%.9g %.9g %.9g) pdf=%.9g weight=(%.9g %.9g %.9g)", e.name.c_str(), e.wi.x, e.wi.y,
             e.wi.z, e.pdf, e.weight.x, e.weight.y, e.weight.z);
        if (e.haveH) line(out, "    sampled half vector h_local=(%.9g %.9g %.9g)", e.h.x, e.h.y, e.h.z);
        break;
      case TraceEvent::Delta:
        if (e.fresnel >= 0)
          line(out, "    %s: F=%.6g, %s", e.name.c_str(), e.fresnel, e.transmit ? "refract" : "reflect");
        else
          line(out, "    %s lobe", e.name.c_str());
        break;
      case TraceEvent::Nee: formatNee(out, e); break;
      case TraceEvent::SampleEnd:
        line(out, "  => L = (%.9g %.9g %.9g)%s", e.L.x, e.L.y, e.L.z, e.finite ? "" : "  NON-FINITE");
        break;
    }
  }
  return out;
}

}  // namespace sph::render
