"""``metamoran eval``: reproduce the paper's evaluation on Dask and write a report."""

from __future__ import annotations

import json
from pathlib import Path

import click


@click.command("eval")
@click.option("--suite", default="paper", show_default=True,
              help="Named suite of simulated scenes (see metamoran.eval.suite.SUITES).")
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False, path_type=Path),
              help="Output folder: results.json, report.md, figures/, cache/.")
@click.option("--limit", type=click.IntRange(min=1), default=None,
              help="Evaluate a stratified subset of N scenes (every stratum represented "
                   "when N is at least the number of strata).")
@click.option("--workers", type=click.IntRange(min=1), default=None,
              help="Worker processes of a local Dask cluster [default: CPU count].")
@click.option("--scheduler", default=None,
              help="Address of an existing Dask scheduler (tcp://host:port) instead.")
@click.option("--captures", "captures_dir", default=None,
              type=click.Path(exists=True, file_okay=False, path_type=Path),
              help="Evaluate the real capture bundles under this folder instead.")
@click.option("--only", "only_scenarios", multiple=True,
              help="Keep only scenes of this scenario (repeatable).")
@click.option("--seed", type=int, default=0, show_default=True,
              help="Seed of every simulated scene.")
@click.option("--moving-frames", default=1, show_default=True, type=click.IntRange(min=1),
              help="Consecutive frames the moving-object detector integrates in every "
                   "scene (as 'metamoran run --moving-frames'; simulated scenes then hold "
                   "that many frames from the processed one).")
@click.option("--no-figures", is_flag=True, help="Skip the figures (faster).")
@click.option("--report-only", is_flag=True,
              help="Re-render results.json / report.md from OUT/outcomes.json (or, after an "
                   "interrupted run, from the scenes cached in OUT/cache/); the options of "
                   "a run (--limit, --only, ...) are refused with it.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def command(suite: str, out_dir: Path, limit: int | None, workers: int | None,
            scheduler: str | None, captures_dir: Path | None, only_scenarios: tuple[str, ...],
            seed: int, moving_frames: int, no_figures: bool, report_only: bool,
            quiet: bool) -> None:
    """Run the paper's evaluation and write OUT/results.json, OUT/report.md, figures.

    One Dask task per scene (simulate the scene in memory, run the pipeline, score it)
    on worker processes with one BLAS thread each. Finished scenes are cached in
    OUT/cache/ under a hash of the scene and of the sources and data its result depends
    on (the scene code's import closure: sim, radar, fusion, io, eval scoring, data), so
    an interrupted run resumes and edits elsewhere (CLI, report, figures) keep the
    cache; failed scenes are listed in results.json and report.md, and make the exit
    status 2.
    """
    from ..eval.report import summarize, write_report
    from ..eval.runner import SceneOutcome, code_version, run_scenes
    from ..eval.scene import evaluate_scene
    from ..eval.suite import (
        capture_suite,
        interleave_strata,
        paper_suite,
        stratified_subset,
    )
    from ..io.atomic import atomic_write_json
    from .options import exclusive_workers_and_scheduler

    exclusive_workers_and_scheduler(workers, scheduler)
    outcomes_path = out_dir / "outcomes.json"
    if report_only:
        from ..errors import InputError

        run_options = [name for name, given in (
            ("--suite", suite != "paper"), ("--limit", limit is not None),
            ("--workers", workers is not None), ("--scheduler", scheduler is not None),
            ("--captures", captures_dir is not None), ("--only", bool(only_scenarios)),
            ("--seed", seed != 0), ("--moving-frames", moving_frames != 1)) if given]
        if run_options:
            raise InputError(None, "--report-only", expected="no options of a run (the "
                             "report is of the saved run)", found=", ".join(run_options))
        if outcomes_path.exists():
            saved = _saved_outcomes(outcomes_path)
        else:  # an interrupted run: report what its workers cached
            saved = _saved_from_cache(out_dir / "cache")
            if not saved["outcomes"]:
                raise InputError(outcomes_path, "outcomes", expected="a previous run",
                                 found="missing (and no cached scenes)")
        outcomes = [SceneOutcome(o["spec"], o["ok"], o["result"], o["error"], o["cached"])
                    for o in saved["outcomes"]]
        doc = summarize(outcomes, suite=saved["suite"], limit=saved["limit"],
                        version=saved["version"])
    else:
        if captures_dir is not None:
            specs = capture_suite(captures_dir)
            suite = f"captures:{captures_dir}"
        else:
            try:
                specs = paper_suite(seed=seed, suite=suite)
            except ValueError as exc:
                raise click.BadParameter(str(exc), param_hint="--suite") from None
        if only_scenarios:
            present = sorted({str(s.get("scenario")) for s in specs})
            specs = [s for s in specs if s.get("scenario") in only_scenarios]
            if not specs:
                raise click.BadParameter(f"no scene of {', '.join(only_scenarios)} (the "
                                         f"scenes' scenarios: {', '.join(present)})",
                                         param_hint="--only")
        if limit is not None:
            specs = stratified_subset(specs, limit)
        if moving_frames > 1:  # absent at 1, so one-frame runs keep their cache keys
            specs = [{**s, "moving_frames": moving_frames} for s in specs]
        specs = interleave_strata(specs)  # an interrupted run still covers every stratum
        version = code_version()
        click.echo(f"metamoran eval: {len(specs)} scenes, code version {version}", err=True)
        outcomes = run_scenes(specs, evaluate_scene, out_dir / "cache", workers=workers,
                              scheduler=scheduler, progress=not quiet, version=version)
        atomic_write_json(outcomes_path, {
            "suite": suite, "limit": limit, "version": version,
            "outcomes": [{"spec": o.spec, "ok": o.ok, "result": o.result, "error": o.error,
                          "cached": o.cached} for o in outcomes]})
        doc = summarize(outcomes, suite=suite, limit=limit, version=version)
    paths = write_report(doc, out_dir, figures=not no_figures)
    dm = doc["depth_error_m"]["metamoran"]
    im = doc["imaging_error_m"]["metamoran"]
    click.echo(f"{doc['n_ok']} of {doc['n_scenes']} scenes scored, {doc['n_failed']} failed; "
               f"Metamoran depth error median {_fmt(dm['median'])} mean {_fmt(dm['mean'])} "
               f"(n={dm['n']}), imaging error median {_fmt(im['median'])} "
               f"(n={im['n']})")
    click.echo(f"wrote {paths['results']} and {paths['report']}")
    if doc["n_scenes"] and not doc["n_ok"]:
        click.echo(f"metamoran eval: no scene could be scored (the {doc['n_failed']} "
                   f"failures are listed in {paths['results']})", err=True)
        raise click.exceptions.Exit(2)
    if doc["n_failed"]:  # as `metamoran run` when a capture of a batch fails
        click.echo(f"metamoran eval: {doc['n_failed']} of {doc['n_scenes']} scenes failed "
                   f"(listed in {paths['results']} and {paths['report']})", err=True)
        raise click.exceptions.Exit(2)


_OUTCOME_KEYS = ("spec", "ok", "result", "error", "cached")
"""Keys of each entry of ``outcomes.json``'s ``outcomes`` (written by ``eval``)."""


def _saved_outcomes(path: Path) -> dict:
    """``outcomes.json`` of an earlier run, checked: ``suite``, ``limit``, ``version``
    and ``outcomes`` (a list of objects with :data:`_OUTCOME_KEYS`)."""
    from ..errors import InputError

    try:
        saved = json.loads(path.read_text())
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(path, "JSON", expected="valid JSON", found=str(exc)) from None
    if not isinstance(saved, dict):
        raise InputError(path, "outcomes file", expected="an object",
                         found=type(saved).__name__)
    missing = [k for k in ("suite", "limit", "version", "outcomes") if k not in saved]
    if missing:
        raise InputError(path, "keys", expected="suite, limit, version, outcomes",
                         found=f"{', '.join(missing)} missing")
    entries = saved["outcomes"]
    if not isinstance(entries, list):
        raise InputError(path, "outcomes", expected="a list", found=type(entries).__name__)
    for i, entry in enumerate(entries):
        if not isinstance(entry, dict) or any(k not in entry for k in _OUTCOME_KEYS):
            raise InputError(path, f"outcomes[{i}]",
                             expected=f"an object with {', '.join(_OUTCOME_KEYS)}",
                             found=entry if not isinstance(entry, dict) else
                             f"keys {', '.join(sorted(entry))}")
    return saved


def _saved_from_cache(cache_dir: Path) -> dict:
    """Every successful scene record the workers cached (any code version)."""
    outcomes = []
    for path in sorted(cache_dir.glob("*.json")):
        try:
            record = json.loads(path.read_text())
        except (OSError, ValueError):
            continue
        if isinstance(record, dict) and record.get("ok"):
            outcomes.append(dict(record, cached=True))
    return {"suite": "paper (interrupted run, cached scenes)", "limit": None,
            "version": None, "outcomes": outcomes}


def _fmt(value_m) -> str:
    """A length in metres for the summary line, or n/a."""
    return "n/a" if value_m is None else f"{value_m:.3f} m"
