// Timing core: calibration, repetitions and the order statistics of their rates.
#include "isect/perf/timer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace isect::perf {

namespace {

void check_args(double min_time, int repetitions) {
  if (!(min_time > 0.0) || !std::isfinite(min_time))
    throw std::invalid_argument("perf::measure: min_time must be a positive number of seconds, got " +
                                std::to_string(min_time));
  if (repetitions < 1)
    throw std::invalid_argument("perf::measure: repetitions must be >= 1, got " + std::to_string(repetitions));
}

// Runs fn until about `budget` seconds have passed (at least once) and returns how many calls fit
// in `min_time`, so that each repetition amortizes the clock reads.
std::int64_t calibrate(const std::function<void()>& fn, double budget, double min_time) {
  std::int64_t calls = 0;
  Timer timer;
  do {
    fn();
    ++calls;
  } while (timer.seconds() < budget);
  const double per_call = timer.seconds() / static_cast<double>(calls);
  const double n = std::ceil(min_time / std::max(per_call, 1e-9));
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::min(n, 1e12)));
}

struct Repetition {
  double rate = 0.0;     // calls / second
  double seconds = 0.0;  // wall time of the repetition
};

// Runs the calibrated number of calls, then more in chunks of the same size while less than
// min_time has passed (the calibration can underestimate a call when the machine is loaded), so
// that every repetition lasts at least min_time.
Repetition run_repetition(const std::function<void()>& fn, std::int64_t calls, double min_time) {
  Timer timer;
  std::int64_t done = 0;
  double s = 0.0;
  do {
    for (std::int64_t i = 0; i < calls; ++i) fn();
    done += calls;
    s = timer.seconds();
  } while (s < min_time);
  return {static_cast<double>(done) / s, s};
}

}  // namespace

Rate summarize(std::vector<double> samples) {
  if (samples.empty()) return {};
  std::sort(samples.begin(), samples.end());
  auto quantile = [&](double q) {
    const double pos = q * static_cast<double>(samples.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, samples.size() - 1);
    const double f = pos - static_cast<double>(lo);
    return samples[lo] * (1.0 - f) + samples[hi] * f;
  };
  return {quantile(0.5), quantile(0.1), quantile(0.9)};
}

Measurement measure(const std::function<void()>& fn, double min_time, int repetitions) {
  check_args(min_time, repetitions);
  Measurement m;
  m.calls_per_repetition = calibrate(fn, min_time / 4.0, min_time);
  m.repetitions = repetitions;
  m.samples.reserve(static_cast<std::size_t>(repetitions));
  for (int r = 0; r < repetitions; ++r) {
    const Repetition rep = run_repetition(fn, m.calls_per_repetition, min_time);
    m.samples.push_back(rep.rate);
    m.seconds.push_back(rep.seconds);
  }
  m.calls_per_s = summarize(m.samples);
  return m;
}

PairedMeasurement measure_paired(const std::function<void()>& a, const std::function<void()>& b, double min_time,
                                 int repetitions) {
  GroupMeasurement g = measure_group({a, b}, min_time, repetitions);
  PairedMeasurement p;
  p.a = std::move(g.m[0]);
  p.b = std::move(g.m[1]);
  p.ratio = g.ratio[1];
  return p;
}

GroupMeasurement measure_group(const std::vector<std::function<void()>>& fns, double min_time, int repetitions) {
  check_args(min_time, repetitions);
  if (fns.empty()) throw std::invalid_argument("perf::measure_group: no function to time");
  const std::size_t n = fns.size();
  GroupMeasurement g;
  g.m.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    g.m[k].calls_per_repetition = calibrate(fns[k], min_time / 4.0, min_time);
    g.m[k].repetitions = repetitions;
  }
  std::vector<std::vector<double>> ratios(n);
  std::vector<Repetition> rep(n);
  for (int r = 0; r < repetitions; ++r) {
    for (std::size_t step = 0; step < n; ++step) {
      const std::size_t k = r % 2 == 0 ? step : n - 1 - step;
      rep[k] = run_repetition(fns[k], g.m[k].calls_per_repetition, min_time);
    }
    for (std::size_t k = 0; k < n; ++k) {
      g.m[k].samples.push_back(rep[k].rate);
      g.m[k].seconds.push_back(rep[k].seconds);
      ratios[k].push_back(rep[0].rate / rep[k].rate);
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    g.m[k].calls_per_s = summarize(g.m[k].samples);
    g.ratio.push_back(summarize(ratios[k]));
  }
  return g;
}

}  // namespace isect::perf
