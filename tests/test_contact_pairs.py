"""The contact-pair search (plant/intake.contact_pairs) against a plain loop over every pair,
on models with colliding, filtered, excluded and purely visual geoms."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from lbcl_mj.plant.intake import contact_pairs


def reference_pairs(m: mujoco.MjModel) -> list[tuple[int, int]]:
    """MuJoCo's broad-phase filters, one pair at a time (the definition)."""
    if m.opt.disableflags & (
        int(mujoco.mjtDisableBit.mjDSBL_CONTACT) | int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    ):
        return []
    parent = not m.opt.disableflags & int(mujoco.mjtDisableBit.mjDSBL_FILTERPARENT)
    excluded = {int(s) for s in m.exclude_signature}
    out = []
    for g1 in range(m.ngeom):
        for g2 in range(g1 + 1, m.ngeom):
            ct, ca = m.geom_contype, m.geom_conaffinity
            if not (ct[g1] & ca[g2] or ct[g2] & ca[g1]):
                continue
            b1, b2 = int(m.geom_bodyid[g1]), int(m.geom_bodyid[g2])
            w1, w2 = int(m.body_weldid[b1]), int(m.body_weldid[b2])
            if w1 == w2:
                continue
            p1, p2 = (
                int(m.body_weldid[m.body_parentid[w1]]),
                int(m.body_weldid[m.body_parentid[w2]]),
            )
            if parent and w1 and w2 and (w1 == p2 or w2 == p1):
                continue
            if ((min(b1, b2) << 16) + max(b1, b2)) in excluded:
                continue
            out.append((g1, g2))
    return out


def chain(rng: np.random.Generator, visual: int, flags: str = "") -> str:
    geoms = []
    for i in range(6):
        ct, ca = rng.integers(0, 4, 2)
        where = f'pos="{0.05 * i} 0 0" contype="{ct}" conaffinity="{ca}"'
        geoms.append(f'<geom type="sphere" size="0.01" {where}/>')
    vis = "".join(
        '<geom type="sphere" size="0.005" contype="0" conaffinity="0"/>' for _ in range(visual)
    )
    body = ""
    for i in range(4):
        extra = vis if i == 1 else ""
        body += f'<body name="b{i}" pos="0.1 0 0"><joint axis="0 0 1"/>{geoms[i]}{extra}'
    body += "</body>" * 4
    return (
        f"<mujoco><option>{flags}</option><worldbody>{geoms[4]}{geoms[5]}{body}</worldbody>"
        '<contact><exclude body1="b0" body2="b2"/></contact></mujoco>'
    )


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize(
    "flags", ["", '<flag filterparent="disable"/>', '<flag contact="disable"/>']
)
def test_the_vectorized_search_finds_exactly_the_pairs_of_the_definition(seed, flags):
    m = mujoco.MjModel.from_xml_string(chain(np.random.default_rng(seed), 3, flags))
    assert contact_pairs(m) == reference_pairs(m)


def test_thousands_of_visual_geoms_cost_no_pair_tests():
    big = mujoco.MjModel.from_xml_string(chain(np.random.default_rng(0), 8000))
    small = mujoco.MjModel.from_xml_string(chain(np.random.default_rng(0), 0))
    assert big.ngeom > 8000

    def bodies(m, pairs):
        return [(int(m.geom_bodyid[a]), int(m.geom_bodyid[b])) for a, b in pairs]

    assert bodies(big, contact_pairs(big)) == bodies(small, reference_pairs(small))


def test_the_intake_runs_once_per_model_text(monkeypatch):
    from conftest import ARM

    from lbcl_mj.plant import mujoco_plant
    from lbcl_mj.runs import run
    from lbcl_mj.scenario import load_scenario

    calls = []
    original = mujoco_plant.inspect_arm
    monkeypatch.setattr(mujoco_plant, "_COMPILED", {})
    monkeypatch.setattr(mujoco_plant, "inspect_arm", lambda m, p: calls.append(p) or original(m, p))
    sc = load_scenario(ARM / "circular.toml", {"sim.duration": 0.2})
    run(sc, "alg1", 0)
    run(sc, "baseline", 0)
    assert len(calls) == 1
