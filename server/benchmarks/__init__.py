"""Benchmarks: each case's median beside a baseline run in the same process (a ratio)."""
