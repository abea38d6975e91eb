// Timing core: calibration, repetitions and the order statistics of their rates.
#include "isect/perf/timer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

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

double run_repetition(const std::function<void()>& fn, std::int64_t calls) {
  Timer timer;
  for (std::int64_t i = 0; i < calls; ++i) fn();
  // A clock that did not advance would give an infinite rate; one tick is the least we can claim.
  const double s = std::max(timer.seconds(), 1e-9);
  return static_cast<double>(calls) / s;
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
  for (int r = 0; r < repetitions; ++r) m.samples.push_back(run_repetition(fn, m.calls_per_repetition));
  m.calls_per_s = summarize(m.samples);
  return m;
}

PairedMeasurement measure_paired(const std::function<void()>& a, const std::function<void()>& b, double min_time,
                                 int repetitions) {
  check_args(min_time, repetitions);
  PairedMeasurement p;
  p.a.calls_per_repetition = calibrate(a, min_time / 4.0, min_time);
  p.b.calls_per_repetition = calibrate(b, min_time / 4.0, min_time);
  p.a.repetitions = p.b.repetitions = repetitions;
  std::vector<double> ratios;
  for (int r = 0; r < repetitions; ++r) {
    double ra, rb;
    if (r % 2 == 0) {
      ra = run_repetition(a, p.a.calls_per_repetition);
      rb = run_repetition(b, p.b.calls_per_repetition);
    } else {
      rb = run_repetition(b, p.b.calls_per_repetition);
      ra = run_repetition(a, p.a.calls_per_repetition);
    }
    p.a.samples.push_back(ra);
    p.b.samples.push_back(rb);
    ratios.push_back(ra / rb);
  }
  p.a.calls_per_s = summarize(p.a.samples);
  p.b.calls_per_s = summarize(p.b.samples);
  p.ratio = summarize(ratios);
  return p;
}

}  // namespace isect::perf
