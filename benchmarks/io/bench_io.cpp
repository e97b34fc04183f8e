// io: parsing a JIGSAWS kinematics file of 1735 frames × 76 columns (issue 6: ≤ 20 ms), and reading
// and writing fulcrum's demonstration CSV.
#include <benchmark/benchmark.h>

#include <cmath>
#include <sstream>
#include <string>

#include "bench_support.hpp"
#include "fulcrum/io.hpp"

namespace {

using namespace fulcrum::io;  // NOLINT(google-build-using-namespace): benchmark TU only

// A file shaped like JIGSAWS: 76 fields of 6–9 significant digits in scientific or fixed notation.
std::string jigsawsFile(int frames) {
  std::ostringstream out;
  for (int i = 0; i < frames; ++i) {
    for (int c = 0; c < 76; ++c) {
      const double v = std::sin(0.01 * i + c) * (c % 19 < 3 ? 0.05 : 1.0);
      out << "    " << (c % 2 ? std::scientific : std::fixed) << v;
    }
    out << "\n";
  }
  return out.str();
}

void BM_ReadJigsaws1735(benchmark::State& state) {
  const std::string text = jigsawsFile(1735);
  for (auto _ : state) {
    std::istringstream in(text);
    const JigsawsKinematics k = readJigsawsKinematics(in);
    benchmark::DoNotOptimize(k.frames());
  }
  state.counters["MB"] = static_cast<double>(text.size()) / 1e6;
}
BENCHMARK(BM_ReadJigsaws1735)->Unit(benchmark::kMillisecond);

void BM_DemonstrationCsvRoundTrip(benchmark::State& state) {
  std::istringstream jin(jigsawsFile(1735));
  const Demonstration d = readJigsawsKinematics(jin).slaves();
  for (auto _ : state) {
    std::ostringstream out;
    writeDemonstrationCsv(out, d);
    std::istringstream in(out.str());
    benchmark::DoNotOptimize(readDemonstrationCsv(in).arms.size());
  }
  state.counters["samples"] = 2 * 1735;
}
BENCHMARK(BM_DemonstrationCsvRoundTrip)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
