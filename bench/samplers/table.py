#!/usr/bin/env python3
"""Markdown table (M directions/s, method rows x generator columns) from bench_samplers JSON.

Usage: bench_samplers --benchmark_min_time=0.05 --benchmark_format=json | python3 table.py
"""
import json
import sys

data = json.load(sys.stdin)
rows, cols, cell = [], [], {}
for b in data["benchmarks"]:
    method, gen = b["name"].split("/")[:2]
    if method not in rows:
        rows.append(method)
    if gen not in cols:
        cols.append(gen)
    cell[(method, gen)] = b["items_per_second"] / 1e6
print("| method | " + " | ".join(cols) + " |")
print("|---|" + "---|" * len(cols))
for r in rows:
    print(f"| {r} | " + " | ".join(f"{cell[(r, c)]:.1f}" if (r, c) in cell else "" for c in cols) + " |")
