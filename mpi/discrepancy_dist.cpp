#include "mpi/discrepancy_dist.h"

#include <cmath>
#include <cstring>

#include "mpi/distributed.h"

namespace sph::mpi {

double discrepancyKernelSum(std::span<const Vec3> points, const DiscrepancyOptions& opt) {
  if (size() == 1) return sph::discrepancyKernelSum(points, opt);
  const size_t tasks = discrepancyRowTasks(points.size());
  // Chunks of engine tasks: enough of them (16 per rank) for the dynamic hand-out to even out
  // ranks of different speed; each is still many row blocks of work.
  const size_t chunk = std::max<size_t>(1, (tasks + 16 * size_t(size()) - 1) / (16 * size_t(size())));
  std::vector<int64_t> order;
  for (size_t c = 0; c * chunk < tasks; ++c) order.push_back(int64_t(c));
  std::vector<DiscrepancyPartial> acc(tasks);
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
      },
      nullptr);
  Writer w;
  if (isRoot()) w.put(discrepancyCombine(acc, points.size()));
  const std::string all = broadcast(w.bytes);
  return Reader(all).get<double>();
}

double discrepancy(std::span<const Vec3> points, const DiscrepancyOptions& opt) {
  const double sum = mpi::discrepancyKernelSum(points, opt);
  const double nd = static_cast<double>(points.size());
  return std::sqrt(sum / (nd * nd)) * kDiscrepancyOnePoint;
}

}  // namespace sph::mpi
