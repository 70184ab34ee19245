# chaosynth developer targets. Everything installs into .venv from this repo's own files.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
DEMO   := demo-output

.PHONY: install test fuzz demo bench bench-peers lint clean

install: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test,dask]"
	touch $(STAMP)

test: install
	$(BIN)/python -m pytest -q

# Many more fuzz examples than CI (random seeds); counts of examples and outcomes in fuzz-report.jsonl.
FUZZ_EXAMPLES ?= 2000
fuzz: install
	rm -f fuzz-report.jsonl
	CHAOSYNTH_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) CHAOSYNTH_FUZZ_REPORT=fuzz-report.jsonl $(BIN)/python -m pytest -q tests/fuzz
	cat fuzz-report.jsonl

demo: install
	mkdir -p $(DEMO)
	$(BIN)/chaosynth texture samples/tree.avi --input-frames 50 --frames 150 --gray -o $(DEMO)/tree.synth.mkv --force
	$(BIN)/python -c "from chaosynth.io.video import read_video, write_video; c = read_video('$(DEMO)/tree.synth.mkv'); write_video('$(DEMO)/tree.synth.mp4', c.frames, c.fps); write_video('$(DEMO)/tree.synth.gif', c.frames, c.fps)"
	@echo "demo written to $(DEMO)/"

bench: install
	$(BIN)/python benchmarks/run_all.py

# The peers (pyEDM, teaspoon, nolds) live in their own environment: the project never depends on them.
PEERS := .venv-peers
$(PEERS)/.installed:
	$(PYTHON) -m venv $(PEERS)
	$(PEERS)/bin/python -m pip install --quiet --upgrade pip
	$(PEERS)/bin/python -m pip install --quiet pyEDM teaspoon nolds
	touch $@

bench-peers: install $(PEERS)/.installed
	$(BIN)/python benchmarks/bench_peers.py --peers-python $(PEERS)/bin/python

lint: install
	$(BIN)/ruff check chaosynth tests benchmarks
	$(BIN)/ruff format --check chaosynth tests benchmarks
	$(BIN)/mypy

clean:
	rm -rf $(DEMO) .pytest_cache fuzz-report.jsonl
