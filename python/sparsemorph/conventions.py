"""Face-tracker coefficients to an asset's weights.

- ARKit (Apple): 52 camelCase names ("eyeBlinkLeft", ..., "tongueOut"), values 0..1.
- MediaPipe Face Landmarker: 52 scores, the first `_neutral` (ignored), then the 51 ARKit names
  but `tongueOut` in alphabetical order; a list is taken by position, a dict by name.
- NVIDIA Audio2Face-3D: PascalCase names ("JawOpen"); its CSV has a `timeCode` column and one
  `blendShapes.<Name>` column per shape.
Names match an asset's targets with case, separators and the side's spelling ignored:
"eyeBlinkLeft", "EyeBlinkLeft", "eye_blink_L" and "eyeBlink.L" are one name.
"""
import csv
import re

import numpy as np

ARKIT_NAMES = [
    "eyeBlinkLeft", "eyeLookDownLeft", "eyeLookInLeft", "eyeLookOutLeft", "eyeLookUpLeft", "eyeSquintLeft",
    "eyeWideLeft", "eyeBlinkRight", "eyeLookDownRight", "eyeLookInRight", "eyeLookOutRight", "eyeLookUpRight",
    "eyeSquintRight", "eyeWideRight", "jawForward", "jawLeft", "jawRight", "jawOpen", "mouthClose", "mouthFunnel",
    "mouthPucker", "mouthLeft", "mouthRight", "mouthSmileLeft", "mouthSmileRight", "mouthFrownLeft",
    "mouthFrownRight", "mouthDimpleLeft", "mouthDimpleRight", "mouthStretchLeft", "mouthStretchRight",
    "mouthRollLower", "mouthRollUpper", "mouthShrugLower", "mouthShrugUpper", "mouthPressLeft", "mouthPressRight",
    "mouthLowerDownLeft", "mouthLowerDownRight", "mouthUpperUpLeft", "mouthUpperUpRight", "browDownLeft",
    "browDownRight", "browInnerUp", "browOuterUpLeft", "browOuterUpRight", "cheekPuff", "cheekSquintLeft",
    "cheekSquintRight", "noseSneerLeft", "noseSneerRight", "tongueOut",
]
MEDIAPIPE_NAMES = ["_neutral"] + sorted(n for n in ARKIT_NAMES if n != "tongueOut")
CONVENTIONS = ("arkit", "mediapipe", "audio2face")


def _key(name):
    """One spelling for a name: the side spelled out, lower case, letters and digits only."""
    name = re.sub(r"[_.\-\s]([LlRr])$", lambda m: "Left" if m.group(1) in "Ll" else "Right", name.strip())
    return re.sub(r"[^0-9a-z]", "", name.lower())


def match_name(name, names):
    """The one of `names` that `name` spells (case, separators and the side's spelling ignored),
    else None. An exact match wins; two names that differ only so match neither."""
    if name in names:
        return name
    found = [n for n in dict.fromkeys(names) if _key(n) == _key(name)]
    return found[0] if len(found) == 1 else None


def weights_from(coefficients, asset, convention="arkit"):
    """A weight array in asset.target_names order from a dict of name -> value (any convention),
    or a list of scores by position (MediaPipe's 52, ARKit's 52 in ARKIT_NAMES order). Targets the
    coefficients do not name get 0; names the asset does not have raise ValueError listing them."""
    if convention not in CONVENTIONS:
        raise ValueError(f"weights_from: unknown convention '{convention}' ({', '.join(CONVENTIONS)})")
    if not isinstance(coefficients, dict):
        scores = np.asarray(coefficients, dtype=np.float64).ravel()
        names = {"mediapipe": MEDIAPIPE_NAMES, "arkit": ARKIT_NAMES}.get(convention)
        if names is None:
            raise ValueError("weights_from: audio2face coefficients come by name (a dict)")
        if scores.size != len(names):
            raise ValueError(f"weights_from: {convention} gives {len(names)} scores, not {scores.size}")
        coefficients = dict(zip(names, scores.tolist()))
    targets = asset.target_names
    index = {_key(t): i for i, t in enumerate(targets)}
    weights = np.zeros(len(targets), dtype=np.float32)
    unknown = []
    for name, value in coefficients.items():
        if convention == "mediapipe" and name == "_neutral":
            continue
        value = float(value)
        if not np.isfinite(value):
            raise ValueError(f"weights_from: the value of '{name}' is not finite")
        i = index.get(_key(name))
        if i is None:
            unknown.append(name)
        else:
            weights[i] = value
    if unknown:
        shown = ", ".join(targets[:8]) + (f" and {len(targets) - 8} more" if len(targets) > 8 else "")
        raise ValueError(f"{asset.path}: no target for {', '.join(unknown)} (targets: {shown})")
    return weights


def read_number_csv(path):
    """A CSV of named columns of numbers: (header, rows), rows a list of (line, values). The one
    reader of the tools' CSVs (Audio2Face's, the dataset's poses). A missing file raises
    FileNotFoundError; an unreadable one, an empty or duplicated column name, a short row or a
    value that is not a number ValueError naming the file and line."""
    try:
        with open(path, newline="") as f:
            lines = [(n, r) for n, r in enumerate(csv.reader(f), start=1) if r]
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: cannot open the file (no such file)") from None
    except OSError as e:
        raise ValueError(f"{path}: cannot be read ({e.strerror})") from None
    except (UnicodeDecodeError, csv.Error) as e:
        raise ValueError(f"{path}: not a CSV file ({e})") from None
    if not lines:
        raise ValueError(f"{path}: no header")
    header = [h.strip() for h in lines[0][1]]
    seen = {}
    for c, h in enumerate(header):
        if not h:
            raise ValueError(f"{path}:1: column {c + 1} has no name (an index column? write the CSV without it)")
        if h in seen:
            raise ValueError(f"{path}:1: columns {seen[h] + 1} and {c + 1} are both '{h}'")
        seen[h] = c
    rows = []
    for line, row in lines[1:]:
        if len(row) != len(header):
            raise ValueError(f"{path}:{line}: {len(row)} values for {len(header)} columns")
        try:
            rows.append((line, [float(v) for v in row]))
        except ValueError:
            raise ValueError(f"{path}:{line}: not a row of numbers") from None
    return header, rows


def read_audio2face_csv(path):
    """An Audio2Face-3D CSV: (times, frames), times a float64 array and frames a list of dicts
    of shape name -> value, one per row (the `blendShapes.` prefix dropped)."""
    header, rows = read_number_csv(path)
    if "timeCode" not in header:
        raise ValueError(f"{path}: no timeCode column: not an Audio2Face CSV")
    shapes = [(c, h[len("blendShapes."):]) for c, h in enumerate(header) if h.startswith("blendShapes.")]
    if not shapes:
        raise ValueError(f"{path}: no blendShapes.<Name> columns")
    t = header.index("timeCode")
    return np.asarray([r[t] for _, r in rows]), [{name: r[c] for c, name in shapes} for _, r in rows]
