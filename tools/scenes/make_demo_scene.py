#!/usr/bin/env python3
"""Writes data/scenes/demo.mimic: the default face through the paper's expressions.

The shot follows the paper's figures 10-16 in order (neutral, disgust, surprise, happiness 1
and 2, scepticism, "really?") and back to neutral, each expression reached in RAMP seconds and
held for HOLD, while the face ages from 30 to 70 (eq. 10: its wrinkles deepen as it goes).
The expressions' action amplitudes are read from the reference mask, so the scene stays in
step with data/masks/reference.json. Stdlib only; rerun after editing the mask's expressions.
"""
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
MASK = os.path.join(ROOT, "data", "masks", "reference.json")
OUT = os.path.join(ROOT, "data", "scenes", "demo.mimic")

SEQUENCE = ["neutral", "disgust", "surprise", "happiness_1", "happiness_2", "scepticism",
            "really", "neutral"]
FPS = 24.0
LEAD_IN = 0.5  # seconds of neutral before the first change
RAMP = 0.45    # seconds from one expression to the next
HOLD = 0.8     # seconds each expression is held (long enough for the skin to settle)
AGE_FROM, AGE_TO = 30.0, 70.0


def r(x):
    return round(x, 4)


def format_scene(scene):
    """Indented JSON with each key on one line, so that the file reads like a dope sheet."""
    head = {k: v for k, v in scene.items() if k != "channels"}
    lines = json.dumps(head, indent=2)[:-2].splitlines()
    lines[-1] += ","
    lines.append('  "channels": [')
    for i, c in enumerate(scene["channels"]):
        keys = ",\n".join("      " + json.dumps(k) for k in c["keys"])
        sep = "," if i + 1 < len(scene["channels"]) else ""
        lines.append('    {"target": %s, "keys": [\n%s\n    ]}%s' % (json.dumps(c["target"]), keys, sep))
    lines.append("  ]")
    lines.append("}")
    return "\n".join(lines)


def main():
    with open(MASK) as f:
        expressions = json.load(f)["expressions"]
    actions = sorted({a for e in SEQUENCE for a in expressions[e]})
    # (time, expression) at which each expression is fully reached and then left.
    segments = []
    t = LEAD_IN
    for name in SEQUENCE[1:]:
        segments.append((t, t + RAMP, t + RAMP + HOLD, name))
        t += RAMP + HOLD
    end = t
    channels = []
    for a in actions:
        keys = [{"t": 0.0, "v": 0.0}]
        previous = 0.0
        for start, reached, leave, name in segments:
            value = float(expressions[name].get(a, 0.0))
            if value == previous:
                continue  # no change: the curve holds
            if keys[-1]["t"] < start:
                keys.append({"t": r(start), "v": previous})
            keys.append({"t": r(reached), "v": value})
            previous = value
        channels.append({"target": "action:" + a, "keys": keys})
    channels.append({"target": "age", "keys": [
        {"t": 0.0, "v": AGE_FROM, "interpolation": "linear"}, {"t": r(end), "v": AGE_TO}]})
    scene = {
        "format": "mimic-scene",
        "version": 1,
        "camera": {"yaw": 12.0, "pitch": 4.0, "distance": "auto", "fov": 30.0},
        "fps": FPS,
        "frames": [1, int(round(end * FPS))],
        "channels": channels,
    }
    text = format_scene(scene)
    tmp = OUT + ".tmp"
    with open(tmp, "w") as f:
        f.write(text + "\n")
    os.replace(tmp, OUT)
    print(f"{OUT}: {len(channels)} channels, frames 1-{scene['frames'][1]} at {FPS:g} fps")


if __name__ == "__main__":
    main()
