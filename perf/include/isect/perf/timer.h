// isect/perf/timer.h — the one timing implementation of the project (used by `isect bench` and by
// benchmarks/ for every ratio it reports).
//
// Conventions: time is std::chrono::steady_clock; nothing is pinned. A measurement is a warm-up
// followed by `repetitions` repetitions, each of which calls the function the same number of times
// (calibrated so one repetition lasts at least `min_time` seconds). The rate of a repetition is
// calls / seconds; a Measurement reports the median and the 10th/90th percentiles of those rates,
// because the machines this runs on are shared and a mean would follow the noise.
// Rays/s = (rays per call) × (calls/s), see Measurement::scaled.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <vector>

namespace isect::perf {

/// A steady_clock stopwatch started at construction.
class Timer {
 public:
  Timer() : start_(std::chrono::steady_clock::now()) {}
  /// Restarts the stopwatch.
  void reset() { start_ = std::chrono::steady_clock::now(); }
  /// Seconds since construction or the last reset().
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

/// Median and 10th / 90th percentiles (linear interpolation between order statistics).
struct Rate {
  double median = 0.0;
  double p10 = 0.0;
  double p90 = 0.0;
};

/// Rate of an empty sample is all zeros; NaNs are not expected (rates of timed calls are > 0).
Rate summarize(std::vector<double> samples);

struct Measurement {
  Rate calls_per_s;                    ///< per-repetition rates of calls
  std::vector<double> samples;         ///< calls/s of every repetition, in order
  std::vector<double> seconds;         ///< wall time of every repetition (each ≥ min_time)
  std::int64_t calls_per_repetition = 0;  ///< calibrated calls per repetition (a repetition that
                                          ///< finished early runs further multiples of it)
  int repetitions = 0;

  /// The rates multiplied by the items (rays, bytes) one call processes.
  Rate scaled(double items_per_call) const {
    return {calls_per_s.median * items_per_call, calls_per_s.p10 * items_per_call, calls_per_s.p90 * items_per_call};
  }
};

/// Times `fn`: warm-up (at least one call and about min_time / 4 seconds, which also calibrates
/// the calls per repetition), then `repetitions` repetitions of at least `min_time` seconds each (a repetition that the
/// calibration made too short is extended by further calibrated chunks of calls).
/// Throws std::invalid_argument when min_time is not a positive finite number of seconds or
/// repetitions < 1.
Measurement measure(const std::function<void()>& fn, double min_time = 0.1, int repetitions = 7);

/// Two functions timed side by side: repetitions alternate between them (A then B, B then A, …)
/// so that drift in the machine's load hits both alike.
struct PairedMeasurement {
  Measurement a, b;
  Rate ratio;  ///< per-repetition rate(a) / rate(b): median and percentiles
};

/// Like measure(), for two functions at once. Same errors.
PairedMeasurement measure_paired(const std::function<void()>& a, const std::function<void()>& b,
                                 double min_time = 0.1, int repetitions = 7);

/// Several functions timed side by side: every repetition runs each of them once, in order on
/// even repetitions and in reverse order on odd ones (for two functions, the order of
/// measure_paired), so that drift in the machine's load hits them all alike.
struct GroupMeasurement {
  std::vector<Measurement> m;  ///< one per function, in the order given
  std::vector<Rate> ratio;     ///< ratio[i]: per-repetition rate(fns[0]) / rate(fns[i]) (ratio[0] is 1)
};

/// Like measure(), for one or more functions at once. Same errors, and std::invalid_argument for
/// an empty list.
GroupMeasurement measure_group(const std::vector<std::function<void()>>& fns, double min_time = 0.1,
                               int repetitions = 7);

}  // namespace isect::perf
