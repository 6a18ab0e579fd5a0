"""The source report's questions, as registered objects: the stage that answers one declares
it (``Stage.answers``) and answers it with :meth:`StageResult.answer`; the report asks them in
the source report's order, each with the figures that show its answer.

A figure is named by the file stem its :class:`~powderbreak.pipeline.stage.FigureSpec`
carries, which its stage declares (``Stage.figure_names``); the runner refuses a figure or an
answer its stage did not declare, and a test holds every question's figures to the stages'
declarations."""

from __future__ import annotations

from dataclasses import dataclass

from ..registry import Registry


@dataclass(frozen=True)
class Question:
    """One of the source report's questions: its key (in summary.json's ``answers``), its
    words, and the figures (file stems) that show its answer, from whichever stages ran."""

    name: str
    text: str
    figures: tuple[str, ...] = ()


#: in the source report's order
QUESTIONS: Registry[Question] = Registry("question")

WALL_IMPACTS = QUESTIONS.add(Question(
    "wall_impacts", "Can collisions with the pipe wall break particles? (report §3)",
    ("wall_upsilon", "wall_impact_speed")))
SOLID_SPHERE = QUESTIONS.add(Question(
    "solid_sphere", "Is it justified to treat the hollow particles as solid spheres? "
    "(report §5.2)", ("stress_depth", "hertz_axis_stress")))
CRITICAL_ENERGY = QUESTIONS.add(Question(
    "critical_energy", "What is the critical energy, and its correction for hollow particles? "
    "(report §5.1, (5.8))", ("correction_map", "contact_force")))
COLLISIONS = QUESTIONS.add(Question(
    "collisions", "How many collisions break particles, and of which sizes? (report §6)",
    ("fracture_rate", "energy_regime")))
BULK_DENSITY = QUESTIONS.add(Question(
    "bulk_density", "How does the size distribution change, and by how much does the bulk "
    "density rise? (report §1, its aim)",
    ("psd_along_line", "diameters_along_line", "bulk_density")))
