# Google Benchmark programs. CI runs each as a smoke run (--benchmark_min_time tiny), never as a timed test.
