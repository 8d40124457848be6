"""The lab's report tables from real runs: mock parser vs real LLM, written to outputs/.

    python3 run_evaluation.py                       # default cases, Ollama as the real LLM
    python3 run_evaluation.py --cases my_cases.csv  # CSV with header: command,expected
    python3 run_evaluation.py --voice               # + the spoken table (espeak-ng speech)
    python3 run_evaluation.py --backend ros2        # + what the ROS 2 simulator did

Every option of `python -m pupper_bt.evaluate --help` works here too.
"""

import sys

import _pupper_path  # noqa: F401
from pupper_bt.evaluate.__main__ import main

from _pupper_path import CONFIG_PATH, LAB, PROMPT_PATH

if __name__ == "__main__":
    argv = sys.argv[1:]
    if "--out" not in argv:
        argv += ["--out", str(LAB / "outputs")]
    if "--config" not in argv:
        argv += ["--config", str(CONFIG_PATH)]
    if "--prompt" not in argv and PROMPT_PATH.exists():
        argv += ["--prompt", str(PROMPT_PATH)]
    sys.exit(main(argv))
