"""Benchmarks (``suspension-gym bench``): accuracy against solve_ivp and throughput."""
