"""
Measurement beside the package: the benchmark, the fleet, the relays and the machine's speed.

Not installed and not console scripts: run from the repository's root, e.g.
``.venv/bin/python -m benchmarks.benchmark``.  Their correctness tests run
with the package's (``test/benchmarks``); their timings are not tests.
"""
