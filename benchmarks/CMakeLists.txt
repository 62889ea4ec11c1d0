# benchmarks arrive with issue 5
