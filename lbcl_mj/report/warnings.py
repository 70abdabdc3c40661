"""Words for results a reader must not misread: an f̂ worse than f̂ ≡ 0, an invalid truth."""

from __future__ import annotations

WHERE = (("rel_f", "on the trajectory"), ("rel_f_offtraj", "off the trajectory"))


def worse_than_zero(label: str, rel: dict[str, float | None], how: str = "") -> list[str]:
    """Sentences for relative errors ‖f − f̂‖/‖f‖ ≥ 1: f̂ then scores worse than f̂ ≡ 0."""
    out = []
    for key, where in WHERE:
        value = rel.get(key)
        if value is not None and value >= 1.0:
            out.append(
                f"{label}'s f̂ is worse than f̂ ≡ 0 {where} ({how}relative error "
                f"{value:.3g} ≥ 1): it has not learned f there"
            )
    return out


def invalid_truth(count: int, total: int, worst: float) -> str:
    return (
        f"{count} of {total} runs have a truth residual above their tolerance (worst "
        f"{worst:.3g} rad/s²): their f-errors are not a valid score"
    )


def comparator_divergence(scores: dict) -> str:
    """Why the rigid-body comparator's run counts as diverged (identify/rls.py)."""
    from lbcl_mj.identify.rls import DIVERGED_FACTOR

    return (
        f"RMS ‖f − f̂‖ = {scores['rms_f']:.4g} rad/s² along the run, above {DIVERGED_FACTOR:g} × "
        f"f̂ ≡ 0's {scores['rms_f_reference']:.4g}"
    )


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
