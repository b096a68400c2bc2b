"""The commentary of the learning study, worded from its tables.

Each function takes a `balking.studies.learning_tables.LearningStudy` (and, where the
text names them, the run's seeds and test episodes) and returns the Markdown the
notebook displays: what the study's numbers say, computed from them. Differences between
learners are paired over seeds (`balking.studies.learning.difference`).
"""

from __future__ import annotations

import pandas as pd

from ..model.deprecation import deprecated
from ..studies import learning as study
from ..studies.learning_tables import LearningStudy

PROBLEM_NAMES = {"queue-only": "queue-only problem", "full": "full problem"}
"""Each problem as the text names it."""

REFERENCE_NAMES = {"queue-only": "the exact optimum", "full": "the best known fixed policy"}
"""Each problem's reference as the text names it."""


def r(x: float, digits: int = 1) -> str:
    """`x` with `digits` decimals, as the study's text writes every number.

    Parameters
    ----------
    x : float
        The number.
    digits : int
        Decimals (default 1).

    Returns
    -------
    str

    Examples
    --------
    >>> r(2.345), r(2.345, 2)
    ('2.3', '2.35')
    """
    return f"{x:.{digits}f}"


def describe(setting: str) -> str:
    """A setting's changes to the paper's rule, as the text shows them.

    Parameters
    ----------
    setting : str
        A name of `balking.studies.learning.SETTINGS`.

    Returns
    -------
    str
        Its fields as "name = value", comma-separated ("step = visits, omega = 0.8"), or
        "the paper's rule" if it changes none.

    Raises
    ------
    KeyError
        If `setting` is not a name of `SETTINGS`.

    Examples
    --------
    >>> describe("paper")
    "the paper's rule"
    """
    return ", ".join(f"{k} = {v}" for k, v in study.SETTINGS[setting].items()) or "the paper's rule"


def _interval(d) -> str:
    return f"{r(d[0])} [{r(d[1])}, {r(d[2])}]"


def _tl_place(d) -> str:
    """Where TL ends against IL-O, from the interval of IL-O - TL."""
    return "above" if d[2] < 0 else "below" if d[1] > 0 else "level with"


def _paper(s: LearningStudy) -> pd.DataFrame:
    """The paper's setting at the paper's length, by (problem, learner)."""
    table = s.table
    return table[(table.setting == "paper") & (table.episodes == study.PAPER_EPISODES)
                 ].set_index(["problem", "learner"])


def _naor_gap(s: LearningStudy) -> dict[str, float]:
    return {p: s.reference[p][0] - s.naor_value[p] for p in study.PROBLEMS}


def setup_text(settings: list[str], checkpoints: list[int], long_checkpoints: list[int],
               tl_full_max: int, seeds: int, test_episodes: int) -> str:
    """What runs: the seeds, the checkpoints, the paper's rule and the grid's changes to
    it, the long runs, and how rewards are normalised.

    Parameters
    ----------
    settings, checkpoints, long_checkpoints, tl_full_max, seeds, test_episodes
        The arguments of `balking.studies.learning_tables.learning_study`, as the text
        names them.

    Returns
    -------
    str
        Markdown, with a table of the settings.
    """
    paper_rule = study.rule({})
    grid_lines = "\n".join(f"| `{name}` | {describe(name)} |" for name in settings)
    return f'''
**What runs.** {seeds} training seeds per learner, setting and problem; after each of
{checkpoints} training episodes every learner is tested greedily (no exploration, no
learning) for {test_episodes} episodes per seed, on the seed's test streams (the same
episodes for every learner). The paper's rule is Q-learning with a constant step
alpha = {paper_rule['alpha']}, epsilon = {paper_rule['epsilon']}, gamma = {paper_rule['gamma']},
Q-values starting at {paper_rule['q_init']}, trained for {study.PAPER_EPISODES} episodes; the grid
changes it as follows (a "visits" step is n(s, a)^-omega at the n-th update of (s, a);
exploration at episode e is epsilon / (1 + epsilon_decay e)):

| setting | change to the paper's rule |
| --- | --- |
{grid_lines}

Then, for each learner and problem, the paper's setting and the best setting at
{max(checkpoints)} episodes are trained on to {long_checkpoints} episodes, except TL on the
full problem, which stops at {tl_full_max} (its cost is measured below). Rewards are team
rewards per episode (mean over seeds of each seed's test mean, with the standard error over
seeds); a fraction of the optimum is 1 - (optimum - reward) / |optimum|, so 1 is the
reference and lower is worse, whatever the reward's sign.
'''


def settings_text(s: LearningStudy) -> str:
    """Which setting closes each learner's gap to the reference, at what cost, and how
    the visit-count step and longer training under the paper's rule compare.

    Parameters
    ----------
    s : LearningStudy

    Returns
    -------
    str
        Markdown: a heading and a paragraph per problem.

    Raises
    ------
    KeyError
        If the study's tables lack a row the text quotes (a learner, a problem).
    """
    table, well, learners, checkpoints = s.table, s.well, s.learners, s.checkpoints
    paper = _paper(s)
    at_paper_length = study.best_rows(table, at_most=study.PAPER_EPISODES).set_index(
        ["problem", "learner"])
    grid_end = table[table.episodes == max(checkpoints)]
    by_step = grid_end.groupby(["problem", "learner", "step"]).reward.max().unstack("step")
    paper_end = grid_end[grid_end.setting == "paper"].set_index(["problem", "learner"]).reward
    naor_gap = _naor_gap(s)

    def cost(row):
        return (f"{row.episodes} episodes, {r(row.episodes / study.PAPER_EPISODES, 0)} times "
                f"the paper's, {r(row.seconds)} s of training per seed on one core")

    def closing(p, name):
        before, after = paper.loc[(p, name)], well.loc[(p, name)]
        above = ", a negative gap: above the reference" if after.gap < 0 else ""
        return (f"{name}'s from {r(before.gap)} to {r(after.gap)} "
                f"({r(100 * (1 - after.gap / before.gap), 0)} % of it closed{above}) with "
                f"`{after.setting}` ({cost(after)})")

    def steps(p, name):
        return (f"{name} {r(by_step.loc[(p, name), 'visits'])} with a visits step and "
                f"{r(by_step.loc[(p, name), 'constant'])} with a constant one (the paper's: "
                f"{r(paper_end.loc[(p, name)])})")

    paragraphs = []
    for p in study.PROBLEMS:
        paragraphs.append(
            f"**{PROBLEM_NAMES[p].capitalize()}** (reference: {REFERENCE_NAMES[p]}, "
            f"{r(s.reference[p][0], 2)} per episode). After the paper's {study.PAPER_EPISODES} "
            f"episodes of the paper's setting the gaps to the reference are "
            + ", ".join(f"{name} {r(paper.loc[(p, name), 'gap'])}" for name in learners)
            + "; the best setting at that length leaves "
            + ", ".join(f"{name} {r(at_paper_length.loc[(p, name), 'gap'])} "
                        f"(`{at_paper_length.loc[(p, name), 'setting']}`)" for name in learners)
            + ". The best of all runs narrows the gaps: "
            + "; ".join(closing(p, n) for n in learners)
            + f". After {max(checkpoints)} episodes the best test reward is: "
            + "; ".join(steps(p, n) for n in learners) + ".")

    def longer(name):
        d = study.difference(s.tests, ("full", name, "paper", max(s.long_checkpoints)),
                             ("full", name, "paper", study.PAPER_EPISODES))
        return f"{r(d[0])} [{r(d[1])}, {r(d[2])}]"

    visits_best = sum(study.rule(study.SETTINGS[well.loc[k, "setting"]])["step"] == "visits"
                      for k in well.index)
    best_known = s.best_known
    return ("### Which setting closes the gap, and at what cost\n\n"
            + "\n\n".join(paragraphs) + f'''

In {visits_best} of the {len(well)} learner and problem pairs the best setting has a visit-count
step size n(s, a)^-omega. Under the paper's own setting, training {r(max(s.long_checkpoints) / study.PAPER_EPISODES, 0)}
times longer changes the test reward on the full problem by {longer('IL-O')} for IL-O and
{longer('IL-U')} for IL-U (paired over seeds, 95 % intervals). For comparison, Naor's rule
is {r(naor_gap['queue-only'], 2)} below the optimum of the queue-only problem and
{r(naor_gap['full'], 2)} below the best known policy of the full problem. That policy's value is
itself an estimate, ± {r(best_known['reward_sem'], 2)} (its standard error over the validation
seeds), and each learner's best setting is chosen on the seeds that measure it, which favours it
slightly.
''')


def _split_halves(s: LearningStudy) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The gaps of the paper's rows and of the well-trained rows, by learner."""
    n = len(s.learners)
    return (s.split.iloc[:n].set_index("learner"), s.split.iloc[n:].set_index("learner"))


def gaps_text(s: LearningStudy) -> str:
    """The queue-only problem's gaps split into representation and learning gaps, under
    the paper's setting and trained well.

    Parameters
    ----------
    s : LearningStudy

    Returns
    -------
    str
        Markdown: a heading and a paragraph.

    Raises
    ------
    KeyError
        If the study's tables lack a row the text quotes (a learner, a problem).
    """
    s_paper, s_well = _split_halves(s)
    exact_rows = s.exact.set_index("policy")

    def total(row):
        return row.representation_gap + row.learning_gap

    return f'''
### Learning gap and representation gap (queue-only problem)

The best policy IL-O's state can express, out of
{int(exact_rows.loc['best IL-O class', 'policies'])} (one rule for every boat, by event type and
N_q), is {r(s_paper.loc['IL-O', 'representation_gap'], 3)} below the optimum; IL-U's, out of
{int(exact_rows.loc['best IL-U class', 'policies'])}, is {r(s_paper.loc['IL-U', 'representation_gap'], 2)}
below it (P(Join) by event type: {exact_rows.loc['best IL-U class', 'join']}). Under the paper's
setting, IL-O's gap of {r(total(s_paper.loc['IL-O']))} is a learning gap of
{r(s_paper.loc['IL-O', 'learning_gap'])}; IL-U's gap of {r(total(s_paper.loc['IL-U']))} is
{r(s_paper.loc['IL-U', 'representation_gap'])} of representation and
{r(s_paper.loc['IL-U', 'learning_gap'])} of learning. Trained well, the learning gaps fall to
{r(s_well.loc['IL-O', 'learning_gap'])} ± {r(s_well.loc['IL-O', 'reward_sem'])} for IL-O and
{r(s_well.loc['IL-U', 'learning_gap'])} ± {r(s_well.loc['IL-U', 'reward_sem'])} for IL-U (±: the
standard error of the test reward), and to at least {r(s_well.loc['TL', 'learning_gap'])} ±
{r(s_well.loc['TL', 'reward_sem'])} for TL from {r(s_paper.loc['TL', 'learning_gap'])} (TL's joint
state determines N_q, so that its representation gap is at most IL-O's). Only IL-U's
representation gap stays whatever the training; the rest of the learners' gap is a learning gap.
'''


def _c5(s: LearningStudy, p: str):
    """C5 on problem `p`: IL-O - TL (TL trained well, IL-O at its best up to TL's length),
    whether the rewards are similar, IL-O's key and row, TL's row."""
    tl_row = s.well.loc[(p, "TL")]
    ilo_same = (study.best_rows(s.table[s.table.learner == "IL-O"], at_most=tl_row.episodes)
                .set_index("problem").loc[p])
    ilo_key = (p, "IL-O", ilo_same.setting, ilo_same.episodes)
    d = study.difference(s.tests, ilo_key, s.key(p, "TL"))
    return d, study.similar(d, tl_row.reward), ilo_key, ilo_same, tl_row


def _ordering(s: LearningStudy, keys: dict) -> list:
    """The intervals of IL-O - IL-U and IL-U - TL at `keys` (a key by learner)."""
    return [study.difference(s.tests, keys[a], keys[b]) for a, b in (("IL-O", "IL-U"),
                                                                    ("IL-U", "TL"))]


def ordering_text(s: LearningStudy) -> str:
    """Whether IL-O > IL-U > TL holds trained as in the paper and trained well, and
    whether TL reaches IL-O's reward (claim C5), with TL's cost.

    Parameters
    ----------
    s : LearningStudy

    Returns
    -------
    str
        Markdown: two headings and their paragraphs.

    Raises
    ------
    KeyError
        If the study's tables lack a row the text quotes (a learner, a problem).
    """
    table, learners, checkpoints = s.table, s.learners, s.checkpoints
    key = {p: {name: s.key(p, name) for name in learners} for p in study.PROBLEMS}
    paper_key = {p: {name: (p, name, "paper", study.PAPER_EPISODES) for name in learners}
                 for p in study.PROBLEMS}
    paper_long = table.set_index(study.KEYS).reward

    def order_text(keys):
        rewards = {name: paper_long.loc[keys[name]] for name in learners}
        order = " > ".join(f"{name} ({r(rewards[name])})"
                           for name in sorted(learners, key=rewards.get, reverse=True))
        diffs = _ordering(s, keys)
        return (f"{order}; IL-O - IL-U = {_interval(diffs[0])}, IL-U - TL = "
                f"{_interval(diffs[1])}: IL-O > IL-U > TL {study.holds(diffs)}")

    def c5_text(p):
        d, similar, ilo_key, ilo_same, tl_row = _c5(s, p)
        return (f"TL (`{tl_row.setting}`, {tl_row.episodes} episodes) earns "
                f"{r(tl_row.reward)} and IL-O (`{ilo_key[2]}`, {ilo_key[3]} episodes) "
                f"{r(ilo_same.reward)}: IL-O - TL = {_interval(d)}, TL {_tl_place(d)} IL-O, "
                f"{'a similar' if similar else 'not a similar'} team reward by C5's rule (the "
                f"difference's interval covers 0, or it is within 5 % of TL's reward)")

    tl_row = {p: s.well.loc[(p, "TL")] for p in study.PROBLEMS}
    tl_full = table[(table.problem == "full") & (table.learner == "TL")
                    & (table.setting == tl_row["full"].setting)].set_index("episodes")
    tl_queue_states = table[(table.problem == "queue-only") & (table.learner == "TL")].states.max()
    well = s.well
    return f'''
### The ordering IL-O > IL-U > TL when each learner is trained well

Differences are paired over seeds, with 95 % intervals. Trained as in the paper (its setting,
{study.PAPER_EPISODES} episodes): on the full problem {order_text(paper_key['full'])}; on the
queue-only problem {order_text(paper_key['queue-only'])}. Each trained well (its best setting at
its longest training): on the full problem {order_text(key['full'])}; on the queue-only problem
{order_text(key['queue-only'])}.

### Does TL reach IL-O's reward (claim C5)?

On the full problem {c5_text('full')}. TL's table then holds
{r(tl_full.loc[tl_row['full'].episodes, 'states'] / 1e6, 2)} million states
({r(tl_full.loc[tl_row['full'].episodes, 'table_mib'], 0)} MiB per seed, against
{r(tl_full.loc[max(checkpoints), 'states'] / 1e6, 2)} million after {max(checkpoints)} episodes),
and its training took {r(tl_row['full'].seconds)} s of one core per seed, against
{r(well.loc[('full', 'IL-O'), 'seconds'])} s for IL-O's {well.loc[('full', 'IL-O'), 'episodes']}
episodes. Between {max(checkpoints)} and {tl_row["full"].episodes} episodes its test reward went from
{r(tl_full.loc[max(checkpoints), "reward"])} to {r(tl_row["full"].reward)}. It stops at
{tl_row['full'].episodes} episodes here because its time and its memory grow with every further
episode. On the queue-only problem, where the joint state holds only each boat's status
({r(tl_queue_states, 0)} states in TL's table), {c5_text('queue-only')}.
'''


def conclusion_text(s: LearningStudy, seeds: int, test_episodes: int) -> str:
    """What the study means for the paper's conclusion: how much of IL-O's gap good
    training closes, where the paper's rule leaves the learners against Naor's rule, and
    whether the ordering survives good training.

    Parameters
    ----------
    s : LearningStudy
    seeds, test_episodes : int
        The study's training seeds and test episodes per seed, as the text names them.

    Returns
    -------
    str
        Markdown: a heading and two paragraphs.

    Raises
    ------
    KeyError
        If the study's tables lack a row the text quotes (a learner, a problem).
    """
    table, well = s.table, s.well
    paper = _paper(s)
    naor_value, naor_gap = s.naor_value, _naor_gap(s)
    closed = {p: 1 - well.loc[(p, "IL-O"), "gap"] / paper.loc[(p, "IL-O"), "gap"]
              for p in study.PROBLEMS}
    mostly = all(c > 0.5 for c in closed.values())
    paper_rows = table[table.setting == "paper"]
    paper_best = paper_rows.loc[paper_rows.groupby(["problem"]).reward.idxmax()].set_index(
        "problem")
    s_paper, _ = _split_halves(s)

    def below(x):
        return f"{r(abs(x))} {'below' if x >= 0 else 'above'}"

    def ordering_verdict(p):
        return study.holds(_ordering(s, {name: s.key(p, name) for name in s.learners}))

    return f"""
### What this means for the paper's conclusion

The learners' gap is {'mostly' if mostly else 'not mostly'} a property of their learning
settings: trained well, IL-O closes {r(100 * closed['full'], 0)} % of its gap to the best known
fixed policy of the full problem (to {r(well.loc[('full', 'IL-O'), 'gap'])}, from
{r(paper.loc[('full', 'IL-O'), 'gap'])}: it earns {r(well.loc[('full', 'IL-O'), 'reward'])} ±
{r(well.loc[('full', 'IL-O'), 'reward_sem'])}, Naor's rule {r(naor_value['full'])} on the validation
seeds) and {r(100 * closed['queue-only'], 0)} % of its gap to the
optimum of the queue-only problem (to {r(well.loc[('queue-only', 'IL-O'), 'gap'])}; Naor's rule:
{r(naor_gap['queue-only'], 2)}). Under the paper's rule, at any training length, the best learner
stays {below(naor_value['full'] - paper_best.loc['full', 'reward'])} Naor's rule on the full
problem ({paper_best.loc['full', 'learner']}, {paper_best.loc['full', 'episodes']} episodes) and
{below(naor_value['queue-only'] - paper_best.loc['queue-only', 'reward'])} it on the queue-only
problem ({paper_best.loc['queue-only', 'learner']}, {paper_best.loc['queue-only', 'episodes']} episodes). Trained well, IL-O > IL-U > TL
{ordering_verdict('full')} on the full problem and {ordering_verdict('queue-only')} on the
queue-only problem, where TL ends {_tl_place(_c5(s, 'queue-only')[0])}
IL-O. TL's place behind IL-O on the full problem is a learning gap, since its state contains
IL-O's. The one part of the ordering a representation explains is IL-O's advantage over IL-U:
IL-U's best policy is {r(s_paper.loc['IL-U', 'representation_gap'], 2)} below the optimum of the
queue-only problem, IL-O's {r(s_paper.loc['IL-O', 'representation_gap'], 3)}. "IL-O performs best"
thus describes the paper's training budget and learning rule more than the learners' states.

This text describes the run at this notebook's parameters ({seeds} seeds, {test_episodes} test
episodes per seed, the settings {', '.join(f'`{x}`' for x in s.settings)}, checkpoints
{s.checkpoints} and {s.long_checkpoints}, TL on the full problem up to {s.tl_full_max} episodes); other
parameters give other numbers. The claims table (`05_claims`) stays on the paper's settings.
"""


__getattr__ = deprecated(__name__, {"described": ("balking.report.learning_text.describe",
                                                   lambda: describe)})

__all__ = ["PROBLEM_NAMES", "REFERENCE_NAMES", "r", "describe", "setup_text",
           "settings_text", "gaps_text", "ordering_text", "conclusion_text"]
