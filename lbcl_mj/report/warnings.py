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
