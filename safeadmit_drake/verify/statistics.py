"""Confidence bounds on a violation probability from a campaign's counts."""

from scipy.stats import beta


def clopper_pearson_upper(violations, runs, confidence=0.95):
    """The one-sided Clopper–Pearson upper bound on ``p`` after ``violations`` in ``runs`` trials.

    The ``p`` whose binomial chance of at most ``violations`` is
    ``1 - confidence``: the ``confidence`` quantile of Beta(k + 1, n - k),
    1 when every run violates. 0 in 1000 gives ``1 - 0.05^(1/1000)`` = 0.30 %.

    Raises
    ------
    ValueError
        Unless ``0 <= violations <= runs`` and ``runs >= 1``.
    """
    if runs < 1 or not (0 <= violations <= runs):
        raise ValueError(f"need 0 <= violations <= runs and runs >= 1, got {violations} of {runs}")
    if violations == runs:
        return 1.0
    return float(beta.ppf(confidence, violations + 1, runs - violations))
