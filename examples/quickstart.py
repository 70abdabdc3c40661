"""lbcl-mj from Python: one run, its table, a comparison of the laws, and reading it back.

Run it from anywhere: ``python examples/quickstart.py [SECONDS]`` (default 20 s of simulated
time; the test suite runs it with 3). It writes into ``out/quickstart/``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import lbcl_mj

duration = float(sys.argv[1]) if len(sys.argv) > 1 else 20.0
out = Path(sys.argv[2]) if len(sys.argv) > 2 else Path("out/quickstart")

# A shipped scenario by name, shortened as if its file said so (validated like the file).
sc = lbcl_mj.load_scenario("arm/circular", changes={"sim.duration": duration})

# One run of Algorithm 1 from θ̂(0) drawn with seed 0: metrics, series, units.
r = lbcl_mj.run(sc, law="alg1", seed=0)
print(r)
print(f"RMS ‖f − f̂‖ = {r.metrics['rms_f']:.3f} {r.units['f']} along the run")

# The series as a table, one row per control step (pandas), units in df.attrs.
df = r.to_dataframe()
print(df[["e[1]", "e[2]", "f[1]", "f_hat[1]"]].describe().loc[["mean", "std"]])
r.save(out / "run")

# Every law from the same θ̂(0), the oracle floors and the fair variants, in memory.
c = lbcl_mj.compare(sc, seeds=[0], workers=1)
table = c.to_dataframe()[["rms_e", "rms_f", "rms_f_offtraj"]]
print(table)
c.save(out / "compare", record=False)

# Any folder the CLI or save() wrote reads back.
again = lbcl_mj.load(out / "run")
assert again.metrics["rms_f"] == r.metrics["rms_f"]
back = lbcl_mj.load(out / "compare")  # a Comparison again: its report and figures redrawn
print(back, back.report().splitlines()[0])
