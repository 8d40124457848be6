"""The start-up cache (pupper_bt.cache) is never trusted blindly: a missing, stale, corrupt or
foreign file is rebuilt, and the rule parser decides exactly as it does without a cache."""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys
from pathlib import Path

import pytest

from pupper_bt import cache
from tests.conftest import ROOT, subprocess_env


class Builder:
    def __init__(self, value: object):
        self.value, self.calls = value, 0

    def __call__(self) -> object:
        self.calls += 1
        return self.value


@pytest.fixture
def cache_dir(tmp_path, monkeypatch) -> Path:
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path / "cache"))
    return tmp_path / "cache"


def test_a_value_is_built_once_then_read_back(cache_dir):
    build = Builder({"lists": (1, 2, ("a", None))})
    assert cache.cached("thing", key=(b"input",), build=build) == build.value
    assert cache.cached("thing", key=(b"input",), build=build) == build.value
    assert build.calls == 1
    assert (cache_dir / "thing.pickle").stat().st_mode & 0o077 == 0  # the user's alone


def test_a_changed_input_is_a_new_key(cache_dir):
    old, new = Builder("old"), Builder("new")
    cache.cached("thing", key=(b"grammar v1",), build=old)
    assert cache.cached("thing", key=(b"grammar v2",), build=new) == "new"
    # Length-prefixed parts: moving a byte from one input to the next is a different key too.
    assert cache.cached("thing", key=(b"grammar v", b"2"), build=Builder("split")) == "split"
    assert cache.cached("thing", key=(b"grammar v", b"2"), build=Builder("again")) == "split"


@pytest.mark.parametrize("damage", ["flip a payload byte", "truncate", "garbage", "empty"])
def test_a_corrupt_file_is_rebuilt_and_rewritten(cache_dir, caplog, damage):
    cache.cached("thing", key=(b"k",), build=Builder(list(range(100))))
    path = cache_dir / "thing.pickle"
    data = path.read_bytes()
    damaged = {"flip a payload byte": data[:-5] + bytes([data[-5] ^ 0x01]) + data[-4:],
               "truncate": data[: len(data) // 2], "garbage": b"\x80\x05not a pickle\n\x00",
               "empty": b""}[damage]
    path.write_bytes(damaged)
    rebuilt = Builder(list(range(100)))
    with caplog.at_level(logging.DEBUG, logger="pupper_bt"):
        assert cache.cached("thing", key=(b"k",), build=rebuilt) == list(range(100))
    assert rebuilt.calls == 1
    assert "thing.pickle" in caplog.text
    assert path.read_bytes() == data  # rewritten whole


def test_a_file_others_may_write_is_not_read(cache_dir, caplog):
    cache.cached("thing", key=(b"k",), build=Builder("mine"))
    path = cache_dir / "thing.pickle"
    os.chmod(path, 0o666)
    planted = Builder("derived again")
    with caplog.at_level(logging.INFO, logger="pupper_bt"):
        assert cache.cached("thing", key=(b"k",), build=planted) == "derived again"
    assert planted.calls == 1 and "writable by others" in caplog.text


def test_off_and_unwritable_mean_no_cache(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.CACHE_ENV, "off")
    build = Builder("v")
    cache.cached("thing", key=(b"k",), build=build)
    cache.cached("thing", key=(b"k",), build=build)
    assert build.calls == 2 and cache.cache_dir() is None
    blocker = tmp_path / "a file"
    blocker.write_text("not a directory")
    monkeypatch.setenv(cache.CACHE_ENV, str(blocker / "cache"))
    assert cache.cached("thing", key=(b"k",), build=Builder("still works")) == "still works"


def test_the_default_place_follows_xdg(monkeypatch, tmp_path):
    monkeypatch.delenv(cache.CACHE_ENV, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache.cache_dir() == tmp_path / "pupper_bt"


# Every corpus utterance read by a fresh process, as the CLI reads it: the decision (commands,
# refusal, verified) printed one JSON line each.
_DECIDE = """
import json, sys
from pupper_bt import RuleParser, load_config
from tests.corpora.natural import natural_cases, borderline_cases
from tests.corpora.redteam import unsafe_cases, safe_cases
config = load_config()
rules = RuleParser(config=config)
texts = [c.text for c in natural_cases() + borderline_cases() + unsafe_cases() + safe_cases()]
for text in texts:
    r = rules.parse(text)
    print(json.dumps([text, r.names, r.category, r.reason, r.verified, list(r.unknown)]))
print(json.dumps(["config", config.allowed, config.max_commands, sorted(config.robots)]))
"""


def _decisions(cache_path: Path | str) -> list[str]:
    done = subprocess.run([sys.executable, "-c", _DECIDE], cwd=ROOT, capture_output=True, text=True,
                          env=subprocess_env(PUPPER_BT_CACHE=str(cache_path)), timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout.splitlines()


def test_decisions_are_the_same_cold_warm_corrupt_and_stale(tmp_path):
    where = tmp_path / "cache"
    reference = _decisions("off")
    assert len(reference) > 1000
    assert _decisions(where) == reference  # cold: builds every entry
    files = sorted(where.glob("*.pickle"))
    assert {f.name.split("-")[0].split(".")[0] for f in files} >= {"grammar", "commandconfig"}
    assert _decisions(where) == reference  # warm: reads them back
    for f in files:  # corrupt every payload (the header's hash no longer matches)
        data = f.read_bytes()
        f.write_bytes(data[:-1] + bytes([data[-1] ^ 0xFF]))
    assert _decisions(where) == reference
    for f in files:  # stale: made for other inputs
        data = f.read_bytes()
        f.write_bytes(b"0" * 64 + data[64:])
    assert _decisions(where) == reference
    assert all(f.read_bytes()[:64] != b"0" * 64 for f in files)  # rebuilt and rewritten


def test_the_cli_answer_is_the_same_with_and_without_the_cache(tmp_path):
    def run(cache_path: str) -> dict:
        done = subprocess.run(
            [sys.executable, "-m", "pupper_bt.run", "--dry-run", "--json", "--no-history",
             "--text", "turn left and sit"], cwd=ROOT, capture_output=True, text=True, timeout=120,
            env=subprocess_env(PUPPER_BT_CACHE=cache_path))
        assert done.returncode == 0, done.stderr
        answer = json.loads(done.stdout)
        answer.pop("id", None)
        return answer

    cold = run(str(tmp_path / "c"))
    assert run(str(tmp_path / "c")) == cold == run("off")


def test_a_cached_automaton_reads_only_the_states_a_match_reaches_and_matches_the_same():
    """The automaton is pickled in blocks of states (grammar_match._BLOCK_STATES); a loaded one
    unpickles a block when a match first reaches it, and pickles whole again."""
    import pickle

    from pupper_bt.parsers.grammar import default_grammar
    from pupper_bt.parsers.grammar_match import compile_grammar

    built = compile_grammar(default_grammar())
    loaded = pickle.loads(pickle.dumps(built))
    assert all(block is not None for block in loaded._blocks)
    texts = ["turn left and sit", "walk forward 3 steps then wave", "sit, then 2 times turn right",
             "never mind", "do a backflip", "turn left and sit banana"]
    for text in texts:
        assert loaded.match(text.split()) == built.match(text.split())
    left = sum(block is not None for block in loaded._blocks)
    assert 0 < left < len(loaded._blocks)  # some blocks were read, most were never needed
    again = pickle.loads(pickle.dumps(loaded))  # a partly read automaton pickles all its states
    assert again._eps == [None] * built.states
    assert [again.match(t.split()) for t in texts] == [built.match(t.split()) for t in texts]
    assert [again._epsilons(s) for s in range(built.states)] == built._eps
    assert [again._tokens(s) for s in range(built.states)] == built._tok
