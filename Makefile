# Every target sets itself up on a fresh machine (Python 3.11): a venv in .venv with the project.
VENV ?= .venv
BIN = $(VENV)/bin

.PHONY: setup run test bench book lint clean

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	python3 -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e ".[dev]"
	touch $@

run: setup            ## chapter 2 experiment 1 (Fig. 2.4-2.8), prints its summary table
	$(BIN)/ailc run chapter2

test: setup           ## lint and the layers, then the whole test suite: on both cores, then the serial tests alone
	$(BIN)/ruff check .
	$(BIN)/lint-imports
	$(BIN)/pytest -q -n 2 --dist loadfile -m "not serial"
	$(BIN)/pytest -q -m serial

bench: setup          ## per-iteration wall time and steps/s of the compiled core
	$(BIN)/python benchmarks/bench.py

book: setup           ## every experiment of the book, its figures, tables and claims
	$(BIN)/ailc book

lint: setup
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

clean:
	rm -rf outputs multirun .pytest_cache
