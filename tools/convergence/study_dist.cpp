#include "common/files.h"
#include "tools/convergence/study_dist.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <set>
#include <stdexcept>
#include <unordered_map>

namespace sph::mpi {

conv::CsvStore openStore(const std::string& path) {
  if (size() == 1) return conv::CsvStore(path);
  if (isRoot()) {
    conv::CsvStore s(path);
    barrier();
    barrier();
    return s;
  }
  barrier();
  conv::CsvStore s(path);
  barrier();
  return s;
}

namespace {

// Rewrites the store's file with the rows of `plan` in plan order, then any other rows in their
// order (atomically, common/files.h), and reloads it.
void rewriteInPlanOrder(conv::CsvStore& store, const std::vector<conv::RunKey>& plan) {
  const std::string path = store.path();
  std::string header;
  {
    std::ifstream in(path);
    if (!std::getline(in, header)) throw std::runtime_error(path + ": cannot read the header again");
  }
  std::unordered_map<std::string, const conv::RunRow*> byKey;
  for (const conv::RunRow& r : store.rows()) byKey.emplace(r.key.str(), &r);
  std::string text = header + "\n";
  std::set<std::string> written;
  for (const conv::RunKey& k : plan) {
    const std::string s = k.str();
    auto it = byKey.find(s);
    if (it != byKey.end() && written.insert(s).second) text += conv::toCsvLine(*it->second);
  }
  for (const conv::RunRow& r : store.rows())
    if (!written.count(r.key.str())) text += conv::toCsvLine(r);
  writeFileAtomically(path, text);
  store = conv::CsvStore(path);
}

}  // namespace

size_t runPending(conv::CsvStore& store, const std::vector<conv::RunKey>& plan, const conv::RunFn& run,
                  const std::function<double(const conv::RunKey&)>& weight,
                  const std::function<void(const conv::RunKey&, size_t)>& remoteDone) {
  if (size() == 1) return conv::runPending(store, plan, run);
  // Rank 0 decides what is pending (its store is the one that counts) and in which order.
  std::string msg;
  if (isRoot()) {
    std::unordered_map<std::string, int64_t> index;
    for (size_t i = 0; i < plan.size(); ++i) index.emplace(plan[i].str(), int64_t(i));
    std::vector<int64_t> order;
    for (const conv::RunKey& k : conv::pendingRuns(store, plan)) order.push_back(index.at(k.str()));
    std::vector<double> w(order.size());
    for (size_t i = 0; i < order.size(); ++i) w[i] = weight(plan[size_t(order[i])]);
    std::vector<size_t> perm(order.size());
    for (size_t i = 0; i < perm.size(); ++i) perm[i] = i;
    std::stable_sort(perm.begin(), perm.end(), [&](size_t a, size_t b) { return w[a] > w[b]; });
    Writer wr;
    for (size_t i : perm) wr.put(order[i]);
    msg = wr.bytes;
  }
  msg = broadcast(msg);
  std::vector<int64_t> order(msg.size() / sizeof(int64_t));
  if (!msg.empty()) std::memcpy(order.data(), msg.data(), msg.size());
  for (int64_t i : order)
    if (i < 0 || size_t(i) >= plan.size()) throw std::runtime_error("distributed study: run index out of range");

  size_t finished = 0;
  std::set<int64_t> local;  // rank 0's own runs (their progress is reported by `run` itself)
  farm(
      order,
      [&](int64_t i) {
        const conv::RunKey& k = plan[size_t(i)];
        if (isRoot()) local.insert(i);
        const conv::RunRow row = run(k, isRoot() ? finished : 0, order.size());
        if (row.key.str() != k.str())
          throw std::logic_error("run function returned a row for '" + row.key.str() + "' instead of '" + k.str() + "'");
        return conv::toCsvLine(row);
      },
      [&](int64_t i, const std::string& line) {
        const std::string where = "result of run " + std::to_string(i) + " from another rank";
        std::string text = line;
        if (!text.empty() && text.back() == '\n') text.pop_back();
        const conv::RunRow row = conv::fromCsvFields(conv::splitCsvLine(text, where), where);
        if (row.key.str() != plan[size_t(i)].str()) throw std::runtime_error(where + ": another run's row");
        store.append(row);
        if (!local.count(i) && remoteDone) remoteDone(row.key, finished);
        ++finished;
      },
      nullptr);
  if (!isRoot()) return 0;
  rewriteInPlanOrder(store, plan);
  return finished;
}

}  // namespace sph::mpi
