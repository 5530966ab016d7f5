# rotorcore: every action a person takes is a make target.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
CORES  ?= all
# pytest-xdist workers of make test / test-fast (CI has 2 cores; TEST_WORKERS=auto: one per core)
TEST_WORKERS ?= 2
SNAKE_ARGS ?=
# Each profile's study writes results/{profile}/. `make run` runs PROFILE (default: default);
# report and archive take PROFILE, or else the one profile with results (refusing if several).
PROFILES := quick default paper
RESULT_PROFILES := $(foreach p,$(PROFILES),$(if $(wildcard results/$(p)/config.yaml),$(p)))
ifeq ($(origin PROFILE),undefined)
  RUN_PROFILE := default
  ifeq ($(words $(RESULT_PROFILES)),0)
    STUDY_PROFILE := default
  else ifeq ($(words $(RESULT_PROFILES)),1)
    STUDY_PROFILE := $(RESULT_PROFILES)
  endif
else
  RUN_PROFILE := $(PROFILE)
  STUDY_PROFILE := $(PROFILE)
endif
need_profile = $(if $(STUDY_PROFILE),,$(error results of several profiles exist \
  ($(strip $(RESULT_PROFILES))); name one: make $@ PROFILE=$(firstword $(RESULT_PROFILES))))

.PHONY: run test test-fast lint format bench bench-trim bench-threads report archive clean-results env help test-slurm \
	test-slow unlock time-study test-chaos

help:
	@echo "make run      - create .venv if missing and run the study (Snakemake, all cores;"
	@echo "                PROFILE=quick first; on 2 cores the default ca line took 20 min, README)"
	@echo "make test     - run the test suite (what CI runs)"
	@echo "make test-fast - unit and verification tests: no subprocess trims, no Snakemake (< 2 min)"
	@echo "make lint     - ruff check and format check"
	@echo "make bench    - run the benchmarks, write docs/performance.md"
	@echo "make bench-trim - CPU time of a cold free-wake trim and of sweep cases (default profile)"
	@echo "make bench-threads - a small sweep as 2 jobs x 1 thread and 1 job x 2 threads"
	@echo "make report   - run the study if needed, then its HTML report (results/PROFILE/report.html)"
	@echo "make archive  - tarball of results/PROFILE with a manifest (hashes, config, versions, git)"
	@echo "make test-slurm - the quick study through SLURM on a one-node local cluster (root)"
	@echo "make test-slow  - the slow tests (pytest -m slow)"
	@echo "make test-chaos - 20 SIGKILLs of a reduced study, each followed by the recovery;"
	@echo "                  compares with an uninterrupted run (docs/reliability.md)"
	@echo "make unlock   - remove a stale Snakemake lock after a hard kill (kill -9, power loss)"
	@echo "make time-study - time the study from scratch (PROFILE=quick), bench/study_timing.json"

env: $(STAMP)

$(STAMP): requirements.lock pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade "pip==26.3"
	$(BIN)/python -m pip install --quiet -r requirements.lock
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	@touch $(STAMP)

# The study's jobs run in a job server that has imported rotorcore once (rotorcore/jobserver.py,
# docs/performance.md "The job server"); JOBSERVER=0 runs each job in its own process.
JOBSERVER ?= 1
ifeq ($(JOBSERVER),1)
  WITH_JOBSERVER = $(BIN)/python -m rotorcore.jobserver run --log results/$(1)/logs/jobserver.jsonl --
endif
# Byte-compiled modules for the job processes (where PYTHONDONTWRITEBYTECODE is set, every
# process would otherwise compile rotorcore's sources again: 0.3 s each)
PYC = $(BIN)/python -m compileall -q rotorcore > /dev/null 2>&1 || true

run: $(STAMP)
	@$(PYC)
	$(call WITH_JOBSERVER,$(RUN_PROFILE)) $(BIN)/snakemake --cores $(CORES) --config profile=$(RUN_PROFILE) --rerun-triggers mtime params input code $(SNAKE_ARGS)

test: $(STAMP)
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadfile

test-fast: $(STAMP)
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadfile -m "not integration and not slow"

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: $(STAMP)
	$(BIN)/ruff check --fix .
	$(BIN)/ruff format .

bench: $(STAMP)
	$(BIN)/python bench/run.py

bench-trim: $(STAMP)
	$(BIN)/python bench/bench_trim_cpu.py --profile $(RUN_PROFILE) --jobserver

bench-threads: $(STAMP)
	$(BIN)/python bench/bench_threads.py --profile quick

report: $(STAMP)
	$(need_profile)
	@$(PYC)
	$(call WITH_JOBSERVER,$(STUDY_PROFILE)) $(BIN)/snakemake --cores $(CORES) --config profile=$(STUDY_PROFILE) --rerun-triggers mtime params input code $(SNAKE_ARGS)
	$(BIN)/snakemake --cores $(CORES) --config profile=$(STUDY_PROFILE) $(SNAKE_ARGS) --report results/$(STUDY_PROFILE)/report.html

ARCHIVE ?= results/archive/rotorcore-results-$(STUDY_PROFILE).tar.gz
archive: $(STAMP)
	$(need_profile)
	$(BIN)/rotorcore archive results/$(STUDY_PROFILE) --config results/$(STUDY_PROFILE)/config.yaml \
	  config/config.yaml config/rotors/xh59a.yaml -o $(ARCHIVE)

unlock: $(STAMP)
	$(BIN)/snakemake --cores 1 --config profile=$(RUN_PROFILE) --unlock

test-slow: $(STAMP)
	ROTORCORE_SLOW=1 $(BIN)/python -m pytest -q -m slow

test-chaos: $(STAMP)
	$(BIN)/python tools/chaos.py --kills 20 --markdown

time-study: $(STAMP)
	$(BIN)/python bench/bench_study.py --measure $(RUN_PROFILE)

test-slurm: $(STAMP)
	profiles/slurm/localcluster.sh install
	profiles/slurm/localcluster.sh start
	profiles/slurm/run-quick-study.sh; status=$$?; profiles/slurm/localcluster.sh stop; \
	  exit $$status

clean-results:
	rm -rf results/*/ results/*.json results/*.csv results/*.h5 .snakemake
