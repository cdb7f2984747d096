"""Benchmarks: scripts that measure speed and write tables under ``sota_runs/benchmarks/``."""
