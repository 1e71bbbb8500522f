"""Offline work on top of the nodes and the core: runs, reports, bags, benchmarks."""
