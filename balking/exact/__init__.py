"""Exact analysis: Naor's M/M/1 balking queue (`naor`), queues with several servers and
Knudsen's thresholds (`multiserver`), the exact optimum of the queue-only problem by
backward induction (`optimal`), and the bounds of what any policy reaches in the full
model (`bounds`)."""
