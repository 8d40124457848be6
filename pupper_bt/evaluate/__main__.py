"""``python -m pupper_bt.evaluate``: the launcher of the lab's report tables (composition root).

It reads the options, builds the parsers, writes the tables the library parts make
(:mod:`pupper_bt.evaluate` for the text table, :mod:`pupper_bt.evaluate.live` for the voice and
simulator ones) and says what it wrote. Kept out of the library modules so they import no launcher
and none imports another back.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path
from typing import Sequence

from ..clock import wall_time_iso
from ..commands import load_config
from ..errors import PupperError
from ..hints import accept_flags
from ..parsers import PARSERS, make_parser
from . import (DEFAULT_CASES, TextRow, evaluate_text, load_cases, real_robot_table, run_header,
               text_table)

__all__ = ["main", "build_arg_parser", "DEFAULT_OUT"]

DEFAULT_OUT = Path("llm_lab") / "outputs"


def _llm_failures(rows: Sequence[TextRow]) -> int:
    return sum(1 for row in rows if row.llm.commands is None)


def _write(out_dir: Path, stem: str, markdown: str, rows: list[list[str]], title: str,
           header: str = "", incomplete: bool = False) -> list[Path]:
    out_dir.mkdir(parents=True, exist_ok=True)
    if incomplete:  # never replace a table from a run whose model answered with one that failed
        stem += ".incomplete"
        header = ("**Incomplete: the model failed on some or all rows; the previous table, if any, "
                  "was kept.**\n\n" + header)
    md_path, csv_path = out_dir / f"{stem}.md", out_dir / f"{stem}.csv"
    md_path.write_text(f"# {title}\n\n{header}{markdown}", encoding="utf-8")
    with csv_path.open("w", newline="", encoding="utf-8") as handle:
        csv.writer(handle).writerows(rows)
    return [md_path, csv_path]


def build_arg_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m pupper_bt.evaluate", description="The lab's report tables, generated from real runs through the safety guard.")
    p.add_argument("--cases", type=Path, default=DEFAULT_CASES, help="CSV with header command,expected")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help="where the tables go (default llm_lab/outputs)")
    p.add_argument("--llm", choices=[n for n in PARSERS if n != "mock"], default="ollama",
                   help="the 'real LLM' parser (default ollama; rules for an offline comparison)")
    p.add_argument("--prompt", type=Path, dest="prompt_path")
    p.add_argument("--model")
    p.add_argument("--llm-url", dest="url")
    p.add_argument("--config", type=Path)
    p.add_argument("--voice", action="store_true", help="add the spoken table (espeak-ng or --wav-dir)")
    p.add_argument("--wav-dir", type=Path, help="wav files named after the cases (e.g. turn_left_and_sit.wav)")
    p.add_argument("--espeak-voice", default="en-us")
    p.add_argument("--whisper-model")
    p.add_argument("--backend", choices=["mock", "sim", "ros2"], default="mock",
                   help="sim (in-process) or ros2 (start python -m pupper_bt.sim first) adds what "
                        "the simulator did, with a path plot per row in OUT/plots/")
    p.add_argument("--namespace", default="")
    return p


def main(argv: list[str] | None = None) -> int:
    arg_parser = build_arg_parser()
    args = arg_parser.parse_args(argv)
    accept_flags(arg_parser)  # library hints may name these flags, and no others
    try:
        config = load_config(args.config)
        cases = load_cases(args.cases, config=config)
        options = {k: v for k, v in (("prompt_path", args.prompt_path), ("model", args.model),
                                     ("url", args.url)) if v is not None}
        llm = make_parser(args.llm, config=config, **options)
        mock = make_parser("mock", config=config)  # the baseline spots only what the config allows
        header = run_header(llm, backend=args.backend, cases=args.cases, date=wall_time_iso())
        rows = evaluate_text(cases, mock=mock, llm=llm, config=config)
        failures = _llm_failures(rows)
        markdown, table, accuracy = text_table(rows)
        written = _write(args.out, "parser_comparison", markdown, table, "Parser comparison", header,
                         incomplete=failures > 0)
        print(header + markdown)
        if failures == len(rows):
            print(f"error: {llm.name} failed on every row ({rows[-1].llm.error}); the table was written "
                  f"beside the old one as {written[0]}", file=sys.stderr)
            return 1
        if args.voice or args.backend in ("sim", "ros2"):
            from .live import run_live_tables  # lazy: speech model, rclpy

            for stem, table_md, table_rows, title in run_live_tables(cases, args=args, llm=llm, config=config):
                bad = any(cell.startswith("(") and "failed" in cell for row in table_rows[1:] for cell in row)
                written += _write(args.out, stem, table_md, table_rows, title, header, incomplete=bad)
                print(table_md)
                if stem == "voice_pipeline":
                    robot_md, robot_rows = real_robot_table(table_rows)
                    written += _write(args.out, "real_robot", robot_md, robot_rows,
                                      "Real robot (fill in the last column under supervision)", header,
                                      incomplete=bad)
    except PupperError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if failures:
        print(f"warning: {llm.name} failed on {failures} of {len(rows)} rows: wrote the tables beside "
              "the old ones (*.incomplete.md)", file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in written), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
