"""Benchmarks of docs/performance.md; `registry` names them and runs them in one go."""
