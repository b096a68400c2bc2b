"""nbval compares the numbered notebooks with their stored outputs; the explorer is stored
without outputs, and tests/test_explore.py runs it instead."""

collect_ignore = ["explore.ipynb"]
