# Google Benchmark suite; owned by benchmarks/.
