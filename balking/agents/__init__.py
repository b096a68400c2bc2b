"""The deciders: fixed policies (`policies`) and the Q-learners (`learners`)."""
