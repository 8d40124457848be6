"""The lab's route map (issue 11, item 9): the top README points to it, and every command the
handout gives has a row in llm_lab/README.md's table, with both routes filled in."""

from __future__ import annotations

import re

from tests.conftest import ROOT

LAB_README = (ROOT / "llm_lab" / "README.md").read_text(encoding="utf-8")
# The commands the handout (shared/seeds/000_efd57bb067c73beb.txt) tells students to run.
HANDOUT_COMMANDS = [
    "unzip llm_lab.zip", "lsb_release -a", "sudo apt install software-properties-common",
    "ros2-apt-source.deb", "sudo apt install ros-jazzy-desktop", "source /opt/ros/jazzy/setup.bash",
    "ros2 --help", "cd ~/lab_9_fall_2025", "colcon build --packages-select llm_pupper_sim",
    "python3 -m venv --system-site-packages .venv",
    "python -m pip install requests sounddevice scipy faster-whisper", "import rclpy",
    "ollama serve", "export OLLAMA_URL", "python3 run_karel_test.py", "nano commands_config.json",
    "nano command_parser.py", "python3 run_mock_pipeline.py", "nano llm_prompt.txt", "nano real_llm.py",
    "ros2 launch llm_pupper_sim pupper_sim.launch.py", "ros2 topic list",
    "ros2 topic pub --rate 10 /cmd_vel", "ros2 topic pub --once /pupper/high_level_command",
    "python run_sim_llm_pipeline.py", "python run_voice_sim_pipeline.py", "nano llm_lab/karel_pupper.py",
    "ls /opt/ros",
]


def table_rows():
    start = LAB_README.index("## Handout step -> command here")
    section = LAB_README[start:].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("| ")]
    return [[c.strip() for c in re.split(r"(?<!\\)\|", row)[1:-1]] for row in rows[1:]]


def test_top_readme_points_to_the_lab():
    top = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()[:5]
    assert any("Doing the lab? Start at" in line and "llm_lab/README.md" in line for line in top)


def test_every_handout_command_has_a_row_with_both_routes():
    rows = table_rows()
    assert all(len(row) == 3 and row[1] and row[2] for row in rows), rows
    steps = " ".join(row[0] for row in rows)
    missing = [c for c in HANDOUT_COMMANDS if c not in steps]
    assert missing == []


def test_the_files_the_lab_readme_names_exist():
    for name in re.findall(r"`((?:run_|real_|ros2_|command_|karel_|mock_)\w+\.py|requirements\.txt)`", LAB_README):
        assert (ROOT / "llm_lab" / name).is_file(), name
    requirements = (ROOT / "llm_lab" / "requirements.txt").read_text()
    for package in ("requests", "sounddevice", "scipy", "faster-whisper", "-e ..[voice]"):
        assert package in requirements.splitlines()


def test_the_lab_copies_are_the_packaged_files():
    for lab, packaged in (("commands_config.json", "commands_config.json"),
                          ("llm_prompt.template.txt", "llm_prompt.txt")):
        assert (ROOT / "llm_lab" / lab).read_bytes() == (ROOT / "pupper_bt" / packaged).read_bytes(), lab
