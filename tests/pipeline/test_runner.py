"""Running scenes: caching, atomic reports, and only the modules a scene needs."""

import dataclasses
import json
import subprocess
import sys
import textwrap

import pytest

from powderbreak.errors import WriteError
from powderbreak.pipeline import run_scene
from powderbreak.report import report_scene
from powderbreak.pipeline.cache import ResultCache, cache_key
from powderbreak.scenes import parse_scene
from powderbreak.stages import STAGES

HERTZ_ONLY = 'outputs = ["critical_energy"]\nfigures = false\n[sizes]\ncount = 5\n'


def test_cache_hits_and_bypass(tmp_path):
    scene = parse_scene(HERTZ_ONLY)
    first = report_scene(scene, tmp_path / "r1", cache_dir=tmp_path / "c", progress=False).run
    second = report_scene(scene, tmp_path / "r2", cache_dir=tmp_path / "c", progress=False).run
    third = report_scene(scene, tmp_path / "r3", cache_dir=tmp_path / "c", progress=False,
                         use_cache=False).run
    assert first.cached == {"hertz": False}
    assert second.cached == {"hertz": True} and third.cached == {"hertz": False}
    a = json.loads((tmp_path / "r1" / "summary.json").read_text())["results"]
    b = json.loads((tmp_path / "r2" / "summary.json").read_text())["results"]
    assert a == b


def test_cache_key_depends_on_inputs():
    scene = parse_scene(HERTZ_ONLY)
    stage, p, o, r = STAGES["hertz"], scene.parameters, scene.options["hertz"], scene.sizes.radii()
    k = cache_key(stage, p, o, r, [])
    assert k == cache_key(stage, p, o, r, [])
    stiffer = dataclasses.replace(p, material=dataclasses.replace(p.material, young_modulus=4e9))
    assert k != cache_key(stage, stiffer, o, r, [])
    assert k != cache_key(stage, p, dataclasses.replace(o, reference_radius=1e-5), r, [])
    assert k != cache_key(stage, p, o, r[:-1], [])
    assert k != cache_key(stage, p, o, r, ["upstream"])


def test_corrupt_cache_entry_is_a_miss(tmp_path):
    cache = ResultCache(tmp_path)
    cache.store("hertz", "k", {"x": 1})
    assert cache.load("hertz", "k") == {"x": 1}
    (tmp_path / "hertz-k.pkl").write_bytes(b"not a pickle")
    assert cache.load("hertz", "k") is None


def test_failed_run_leaves_previous_report_intact(tmp_path, monkeypatch):
    scene = parse_scene(HERTZ_ONLY)
    out = tmp_path / "report"
    report_scene(scene, out, progress=False, use_cache=False)
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def broken(ctx):
        raise RuntimeError("stage blew up")
    monkeypatch.setitem(STAGES._items, "hertz", dataclasses.replace(STAGES["hertz"], run=broken))
    with pytest.raises(RuntimeError, match="blew up"):
        report_scene(scene, out, progress=False, use_cache=False)
    monkeypatch.undo()

    import powderbreak.report.writer as writer

    def broken_html(*a, **k):
        raise OSError("disk full")
    monkeypatch.setattr(writer, "to_html", broken_html)
    with pytest.raises(WriteError, match="disk full; the previous report is unchanged"):
        report_scene(scene, out, progress=False, use_cache=False)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]   # no temporary folders


def test_hertz_only_scene_imports_no_fem_and_no_matplotlib(tmp_path):
    code = textwrap.dedent(f"""
        import sys
        from powderbreak.scenes import parse_scene
        from powderbreak.report import report_scene
        run = report_scene(parse_scene({HERTZ_ONLY!r}), {str(tmp_path / 'out')!r},
                           progress=False).run
        assert run.plan.order == ("hertz",), run.plan.order
        bad = [m for m in ("skfem", "meshio", "matplotlib") if m in sys.modules]
        print("IMPORTED", bad)
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={**__import__("os").environ, "POWDERBREAK_CACHE": str(tmp_path / "c")})
    assert out.returncode == 0, out.stderr
    assert "IMPORTED []" in out.stdout


def test_stage_warnings_are_recorded_not_raised(tmp_path):
    scene = parse_scene('outputs = ["drift_velocity"]\nfigures = false\n[sizes]\nmin = 4e-4\n'
                        'max = 5e-4\ncount = 2\n[drift]\nfull_model_radii = [5e-4]\n')
    run = run_scene(scene, progress=False)
    assert any("StokesRangeWarning" in w for w in run.results["drift"].warnings)


def test_warm_run_reuses_figures_and_imports_no_matplotlib(tmp_path):
    scene = ('outputs = ["drift_velocity", "critical_energy"]\n[sizes]\ncount = 3\n'
             '[drift]\nfull_model_radii = [5e-6]\n')
    code = textwrap.dedent(f"""
        import sys
        from powderbreak.scenes import parse_scene
        from powderbreak.report import report_scene
        jobs = int(sys.argv[1]) if sys.argv[1] != "auto" else "auto"
        run = report_scene(parse_scene({scene!r}), {str(tmp_path / 'out')!r}, progress=False,
                           jobs=jobs).run
        print("CACHED", all(run.cached.values()), "MPL", "matplotlib" in sys.modules)
    """)
    env = {**__import__("os").environ, "POWDERBREAK_CACHE": str(tmp_path / "c")}
    # the cold run in this process (so that it shows the check sees matplotlib), the warm
    # one as a user runs it
    runs = [subprocess.run([sys.executable, "-c", code, jobs], capture_output=True, text=True,
                           env=env) for jobs in ("1", "auto")]
    assert [r.returncode for r in runs] == [0, 0], runs[0].stderr + runs[1].stderr
    assert "CACHED False MPL True" in runs[0].stdout
    assert "CACHED True MPL False" in runs[1].stdout
    assert len(list((tmp_path / "out").glob("*.png"))) == 5


def test_stages_side_by_side_give_the_same_report(tmp_path):
    """Two worker processes or one: the same results, notes, figures and files."""
    from scene_texts import light_line
    scene = parse_scene(light_line("parallel", figures=True))
    runs = {jobs: report_scene(scene, tmp_path / f"out{jobs}", cache_dir=tmp_path / f"c{jobs}",
                               progress=False, jobs=jobs).run for jobs in (1, 2)}
    assert runs[1].workers == 1 and runs[2].workers == 2
    assert not any(runs[2].cached.values())
    summaries = {j: json.loads((tmp_path / f"out{j}" / "summary.json").read_text()) for j in runs}
    for part in ("results", "notes", "answers", "warnings", "figures", "files", "checks"):
        assert summaries[1][part] == summaries[2][part], part
    figures = {j: sorted(p.name for p in (tmp_path / f"out{j}").glob("*.png")) for j in runs}
    assert figures[1] == figures[2] and figures[1]
    assert runs[1].figures_relaid == runs[2].figures_relaid == {}   # the margins held


def _refusing_stage(ctx):
    from powderbreak.errors import ParameterError
    raise ParameterError("hertz stage refused its input")


def test_a_stage_failing_in_a_worker_fails_the_run_with_its_own_error(tmp_path, monkeypatch):
    """The error of a stage run on the pool reaches the caller as itself (type and message),
    and no report is written."""
    from scene_texts import light_line

    from powderbreak.errors import ParameterError
    monkeypatch.setitem(STAGES._items, "hertz",
                        dataclasses.replace(STAGES["hertz"], run=_refusing_stage))
    scene = parse_scene(light_line("failing"))
    with pytest.raises(ParameterError, match="hertz stage refused its input"):
        report_scene(scene, tmp_path / "out", cache_dir=tmp_path / "c", progress=False, jobs=2)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("jobs", [0, -1, 1.5, "two", True])
def test_jobs_must_be_a_whole_number_or_auto(jobs):
    from powderbreak.errors import ParameterError
    with pytest.raises(ParameterError, match="jobs = .*: allowed a whole number ≥ 1 or 'auto'"):
        run_scene(parse_scene(HERTZ_ONLY), jobs=jobs)


def test_a_stage_reading_an_undeclared_parameter_group_fails_loudly():
    """A stage's cache key holds the parameter groups it declares; reading another is an error
    at run time, so no result can depend on a parameter its key leaves out."""
    from powderbreak.pipeline.stage import Stage, StageResult, parameters_for
    from powderbreak.parameter_sets import PARAMETER_SETS
    stage = Stage("peek", "", lambda ctx: StageResult(), ("x",), reads=("material",))
    view = parameters_for(stage, PARAMETER_SETS["report_table3"])
    assert view.material.density == 300.0
    with pytest.raises(RuntimeError, match="stage 'peek' reads parameters.conditions.air_speed "
                                           "but does not declare 'conditions'"):
        view.conditions.air_speed


def test_keys_follow_what_a_stage_reads():
    """Changing the air speed keeps the keys of the stages that do not read the conditions
    (so sweeps share them) and changes those that do."""
    from powderbreak.pipeline.runner import stage_keys
    base = 'outputs = ["fracture_rate", "corrected_energy"]\n[fracture_rate]\nenergy_method = "fem"\n'
    a = stage_keys(parse_scene(base))
    b = stage_keys(parse_scene('parameters.conditions.air_speed = 4.0\n' + base))
    same = {n for n in a if a[n] == b[n]}
    assert {"hertz", "corrected_energy", "inlet_psd"} <= same
    assert {"flow", "line_transport", "fracture_rate"}.isdisjoint(same)


def test_a_powder_field_changes_the_bulk_density_key_only():
    """The bulk-density stage declares the powder group (and nothing else of the parameter
    set): changing any powder field changes its key and no other stage's — but the primary
    size, which psd_evolution alone reads (the agglomerate fragments) — and changing a
    parameter it does not read (the envelope density) keeps its key."""
    import dataclasses as dc

    from powderbreak.pipeline.runner import stage_keys
    from powderbreak.pipeline.stage import declared
    assert declared(STAGES["bulk_density"]) == {"powder": None}
    assert declared(STAGES["psd_evolution"]) == {"powder": ("primary_diameter",
                                                            "vacuole_diameter")}
    assert all("powder" not in declared(s) for n, s in STAGES.items()
               if n not in ("bulk_density", "psd_evolution"))
    base = 'outputs = ["bulk_density"]\n'
    scene = parse_scene(base)
    keys = stage_keys(scene)
    assert len(keys) > 5 and "bulk_density" in keys
    for f in dc.fields(scene.parameters.powder):
        if f.name in ("primary_diameter", "vacuole_diameter"):
            continue                   # psd_evolution's (and through it bulk_density's)
        value = getattr(scene.parameters.powder, f.name)
        changed = stage_keys(parse_scene(f"{base}[parameters.powder]\n{f.name} = {value * 0.9!r}\n"))
        assert changed["bulk_density"] != keys["bulk_density"], f.name
        assert {n: k for n, k in changed.items() if n != "bulk_density"} == \
            {n: k for n, k in keys.items() if n != "bulk_density"}, f.name
    heavier = stage_keys(parse_scene(base + "[parameters.material]\ndensity = 310.0\n"))
    assert heavier["bulk_density"] != keys["bulk_density"]     # through its upstream keys
    assert heavier["bulk_density"] == cache_key(
        STAGES["bulk_density"], scene.parameters, scene.options["bulk_density"],
        scene.sizes.radii(), sorted({heavier["psd_evolution"]}))
    vacuoles = stage_keys(parse_scene(f"{base}[parameters.powder]\nvacuole_diameter = 2e-5\n"))
    assert {n for n in keys if vacuoles[n] != keys[n]} == {"psd_evolution", "bulk_density"}


def test_a_parallel_run_starts_the_longest_chain_first():
    """The rank of a stage is its cost plus the largest rank among the stages that read its
    outputs; in the default scene the finite-element table comes first, and the line's chain
    (flow → … → bulk density) before the depth study, which nothing reads."""
    from powderbreak.pipeline import plan_scene
    from powderbreak.pipeline.runner import _StageTasks, stage_keys
    from powderbreak.scenes import load_scene
    scene = load_scene("infant_formula")
    plan = plan_scene(scene)
    tasks = _StageTasks(scene, plan, stage_keys(scene), None, False, None, 2)
    rank, cost = tasks.rank, {n: STAGES[n].cost for n in plan.order}
    for name in plan.order:
        readers = [m for m in plan.order if set(STAGES[name].provides) & set(plan.requires[m])]
        assert rank[name] == pytest.approx(cost[name] + max((rank[m] for m in readers),
                                                            default=0.0))
    assert rank["bulk_density"] == cost["bulk_density"]
    assert max(rank, key=rank.get) == "corrected_energy"
    assert rank["flow"] > rank["stress_depth"] == cost["stress_depth"]


def test_a_stage_keeps_its_derived_data_in_the_run_s_cache(tmp_path, monkeypatch):
    """Inside a stage, derived data (the finite-element meshes) go to the run's own cache
    folder, and nowhere when the run has no cache: ``--cache-dir`` and ``--no-cache`` hold
    for them as for the stage results."""
    from powderbreak.cache import run_cache
    seen = []
    hertz = STAGES["hertz"]

    def recording(ctx):
        cache = run_cache()
        seen.append((cache.directory, cache.enabled))
        return hertz.run(ctx)
    monkeypatch.setitem(STAGES._items, "hertz", dataclasses.replace(hertz, run=recording))
    from powderbreak.scenes import load_scene
    scene = load_scene("critical_energy")
    run_scene(scene, cache_dir=tmp_path / "c", progress=False, jobs=1)
    run_scene(scene, cache_dir=tmp_path / "d", use_cache=False, progress=False,
              jobs=1)
    assert seen == [(tmp_path / "c", True), (tmp_path / "d", False)]


def _build_once(args):
    """A worker that builds a cache entry slowly, counting its builds in a file."""
    import time

    from powderbreak.cache import ResultCache
    directory, counter = args

    def build():
        with open(counter, "a") as fh:
            fh.write("built\n")
        time.sleep(0.5)
        return {"value": 42}
    return ResultCache(directory).load_or_build("slow-table", "k1", build)


def test_two_processes_asking_for_one_entry_build_it_once(tmp_path):
    """load_or_build: the second process waits on the entry's lock and reads what the first
    stored (two test workers asking for one correction table build it once)."""
    from concurrent.futures import ProcessPoolExecutor
    counter = tmp_path / "builds.txt"
    with ProcessPoolExecutor(2) as pool:
        results = list(pool.map(_build_once, [(tmp_path / "cache", counter)] * 2))
    assert results == [{"value": 42}] * 2
    assert counter.read_text().count("built") == 1


def test_old_idle_lock_files_are_removed_and_held_or_recent_ones_kept(tmp_path):
    """A cache opened removes the lock files of load_or_build older than a day that no
    process holds; a recent one, and an old one a process holds, stay."""
    import fcntl
    import os

    from powderbreak.cache import LOCK_AGE, ResultCache
    directory = tmp_path / "cache"
    ResultCache(directory).load_or_build("table", "k1", lambda: 1)
    old, held, recent = (directory / f".lock-table-{k}" for k in ("k1", "k2", "k3"))
    assert old.exists()
    held.touch()
    recent.touch()
    stamp = os.stat(old).st_mtime - 2 * LOCK_AGE
    for p in (old, held):
        os.utime(p, (stamp, stamp))
    with open(held) as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        ResultCache(directory)
    assert not old.exists() and held.exists() and recent.exists()
    assert ResultCache(directory).load("table", "k1") == 1


def test_a_rerun_gives_what_a_run_of_the_changed_scene_gives(tmp_path):
    """Rerun: the breakage redone with another Vogel–Peukert f_Mat and energy scale gives the
    results of a fresh run of the scene with those options, exactly; the stages upstream
    keep their results, and the relative speeds are computed once for all reruns."""
    from scene_texts import light_line

    from powderbreak.errors import ParameterError
    from powderbreak.pipeline import Rerun
    scene = parse_scene(light_line("rerun"))
    base = run_scene(scene, cache_dir=tmp_path / "c", progress=False, jobs=1)
    rerun = Rerun(base)
    changes = {"fracture_rate": {"vp_f_mat": 3.0, "critical_energy_scale": 0.5}}
    again = rerun(changes)
    changed = dataclasses.replace(scene, options={
        **scene.options, "fracture_rate": dataclasses.replace(scene.options["fracture_rate"],
                                                              **changes["fracture_rate"])})
    fresh = run_scene(changed, cache_dir=tmp_path / "c", progress=False, jobs=1)
    downstream = {"fracture_rate", "psd_evolution", "bulk_density"} & set(base.plan.order)
    assert downstream and {n for n, c in again.cached.items() if not c} == downstream
    for name in base.plan.order:
        got = {q: v.value for q, v in again.results[name].quantities.items()}
        want = {q: v.value for q, v in fresh.results[name].quantities.items()}
        assert got == want, name
        if name not in downstream:
            assert again.results[name] is base.results[name]
    broken = again.results["psd_evolution"].quantities["broken_fraction"].value
    assert broken != base.results["psd_evolution"].quantities["broken_fraction"].value
    assert len(rerun._reuse["fracture_rate"]) == 1                 # the relative speeds, kept
    with pytest.raises(ParameterError, match="not in the run's plan"):
        rerun({"stress_depth": {"tolerance": 0.1}})


def test_a_scene_draws_only_the_figures_it_lists(monkeypatch, tmp_path):
    """A figures list draws those figures and no others, a stage with none of them does not
    build any, and a run that draws them all does not take the selection from the cache."""
    def must_not_draw(result, ctx):
        raise AssertionError("figures built that the scene does not draw, or were cached")
    monkeypatch.setitem(STAGES._items, "drift", dataclasses.replace(STAGES["drift"],
                                                                    figures=must_not_draw))
    text = ('outputs = ["critical_energy", "drift_velocity"]\n[sizes]\ncount = 3\n'
            '[drift]\nfull_model_radii = [5e-6]\n')
    chosen = parse_scene('figures = ["hertz_axis_stress"]\n' + text)
    assert chosen.figure_names == ("hertz_axis_stress",)
    assert chosen.draws("hertz_axis_stress") and not chosen.draws("critical_energy_map")
    run = run_scene(chosen, cache_dir=tmp_path, progress=False, jobs=1, figures=("png",))
    assert [f.name for f in run.figures["hertz"]] == ["hertz_axis_stress"]
    assert run.figures["drift"] == [] and run.figures["flow"] == []
    monkeypatch.setitem(STAGES._items, "drift", dataclasses.replace(
        STAGES["drift"], figures=lambda result, ctx: []))
    every = run_scene(parse_scene(text), cache_dir=tmp_path, progress=False, jobs=1,
                      figures=("png",))
    assert all(every.cached.values())
    assert [f.name for f in every.figures["hertz"]] == ["hertz_axis_stress",
                                                       "critical_energy_map"]
    monkeypatch.setitem(STAGES._items, "hertz", dataclasses.replace(
        STAGES["hertz"], figures=must_not_draw))          # from the cache, or it raises
    again = run_scene(chosen, cache_dir=tmp_path, progress=False, jobs=1, figures=("png",))
    assert [f.name for f in again.figures["hertz"]] == ["hertz_axis_stress"]
    assert again.figures["hertz"][0].png == run.figures["hertz"][0].png


def test_drawn_builds_only_the_figures_asked_for():
    from powderbreak.pipeline.stage import StageContext, drawn

    def never():
        raise AssertionError("drew a figure not asked for")
    ctx = StageContext(params=None, options=None, radii=None, inputs={},
                       figures=frozenset({"b"}))
    assert drawn(ctx, {"a": never, "b": lambda: "B", "c": never}) == ["B"]
    every = dataclasses.replace(ctx, figures=None)
    assert drawn(every, {"a": lambda: "A", "b": lambda: "B"}) == ["A", "B"]
