"""The source report's questions and the stages' figures are registered, not loose strings:
each question is answered by a stage that declares it, the figures that show its answer are
declared by stages, and the runner refuses an answer or a figure its stage did not declare."""

import dataclasses

import pytest

from powderbreak.pipeline import FigureSpec, run_scene
from powderbreak.pipeline.questions import QUESTIONS
from powderbreak.scenes import parse_scene
from powderbreak.stages import STAGES

HERTZ_ONLY = 'outputs = ["critical_energy"]\nfigures = false\n[sizes]\ncount = 5\n'


def test_every_question_is_answered_and_shown_by_declared_stages():
    figures = {f for stage in STAGES.values() for f in stage.figure_names}
    answered = {q.name for stage in STAGES.values() for q in stage.answers}
    assert answered == set(QUESTIONS), (answered, set(QUESTIONS))
    for question in QUESTIONS.values():
        assert set(question.figures) <= figures, (question.name, question.figures)
    assert len(figures) == sum(len(s.figure_names) for s in STAGES.values())   # one owner


def _answering(question):
    original = STAGES["hertz"].run

    def run(ctx):
        result = original(ctx)
        result.answer(question, "an answer the stage does not declare")
        return result
    return run


def test_the_runner_refuses_an_undeclared_answer(monkeypatch, tmp_path):
    monkeypatch.setitem(STAGES._items, "hertz", dataclasses.replace(
        STAGES["hertz"], run=_answering(QUESTIONS["collisions"])))
    with pytest.raises(RuntimeError, match="answered \\['collisions'\\]"):
        run_scene(parse_scene(HERTZ_ONLY), cache_dir=tmp_path, progress=False, jobs=1)


def test_the_runner_refuses_an_undeclared_figure(monkeypatch, tmp_path):
    def figures(result, ctx):
        from powderbreak.plotting.figures import new_figure
        fig, _ = new_figure()
        return [FigureSpec("not_declared", "a figure the stage does not declare", fig)]
    monkeypatch.setitem(STAGES._items, "hertz", dataclasses.replace(STAGES["hertz"],
                                                                    figures=figures))
    with pytest.raises(RuntimeError, match="drew figure 'not_declared'"):
        run_scene(parse_scene(HERTZ_ONLY), cache_dir=tmp_path, progress=False, jobs=1,
                  figures=("png",))
