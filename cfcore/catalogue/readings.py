"""The thesis's other readings: where it contradicts itself, the value the catalogue did not take.

Each `Reading` is data: the scene it belongs to, a name, the thesis statement it follows (body
table/equation/figure numbers) and its changes in scene-file keys (`cfcore.scene_file`), e.g.
{"domain": {"size": [0.1]}}. Tables merge key by key; an array of tables ("source",
"boundary") merges entry by entry when the lengths agree and is replaced otherwise.
`apply_reading` builds the scene under that reading and validates it by the file rules.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from cfcore.scene import Scene, SceneError


@dataclass(frozen=True)
class Reading:
    """One alternative reading of a self-contradicting thesis value."""

    scene: str
    name: str
    follows: str  # the thesis statement this reading takes, e.g. "Table 5 (length 100 mm)"
    changes: dict = field(default_factory=dict)


def merge(base, changes):
    """`changes` laid over `base` (dicts by key, equal-length lists of dicts by entry)."""
    if isinstance(base, dict) and isinstance(changes, dict):
        out = dict(base)
        for key, value in changes.items():
            out[key] = merge(base[key], value) if key in base else value
        return out
    if (isinstance(base, list) and isinstance(changes, list) and len(base) == len(changes)
            and all(isinstance(x, dict) for x in base + changes)):
        return [merge(b, c) for b, c in zip(base, changes, strict=True)]
    return changes


def apply_reading(scene: Scene, reading: Reading) -> Scene:
    """`scene` under `reading` (its notes gain one line naming the reading)."""
    from cfcore.scene_file import scene_from_dict, scene_to_dict

    if reading.scene != scene.id:
        raise SceneError(f"reading {reading.name!r} belongs to {reading.scene!r}, "
                         f"not {scene.id!r}")
    d = merge(scene_to_dict(scene), reading.changes)
    d["notes"] = list(d["notes"]) + [f"run under the reading '{reading.name}': "
                                     f"{reading.follows}"]
    return scene_from_dict(d)
