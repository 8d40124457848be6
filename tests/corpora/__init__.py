"""Generated test corpora (seeded, deterministic): red-team requests and perturbed case tables.

Importable from tests (``from tests.corpora.redteam import unsafe_cases``) and from bench/ scripts,
which put the checkout's root on ``sys.path``. Pure Python; the one optional import is PyYAML, to
read the grammar's lists (``inventory.py``) when ``pupper_bt/data/grammar.yaml`` exists.
"""
