# lbcl-mj — all set-up happens here; a fresh machine needs only Python 3.11 and make.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: run paper test test-slow lint bench bench-ab bench-studies clean

# uv installs the dependencies (parallel downloads and unpacking: ≈ 10 s where pip took ≈ 50 s)
$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet uv
	$(BIN)/uv pip install --quiet --python $(BIN)/python -e '.[dev]'
	$(BIN)/lbcl-mj compile
	touch $(STAMP)

## run: the main job, headless — the arm's circular scenario, three laws compared, with the
## report (report.md, results.json/csv, figures) and the Rerun recording in out/arm_circular/
run: $(STAMP)
	$(BIN)/lbcl-mj compare scenarios/arm/circular.toml --out out/arm_circular

## paper: the paper reproduction (Tables I and II, Figs 1–4) at seed 0 into out/paper/
paper: $(STAMP)
	$(BIN)/lbcl-mj reproduce --seeds 1 --out out/paper

## test: the test suite (≈ 4 min; excludes the long studies marked slow), on two pytest-xdist
## workers, each test file on one of them (a module's fixtures are computed once)
test: $(STAMP)
	$(BIN)/python -m pytest -q -m "not slow" -n 2 --dist loadfile

## test-slow: the long studies (10-seed comparison against the baseline)
test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -m slow

lint: $(STAMP)
	$(BIN)/ruff check lbcl_mj tests benchmarks examples
	$(BIN)/ruff format --check lbcl_mj tests benchmarks examples

## bench: timing tables, written into docs/speed.md — 100 s runs per law, per-step cost by n, the main job (`make run`,
## warm and with θ* not yet cached) and the first compile (no timed assertions anywhere)
bench: $(STAMP)
	$(BIN)/python benchmarks/write_speed.py

## bench-studies: every study's run count, and its time at one seed scaled to its default seeds
## (≈ 7 min; docs/speed.md, "Studies")
bench-studies: $(STAMP)
	$(BIN)/python benchmarks/bench_studies.py

## bench-ab: this checkout against another (OTHER=path of a checkout), interleaved in one call
bench-ab: $(STAMP)
	$(BIN)/python benchmarks/bench_ab.py --other $(OTHER)

clean:
	rm -rf $(VENV) out .pytest_cache .ruff_cache
