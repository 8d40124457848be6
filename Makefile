# The two set-up commands of the README. Each installs what it needs (see scripts/setup.sh).
PY := .venv/bin/python

.PHONY: demo test bench clean renders

demo:
	@bash scripts/setup.sh core
	$(PY) -m pupper_bt.run --text "turn left and sit"

test:
	@bash scripts/setup.sh all
	$(PY) -m pytest -q

bench:
	@bash scripts/setup.sh all
	$(PY) bench/bench_startup.py
	$(PY) bench/bench_rules.py
	$(PY) bench/bench_grammar_match.py
	$(PY) bench/bench_parsers.py --parsers rules mock
	$(PY) bench/bench_speech.py
	$(PY) bench/bench_listen.py
	$(PY) bench/bench_listen.py --pin
	$(PY) bench/bench_stopwords.py
	$(PY) bench/bench_ros2.py
	$(PY) bench/bench_console.py
	$(PY) bench/bench_signals.py --runs 10
	$(PY) bench/bench_llm_deadline.py
	$(PY) bench/bench_lab_tools.py
	$(PY) bench/bench_safety.py
	$(PY) bench/bench_grammar.py
	$(PY) bench/bench_cascade.py

renders:
	@for t in trees/*.json; do $(PY) -m pupper_bt.run --tree $$t --dry-run --render $${t%.json}.dot -q --no-history; done

clean:
	rm -rf .venv .pytest_cache .hypothesis build *.egg-info
