"""Running the model: `train` and `evaluate` over seeds, as tidy frames (`runners`)."""
