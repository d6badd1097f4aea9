"""The tasks of a run: a study cut into cached engine calls, and each one's cache key.

Layer 3, no physics (part of :mod:`trackdecay.runner`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass
from typing import Any

from trackdecay import config
from trackdecay._version import __version__
from trackdecay.model import Track
from trackdecay.study import REGISTRY, ScenarioGrid, StudySettings

#: Version of the cache layout; part of every key (2: .npz files; 3: damped extrema of the
#: damped track).
CACHE_LAYOUT = 3


@dataclass(frozen=True)
class Task:
    """One cached computation: a single-scenario grid and the settings (outputs) asked of it."""

    label: str
    dims: tuple[str, ...]
    coords: tuple[Any, ...]
    track: Track
    settings: StudySettings
    key: str = ""

    @property
    def shared(self) -> bool:
        """An output of one scenario for the whole grid (bending waves, damper)."""
        return any(REGISTRY[o].shared for o in self.settings.outputs)

    @property
    def chunk(self) -> bool:
        """Some realisations of a Monte Carlo study (stored in the Zarr store)."""
        return self.settings.random is not None and self.settings.random.samples is not None

    def grid(self) -> ScenarioGrid:
        """The task's scenario as a grid of one point."""
        return ScenarioGrid(
            self.dims,
            {d: (c,) for d, c in zip(self.dims, self.coords, strict=True)},
            {self.coords: self.track},
        )


def task_key(task: Task) -> str:
    """SHA-256 of everything a task's result depends on."""
    record = {
        "layout": CACHE_LAYOUT,
        "version": __version__,
        "dims": list(task.dims),
        "coords": [c if isinstance(c, str) else repr(c) for c in task.coords],
        "track": dataclasses.asdict(task.track),
        "settings": json.loads(task.settings.to_json()),
    }
    text = json.dumps(record, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:32]


def plan(study: config.Study) -> list[Task]:
    """The tasks of a study: one per scenario, then one per shared output (waves, damper).

    A shared output (:attr:`trackdecay.study.Output.shared`) is computed once, on the
    scenario its registry entry picks; it is skipped when none fits (no damper in the grid).
    """
    dims, coords = study.dataset_dims()
    settings = study.settings
    per = tuple(o for o in settings.outputs if not REGISTRY[o].shared and o != "random")
    tasks = []
    if per:
        each = dataclasses.replace(settings, outputs=per, random=None)
        for scenario, c in zip(study.scenarios, coords, strict=True):
            tasks.append(Task(scenario.label, dims, c, scenario.track, each))
    random = settings.random
    if random is not None:  # the realisations in tasks of about a second each
        size = settings.realisations_per_task()
        for scenario, c in zip(study.scenarios, coords, strict=True):
            for start in range(0, random.realisations, size):
                stop = min(start + size, random.realisations)
                # a task names only its own realisations (not how many the study has), so
                # a study grown by more realisations reuses the finished tasks
                part = dataclasses.replace(random, realisations=stop, samples=(start, stop))
                one = dataclasses.replace(settings, outputs=("random",), random=part)
                label = f"realisations {start}-{stop - 1} ({scenario.label})"
                tasks.append(Task(label, dims, c, scenario.track, one))
    tracks = [s.track for s in study.scenarios]
    for name, output in REGISTRY.items():
        if name not in settings.outputs or output.scenario is None:
            continue
        j = output.scenario(tracks)
        if j is None:
            continue
        scenario = study.scenarios[j]
        one = dataclasses.replace(settings, outputs=(name,), random=None)
        tasks.append(Task(f"{name} ({scenario.label})", dims, coords[j], scenario.track, one))
    return [dataclasses.replace(task, key=task_key(task)) for task in tasks]
