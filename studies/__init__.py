"""Solver studies: research scripts behind docs/solver-studies.md (not benchmarks users run)."""
