#include "mpi/discrepancy_dist.h"

#include <cmath>
#include <cstring>
#include <vector>
#include <algorithm>

#include "mpi/distributed.h"

namespace sph::mpi {

namespace {

// One process, reporting progress: the engine's tasks in consecutive chunks.
double chunkedKernelSum(std::span<const Vec3> points, const DiscrepancyOptions& opt,
                        const std::function<void(double)>& progress) {
  const size_t tasks = discrepancyRowTasks(points.size());
  const size_t chunk = std::max<size_t>(1, (tasks + 49) / 50);
  std::vector<DiscrepancyPartial> acc;
  acc.reserve(tasks);
  for (size_t b = 0; b < tasks; b += chunk) {
    const std::vector<DiscrepancyPartial> part = discrepancyRowPartials(points, b, std::min(tasks, b + chunk), opt);
    acc.insert(acc.end(), part.begin(), part.end());
    progress(double(acc.size()) / double(tasks));
  }
  return discrepancyCombine(acc, points.size());
}

}  // namespace

double discrepancyKernelSum(std::span<const Vec3> points, const DiscrepancyOptions& opt,
                            const std::function<void(double)>& progress) {
  if (size() == 1) return progress ? chunkedKernelSum(points, opt, progress) : sph::discrepancyKernelSum(points, opt);
  const size_t tasks = discrepancyRowTasks(points.size());
  // Chunks of engine tasks: enough of them (16 per rank) for the dynamic hand-out to even out
  // ranks of different speed; each is still many row blocks of work.
  const size_t chunk = std::max<size_t>(1, (tasks + 16 * size_t(size()) - 1) / (16 * size_t(size())));
  std::vector<int64_t> order;
  for (size_t c = 0; c * chunk < tasks; ++c) order.push_back(int64_t(c));
  std::vector<DiscrepancyPartial> acc(tasks);
  size_t done = 0;
  std::string error;
  farm(
      order,
      [&](int64_t c) {
        const size_t b = size_t(c) * chunk, e = std::min(tasks, b + chunk);
        const std::vector<DiscrepancyPartial> part = discrepancyRowPartials(points, b, e, opt);
        Writer w;
        w.putBytes(part.data(), part.size() * sizeof(DiscrepancyPartial));
        return w.bytes;
      },
      [&](int64_t c, const std::string& bytes) {
        Reader r(bytes);
        const std::vector<DiscrepancyPartial> part = r.getVector<DiscrepancyPartial>();
        const size_t b = size_t(c) * chunk;
        if (b + part.size() > tasks) throw std::runtime_error("distributed discrepancy: chunk out of range");
        std::copy(part.begin(), part.end(), acc.begin() + std::ptrdiff_t(b));
        done += part.size();
        if (progress) progress(double(done) / double(tasks));
      },
      nullptr);
  Writer w;
  if (isRoot()) w.put(discrepancyCombine(acc, points.size()));
  const std::string all = broadcast(w.bytes);
  return Reader(all).get<double>();
}

double discrepancy(std::span<const Vec3> points, const DiscrepancyOptions& opt,
                   const std::function<void(double)>& progress) {
  const double sum = mpi::discrepancyKernelSum(points, opt, progress);
  const double nd = static_cast<double>(points.size());
  return std::sqrt(sum / (nd * nd)) * kDiscrepancyOnePoint;
}

}  // namespace sph::mpi
