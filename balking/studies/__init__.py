"""The studies built on the simulation: summaries (`stats`), policy search (`search`),
the paper's experiments (`experiments`), Naor's analysis beside the model
(`naor_checks`), the learning phase's summaries (`learning_phase`), the test phase's
comparisons (`contrasts`), the noise test's tables (`noise_tables`), the claims
(`claims`), what a size claim is read against (`size_limits`), their ceilings found by
search (`ceilings`) and the size claims on the queue-only problem
(`queue_only_claims`), the landscape of open choices (`landscape`, kept whole by
`landscape_tables`), the sensitivity study's tables (`sensitivity`), the learning study
(`learning`, run whole by `learning_tables`), the operators a fleet needs (`staffing`),
what common random numbers buy (`crn`), re-running kept runs (`rerun`), an outside policy
against the references (`compare`) and the deep-RL baseline (`deep_rl`, the `rl` extra)."""
