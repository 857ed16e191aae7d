# One entry point: install / lint / test / bench / run. Everything goes into .venv.
VENV ?= .venv
PY := $(VENV)/bin/python
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install system-deps services lint test test-fast plain-install bench run serve clean

install: $(STAMP)

$(STAMP): pyproject.toml
	python3 -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q torch==2.13.0
	$(BIN)/pip install -q -e ".[dev]"
	$(BIN)/unfasten golden warm
	touch $(STAMP)

# Headless Chromium for the viewer's browser tests (Debian packages; root on these machines).
system-deps:
	@command -v chromium >/dev/null 2>&1 || { apt-get update -qq && apt-get install -y -qq chromium chromium-driver >/dev/null; }

# PostgreSQL and Redis run on every machine of this kind; start them if they are down.
services:
	@pg_isready -h 127.0.0.1 -p 5432 -q || pg_ctlcluster --skip-systemctl-redirect $$(ls /etc/postgresql) main start || true
	@redis-cli -h 127.0.0.1 ping >/dev/null 2>&1 || redis-server --daemonize yes --bind 127.0.0.1 --port 6379 --save "" --appendonly no >/dev/null || true

lint: install
	$(BIN)/ruff check domain planner primitives predicates sim api tests
	$(BIN)/mypy
	$(BIN)/lint-imports

test: install system-deps services lint
	$(BIN)/pytest -W error

# Unit tests only: no physics rollouts, browser, benchmark or PostgreSQL; starts no service.
test-fast: install
	$(BIN)/pytest -W error -m "not slow and not browser and not bench and not postgres"

# The front door on a plain install (no dev extras), in a fresh venv: every non-bench command runs.
PLAIN ?= $(or $(TMPDIR),/tmp)/unfasten-plain
plain-install:
	rm -rf $(PLAIN) && python3 -m venv $(PLAIN)
	$(PLAIN)/bin/pip install -q --upgrade pip
	$(PLAIN)/bin/pip install -q torch==2.13.0
	$(PLAIN)/bin/pip install -q .
	cd $(PLAIN) && bin/unfasten --help >/dev/null
	cd $(PLAIN) && bin/unfasten scenarios >/dev/null
	cd $(PLAIN) && bin/unfasten plan $(CURDIR)/tests/api/data/ipc/gripper/domain.pddl \
		$(CURDIR)/tests/api/data/ipc/gripper/prob01.pddl --json
	cd $(PLAIN) && bin/unfasten run m10_single --trace $(PLAIN)/m10_single.json --json

bench: install
	$(BIN)/unfasten bench planner

run: install
	$(BIN)/unfasten run pack16 --trace runs/pack16.json

serve: install
	$(BIN)/unfasten serve

clean:
	rm -rf $(VENV) runs .pytest_cache .mypy_cache .ruff_cache
