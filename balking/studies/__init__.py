"""The studies built on the simulation: summaries (`stats`), policy search (`search`),
the paper's experiments (`experiments`), the learning phase's summaries
(`learning_phase`), the test phase's comparisons (`contrasts`), the claims (`claims`),
their ceilings (`ceilings`), the landscape of open choices (`landscape`, kept whole by
`landscape_tables`), the sensitivity study's tables (`sensitivity`), the learning study
(`learning`, run whole by `learning_tables`) and re-running kept runs (`rerun`)."""
