"""Write the emulator's animation CSVs (pupper_bt/emulator/animations/).

The Pupper v3's recordings are GPL-3.0 data in its own repository, so the emulator ships
stand-ins: same file names (the names pupper_bt's config selects) and the same number of
keyframes as the robot's recording (which is what sets an animation's duration: 1 s blend +
frames / 40 fps), in the robot's CSV format, with a smooth made-up motion away from the standing
pose and back. Point ``python -m pupper_bt.emulator --animations DIR`` at the robot's
ros2_ws/src/animation_controller_py/launch/animations to use the real ones.

    python scripts/make_emulator_animations.py
"""

import json
import math
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "pupper_bt" / "emulator" / "animations"
PROFILE = json.loads((ROOT / "pupper_bt" / "emulator" / "pupper_v3.json").read_text())

# stem -> (keyframes in the robot's recording, how far each joint group moves at the peak:
# hips (_1), thighs (_2), knees (_3), front and back legs separately, in radians).
ANIMATIONS = {
    "sneeze_recording_2025-09-04_16-13-54_0": (14, (0.0, 0.2, -0.3, 0.0, 0.0, 0.0)),
    "pee2_recording_2025-10-22_17-41-45": (208, (0.0, 0.1, -0.1, 0.4, 0.6, -0.4)),
    "push_up_recording_2025-09-04_16-11-34_0": (352, (0.0, 0.6, -1.0, 0.0, 0.0, 0.0)),
    "lie_sit_lie_recording_2025-09-03_12-44-08_0": (374, (0.0, 0.5, -0.8, 0.0, 1.0, -1.4)),
    "stand_sit_stand_recording_2025-09-03_12-46-36_0": (394, (0.0, 0.1, -0.2, 0.0, 1.0, -1.4)),
    "stand_sit_shake_sit_stand_recording_2025-09-03_12-47-18_0":
        (507, (0.3, 0.6, -0.4, 0.0, 1.0, -1.4)),
}
FRAME_S = 1.0 / 40.0


def keyframe(frame: int, frames: int, peak: tuple[float, ...]) -> list[float]:
    """Standing at both ends, ``peak`` in the middle (a raised-cosine bump)."""
    bump = 0.5 - 0.5 * math.cos(2.0 * math.pi * frame / max(frames - 1, 1))
    out = []
    for name, standing in zip(PROFILE["joints"], PROFILE["default_joint_pos"]):
        back = name.startswith("leg_back")
        part = int(name[-1]) - 1  # _1 hip, _2 thigh, _3 knee
        side = -1.0 if name.split("_")[2] == "l" else 1.0
        delta = peak[part + (3 if back else 0)] * bump
        out.append(standing + delta * side)
    return out


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    joints = PROFILE["joints"]
    for stem, (frames, peak) in ANIMATIONS.items():
        lines = ["# pupper_bt emulator stand-in: synthetic keyframes, as many as the Pupper v3's "
                 "recording of this name (scripts/make_emulator_animations.py)",
                 ",".join(["timestamp_ns", "timestamp_sec", *joints])]
        for frame in range(frames):
            t_ns = int(round(frame * FRAME_S * 1e9))
            values = keyframe(frame, frames, peak)
            lines.append(",".join([str(t_ns), f"{t_ns / 1e9:.3f}", *(f"{v:.4f}" for v in values)]))
        (OUT / f"{stem}.csv").write_text("\n".join(lines) + "\n")
        print(f"{stem}: {frames} keyframes, {1.0 + frames / 40.0:.2f} s")


if __name__ == "__main__":
    main()
