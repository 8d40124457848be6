"""Generated test corpora (seeded, deterministic): red-team requests and perturbed case tables.

Importable from tests (``from tests.corpora.redteam import unsafe_cases``) and from bench/ scripts,
which put the checkout's root on ``sys.path``. Pure Python, no third-party imports.
"""
