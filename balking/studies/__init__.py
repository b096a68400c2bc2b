"""The studies built on the simulation: summaries (`stats`), policy search (`search`),
the paper's experiments (`experiments`), the claims (`claims`), their ceilings
(`ceilings`), the landscape of open choices (`landscape`), the learning study
(`learning`) and re-running kept runs (`rerun`)."""
