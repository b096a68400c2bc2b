"""Exact analysis: Naor's M/M/1 balking queue (`naor`) and the exact optimum of the
queue-only problem by backward induction (`optimal`)."""
