# Google Benchmark suites guarding the hot paths.
