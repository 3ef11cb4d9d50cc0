#include "bench_latency.h"

#include <sys/mman.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <fstream>
#include <iostream>
#include <numeric>
#include <random>
#include <sstream>
#include <string>

#include <fmt/format.h>

#include "markdown_table.h"
#include "paced_load.h"

namespace tangible::bench {

namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;
constexpr std::size_t kLine = 64;
std::atomic<std::uint64_t> chain_end{0};

// An anonymous buffer on 2 MiB boundaries, advised onto huge pages or kept off them.
class PageBuffer {
 public:
  PageBuffer(std::size_t bytes, bool huge) : bytes_(bytes) {
    raw_ = ::mmap(nullptr, bytes + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw_ == MAP_FAILED) {
      raw_ = nullptr;
      return;
    }
    const auto at = (reinterpret_cast<std::uintptr_t>(raw_) + kHugePage - 1) & ~(kHugePage - 1);
    data_ = reinterpret_cast<std::uint64_t*>(at);
    ::madvise(data_, bytes, huge ? MADV_HUGEPAGE : MADV_NOHUGEPAGE);
  }
  ~PageBuffer() {
    if (raw_ != nullptr) ::munmap(raw_, bytes_ + kHugePage);
  }
  PageBuffer(const PageBuffer&) = delete;
  PageBuffer& operator=(const PageBuffer&) = delete;
  std::uint64_t* data() const { return data_; }

 private:
  std::size_t bytes_;
  void* raw_ = nullptr;
  std::uint64_t* data_ = nullptr;
};

}  // namespace

double huge_mib_in(const void* begin, const void* end) {
  std::ifstream smaps("/proc/self/smaps");
  const auto first = reinterpret_cast<std::uintptr_t>(begin), last = reinterpret_cast<std::uintptr_t>(end);
  std::string line;
  bool overlaps = false;
  double mib = 0;
  while (std::getline(smaps, line)) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      overlaps = lo < std::max(last, first + 1) && first < hi;
      continue;
    }
    if (overlaps && line.rfind("AnonHugePages:", 0) == 0) mib += std::stod(line.substr(14)) / 1024.0;
  }
  return mib;
}

ColdLoadCost measure_cold_load(std::size_t bytes, bool huge, const LatencyBenchOptions& o) {
  ColdLoadCost row;
  bytes = std::max(bytes / kHugePage, std::size_t{1}) * kHugePage;
  PageBuffer buffer(bytes, huge);
  std::uint64_t* a = buffer.data();
  if (a == nullptr || o.loads_per_paced_chain == 0 || o.loads_per_back_to_back_chain == 0) return row;
  // One random cycle through every line of the buffer, so each load goes to a line (and
  // mostly a page) the chain has not just read.
  const std::size_t lines = bytes / kLine, step = kLine / sizeof(std::uint64_t);
  std::vector<std::uint32_t> order(lines);
  std::iota(order.begin(), order.end(), 0u);
  std::shuffle(order.begin(), order.end(), std::mt19937_64(42));
  for (std::size_t i = 0; i < lines; ++i) a[order[i] * step] = order[(i + 1) % lines] * step;
  order = {};
  row.huge_mib = huge_mib_in(a, a + bytes / sizeof(std::uint64_t));

  std::uint64_t at = 0;
  std::vector<double> ns;
  auto chain = [&](unsigned loads) {
    const auto t0 = std::chrono::steady_clock::now();
    for (unsigned k = 0; k < loads; ++k) at = a[at];
    const auto t1 = std::chrono::steady_clock::now();
    ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / loads);
  };
  for (unsigned c = 0; c < o.back_to_back_chains; ++c) chain(o.loads_per_back_to_back_chain);
  std::sort(ns.begin(), ns.end());
  row.back_to_back_p50 = percentile(ns, 0.5);

  ns.clear();
  {
    MemoryStreamer streamer(true);
    MillisecondTicks clock;
    for (unsigned c = 0; c < o.paced_chains; ++c) {
      clock.wait_next();
      chain(o.loads_per_paced_chain);
    }
  }
  std::sort(ns.begin(), ns.end());
  row.paced_p50 = percentile(ns, 0.5);
  row.paced_p90 = percentile(ns, 0.9);
  row.paced_p99 = percentile(ns, 0.99);

  ns.clear();
  {
    MemoryStreamer streamer(true);
    MillisecondTicks clock;
    for (unsigned c = 0; c < o.paced_chains; ++c) {
      const std::uint64_t start = at;
      clock.wait_next_spinning(100000, [&] {
        for (unsigned k = 0; k < o.loads_per_paced_chain; ++k) at = a[at];
      });
      at = start;
      chain(o.loads_per_paced_chain);
    }
  }
  std::sort(ns.begin(), ns.end());
  row.warmed_p50 = percentile(ns, 0.5);
  row.warmed_p90 = percentile(ns, 0.9);
  chain_end.store(at, std::memory_order_relaxed);  // the loads have a use
  return row;
}

int run_latency_benchmark(const LatencyBenchOptions& o) {
  if (o.loads_per_paced_chain == 0 || o.loads_per_back_to_back_chain == 0) {
    std::cerr << "tangible-bench latency: loads per chain must be at least 1\n";
    return 2;
  }
  std::cout << fmt::format(
      "# latency benchmark: ns per load of a chain of dependent loads at random over a buffer, one per 64 B "
      "line; back to back: {} chains of {}; paced: one chain of {} per 1 ms tick, {} ticks, while another "
      "thread streams through 512 MB; warmed: paced, the same chain walked first in a spin 100 us before each "
      "deadline, then timed from the deadline\n\n",
      o.back_to_back_chains, o.loads_per_back_to_back_chain, o.loads_per_paced_chain, o.paced_chains);
  const auto right = [](const char* header) { return Column{header, Align::kRight}; };
  // Printed row by row as the sizes are measured.
  const MarkdownTable table({right("buffer MiB"),
                             {"pages asked"},
                             right("MiB on huge pages"),
                             right("back to back p50 ns"),
                             right("paced p50 ns"),
                             right("paced p90 ns"),
                             right("paced p99 ns"),
                             right("warmed p50 ns"),
                             right("warmed p90 ns")});
  table.print_header(std::cout);
  for (const double mib : o.sizes_mib) {
    const auto bytes = static_cast<std::size_t>(mib * 1024 * 1024) / kHugePage * kHugePage;
    if (bytes == 0 || bytes / kLine > std::size_t{1} << 32) {
      std::cerr << fmt::format("tangible-bench latency: {} MiB is out of range (2 MiB to 256 GiB)\n", mib);
      return 2;
    }
    for (const bool huge : {false, true}) {
      const ColdLoadCost r = measure_cold_load(bytes, huge, o);
      const auto ns = [](double v) { return fmt::format("{:.0f}", v); };
      table.print_row(std::cout,
                      {ns(double(bytes) / (1 << 20)), huge ? "2 MiB" : "4 KiB", ns(r.huge_mib), ns(r.back_to_back_p50),
                       ns(r.paced_p50), ns(r.paced_p90), ns(r.paced_p99), ns(r.warmed_p50), ns(r.warmed_p90)});
      std::cout << std::flush;
    }
  }
  std::cout << "\nA paced tick of the collide benchmark divided by the paced p50 at its mesh's size (a 10M-face "
               "model is about 1.3 GB) is about how many loads it waited for one after another.\n";
  return 0;
}

}  // namespace tangible::bench
