"""Running again what a kept run's spec describes (`balking.store.cache.remembered`)."""

from __future__ import annotations

from ..simulation import runners
from . import search


def run_again(spec: dict):
    """Run again what a kept value's `spec` describes.

    Parameters
    ----------
    spec : dict
        The spec kept beside a value by `balking.store.cache.remembered`: its ``"kind"``
        (``"train"``, ``"evaluate"`` or ``"search"``) and the arguments of that call.

    Returns
    -------
    object
        What the call returns now: a frame of `train` or `evaluate`, or a search's result.

    Raises
    ------
    ValueError
        If ``spec["kind"]`` is none of the three.
    """
    kind = spec["kind"]
    if kind == "train":
        return runners.train(spec["scenario"], spec["learner"], spec["episodes"],
                             [spec["seed"]])
    if kind == "evaluate":
        return runners.evaluate(spec["scenario"], spec["policy"], spec["episodes"],
                                [spec["seed"]], spec["noise"], spec["noise_scale"])
    if kind == "search":
        return getattr(search, spec["function"])(**spec["arguments"])
    raise ValueError(f"spec kind must be 'train', 'evaluate' or 'search', got {kind!r}")


__all__ = ["run_again"]
