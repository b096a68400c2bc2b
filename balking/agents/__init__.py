"""The deciders: fixed policies (`policies`), the Q-learners (`learners`) and the
registry of the models the studies run (`registry`)."""
