"""The thesis scene catalogue (Henry 2018, chapters 5-7), one module per chapter, and ch3d.

Each scene carries the values the thesis body states, in SI units, with its body table,
equation and figure numbers in `thesis_ref` (the list of tables numbers them differently:
erratum E14) and a note on every choice where the thesis is silent or contradicts itself.
Where it contradicts itself the reading not taken is kept as data in `readings` (see
`cfcore.catalogue.readings`). Quasi-1D thesis strips are 1D intervals here.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from difflib import get_close_matches

from cfcore.catalogue import ch3d, ch5, ch6, ch7
from cfcore.catalogue.readings import Reading, apply_reading
from cfcore.scene import Scene, SceneError

__all__ = ["SceneCatalogue", "catalogue_entry_json", "Reading", "readings", "apply_reading"]
READINGS: tuple[Reading, ...] = ch5.READINGS + ch6.READINGS + ch7.READINGS


def readings(sid: str) -> tuple[Reading, ...]:
    """The other readings of scene `sid` (empty where the thesis does not contradict itself)."""
    return tuple(r for r in READINGS if r.scene == sid)


class SceneCatalogue:
    """The 33 thesis scenes by id, in chapter order, then the 3D scenes beyond the thesis."""

    def __init__(self) -> None:
        self._scenes = {s.id: s for s in ch5.scenes() + ch6.scenes() + ch7.scenes()
                        + ch3d.scenes()}

    def ids(self) -> tuple[str, ...]:
        """The scene ids, in catalogue order."""
        return tuple(self._scenes)

    def get(self, sid: str) -> Scene:
        """The scene of id `sid`; an unknown id raises SceneError with close matches."""
        if sid in self._scenes:
            return self._scenes[sid]
        close = get_close_matches(sid, self._scenes, n=3, cutoff=0.5)
        hint = f"close matches: {', '.join(close)}" if close else "see `verification list`"
        raise SceneError(f"unknown scene id {sid!r}; {hint}")

    def reading(self, sid: str, name: str) -> Scene:
        """Scene `sid` under its other reading `name` (a SceneError names the known ones)."""
        for r in readings(sid):
            if r.name == name:
                return apply_reading(self.get(sid), r)
        known = ", ".join(r.name for r in readings(sid)) or "none"
        raise SceneError(f"scene {sid!r} has no reading {name!r}; its readings: {known}")

    def __iter__(self) -> Iterator[Scene]:
        return iter(self._scenes.values())

    def __len__(self) -> int:
        return len(self._scenes)

    def __contains__(self, sid: object) -> bool:
        return sid in self._scenes


def catalogue_entry_json(scene: Scene) -> dict:
    """Summary row for `verification list --json`."""
    return {
        "id": scene.id, "title": scene.title, "chapter": scene.chapter, "model": scene.model,
        "dim": scene.dim, "shape": scene.domain.shape, "references": list(scene.references),
        "thesis_ref": scene.thesis_ref, "steady": scene.time.steady,
        "mach": [m if math.isfinite(m) else None for m in scene.mach_numbers()],
        "notes": list(scene.notes),
        "readings": [r.name for r in readings(scene.id)],
    }
