"""What a run's score means, in words: the verdict a console line, a run's results.json and a
report give beside the numbers (no score, not learned, learned)."""

from __future__ import annotations

NOT_LEARNED = 0.9  # rel ‖f − f̂‖ along the run at or above which f̂ is within 10 % of f̂ ≡ 0's


def verdict(m: dict) -> str:
    """What a run's score means, in words: whether it is a score at all (diverged, an invalid
    truth), whether f was learned along the run (tracking failed, or f̂ within 10 % of f̂ ≡ 0:
    "not learned"), else how far f̂ is from f relative to f̂ ≡ 0."""
    if m.get("diverged"):
        return "no score: the run diverged"
    if not m.get("truth_valid", True):
        return "no valid score: the truth does not describe the plant"
    rel = m.get("rel_f")
    if m.get("tracking_failed"):
        return (
            "not learned: tracking failed, so f̂ was fitted off the reference and the score "
            "means nothing"
        )
    if rel is None or rel != rel:  # NaN
        return "no score: ‖f‖ is zero along the run"
    if rel >= NOT_LEARNED:
        return f"not learned: along the run f̂ is within 10 % of f̂ ≡ 0 (rel {rel:.3g})"
    return f"learned along the run: rel {rel:.3g} of f̂ ≡ 0's error"
