"""The model: the scenario and its checks (`scenario`, `checks`), the random streams
(`streams`) and the compiled dynamics of the boats and the operator's queue (`kernel`)."""
