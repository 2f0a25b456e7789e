// A STREAM-like triad, a[i] = b[i] + s c[i], over arrays far larger than the caches: the
// machine's sustainable memory bandwidth, the denominator of the roofline (tools/roofline).
// Bytes per element: 24 (read b and c, write a), as STREAM counts them (the write-allocate
// read of a is not counted). Each thread owns a contiguous block of the arrays, first
// touched by that thread; the figure is the best of the repetitions.
//
//   stream_triad [--threads=T] [--mib=M] [--repetitions=R]
//
// Prints one JSON object: {"threads": T, "array_mib": M, "best_s": ..., "gb_per_s": ...}.
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace {

struct Options {
  int threads = 1;
  long mib = 256;  // per array
  int repetitions = 20;
};

long parse(const std::string& arg, const std::string& key, long min) {
  try {
    std::size_t used = 0;
    const long v = std::stol(arg.substr(key.size()), &used);
    if (used + key.size() != arg.size() || v < min) throw std::invalid_argument("");
    return v;
  } catch (const std::exception&) {
    std::fprintf(stderr, "stream_triad: bad value in '%s'; allowed: an integer >= %ld\n",
                 arg.c_str(), min);
    std::exit(2);
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg.rfind("--threads=", 0) == 0) {
      o.threads = static_cast<int>(parse(arg, "--threads=", 1));
    } else if (arg.rfind("--mib=", 0) == 0) {
      o.mib = parse(arg, "--mib=", 1);
    } else if (arg.rfind("--repetitions=", 0) == 0) {
      o.repetitions = static_cast<int>(parse(arg, "--repetitions=", 1));
    } else {
      std::fprintf(stderr,
                   "stream_triad: unknown argument '%s'; allowed: --threads=T, --mib=M, "
                   "--repetitions=R\n",
                   arg.c_str());
      return 2;
    }
  }
  const std::size_t n = static_cast<std::size_t>(o.mib) * 1024 * 1024 / sizeof(double);
  std::unique_ptr<double[]> a(new double[n]), b(new double[n]), c(new double[n]);
  const double s = 3.0;
  const auto T = static_cast<std::size_t>(o.threads);
  auto block = [&](std::size_t t) {
    return std::pair<std::size_t, std::size_t>{n * t / T, n * (t + 1) / T};
  };
  auto parallel = [&](auto&& body) {
    std::vector<std::thread> pool;
    for (std::size_t t = 1; t < T; ++t) pool.emplace_back([&, t] { body(t); });
    body(0);
    for (auto& th : pool) th.join();
  };
  parallel([&](std::size_t t) {  // first touch by the owner
    const auto [lo, hi] = block(t);
    for (std::size_t i = lo; i < hi; ++i) {
      a[i] = 0.0;
      b[i] = 1.0;
      c[i] = 2.0;
    }
  });
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < o.repetitions; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    parallel([&](std::size_t t) {
      const auto [lo, hi] = block(t);
      double* __restrict pa = a.get();
      const double* __restrict pb = b.get();
      const double* __restrict pc = c.get();
      for (std::size_t i = lo; i < hi; ++i) pa[i] = pb[i] + s * pc[i];
    });
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
                              .count());
  }
  // Keep the result observable.
  double check = 0;
  for (std::size_t i = 0; i < n; i += n / 16 + 1) check += a[i];
  if (check != check) return 1;
  const double bytes = 24.0 * static_cast<double>(n);
  std::printf("{\"threads\": %d, \"array_mib\": %ld, \"best_s\": %.6g, \"gb_per_s\": %.4g}\n",
              o.threads, o.mib, best, bytes / best / 1e9);
  return 0;
}
