# Benchmarks (Google Benchmark) and performance/accuracy studies. Results are
# recorded with the machine they ran on in bench/README.md; never timed in tests.
find_package(benchmark REQUIRED)
