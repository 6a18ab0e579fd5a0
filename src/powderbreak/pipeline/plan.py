"""The planner: the closure of the requested outputs over the stages' requirements."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import SceneError


@dataclass(frozen=True)
class Plan:
    """Stages to run in order, why each runs, and why the others are skipped."""

    order: tuple[str, ...]
    reasons: dict            # stage -> why it runs
    skipped: dict            # stage -> why it does not
    requires: dict = None    # stage -> the outputs it needs with the scene's options

    def describe(self) -> str:
        lines = [f"{i}. {name}: {self.reasons[name]}" for i, name in enumerate(self.order, 1)]
        lines += [f"-  {name}: skipped, {why}" for name, why in self.skipped.items()]
        return "\n".join(lines)


def plan_outputs(outputs, stages, options=None) -> Plan:
    """Plan the stages (a name → Stage mapping) that produce ``outputs``, and nothing else.

    ``options`` (stage name → options) resolve the requirements that depend on options.
    Stages come out in dependency order, ties broken by registration order.
    """
    options = options or {}
    requires = {name: st.requirements(options.get(name)) for name, st in stages.items()}
    provider = {}
    for st in stages.values():
        for out in st.provides:
            if out in provider:
                raise RuntimeError(f"output {out!r} provided by both {provider[out]!r} and {st.name!r}")
            provider[out] = st.name
    reasons: dict[str, str] = {}
    order: list[str] = []
    visiting: set[str] = set()

    def need(out, why):
        if out not in provider:
            raise SceneError(f"no stage provides output {out!r}")
        name = provider[out]
        if name in reasons:
            return
        if name in visiting:
            raise RuntimeError(f"stage dependency cycle through {name!r}")
        visiting.add(name)
        for req in requires[name]:
            need(req, f"provides {req!r} needed by {name}")
        visiting.discard(name)
        reasons[name] = why
        order.append(name)

    for out in outputs:
        need(out, f"provides requested output {out!r}")
    rank = {name: i for i, name in enumerate(stages)}
    # A stable topological order: re-sort by registration rank while keeping dependencies.
    placed: list[str] = []
    remaining = sorted(order, key=rank.get)
    while remaining:
        for name in remaining:
            deps = {provider[r] for r in requires[name]}
            if deps <= set(placed):
                placed.append(name)
                remaining.remove(name)
                break
    skipped = {name: "not needed for the requested outputs" for name in stages
               if name not in reasons}
    return Plan(tuple(placed), reasons, skipped, {n: requires[n] for n in placed})


def plan_scene(scene) -> Plan:
    """The plan of a :class:`~powderbreak.scenes.Scene` over its stage registry, with its
    stage options."""
    return plan_outputs(scene.outputs, scene.stages, scene.options)
