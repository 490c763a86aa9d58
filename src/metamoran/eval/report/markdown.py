""":func:`render_markdown`: ``report.md`` from the results document (the comparison table,
breakdowns, bystanders, confidence, figures).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from os import PathLike
from pathlib import Path

from ...fusion.confidence import GROSS_ERROR_M
from .definitions import METHOD_TITLES, METHODS, MOSTLY_HIDDEN_FRACTION


def _fmt(value, digits=2) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    return f"{value:.{digits}f}"


def render_markdown(doc: dict, figures: Sequence[str | PathLike] = ()) -> str:
    """``report.md``: headline table beside the paper, shortfalls, breakdowns, figures."""
    lines = [f"# Metamoran evaluation: suite `{doc['suite']}`", ""]
    limit = f" (stratified subset, --limit {doc['limit']})" if doc.get("limit") else ""
    lines += [f"{doc['n_scenes']} scenes{limit}: {doc['n_ok']} scored, "
              f"{doc['n_failed']} failed. Code version `{doc.get('code_version')}`.", ""]
    if doc.get("moving_frames"):
        lines += [f"The moving-object detector integrated {doc['moving_frames']} consecutive "
                  "frames from the processed one (`--moving-frames`; the default is one "
                  "frame).", ""]
    lines += ["## Headline numbers beside the paper", "",
              "| quantity | ours | paper | target met | why (computed) |",
              "|---|---|---|---|---|"]
    for row in doc["comparison"]:
        met = {True: "yes", False: "**no**", None: "-"}[row["meets"]]
        lines.append(f"| {row['quantity']} | {_fmt(row['ours'])} | {_fmt(row['paper'])} | "
                     f"{met} | {row['why']} |")
    short = [r for r in doc["comparison"] if r["meets"] is False]
    lines += ["", f"{len(short)} of {sum(r['meets'] is not None for r in doc['comparison'])} "
              "targets missed" + (":" if short else "."), ""]
    for row in short:
        lines.append(f"- {row['quantity']}: {_fmt(row['ours'])} vs paper "
                     f"{_fmt(row['paper'])}. {row['why']}")
    lines += ["", "## Depth error breakdown (median / mean m, n)", ""]
    lines += _breakdown_table(doc["breakdowns"]["depth_error_m"])
    lines += ["", "## Imaging error breakdown (median / mean m, n)", ""]
    lines += _breakdown_table(doc["breakdowns"]["imaging_error_m"])
    det = doc["detection"]
    lines += ["", f"Metamoran status of the {det['n_objects']} depth objects: "
              + ", ".join(f"{k} {v}" for k, v in det["statuses"].items()) + "."]
    lines += _bystander_table(doc.get("bystanders"))
    lines += _confidence_lines(doc.get("confidence"))
    ro = doc["radar_only"]
    if ro["n"]:
        m = ro["confusion"]["matrix"]
        lines += ["", "## Radar-only (camera failure)", "",
                  f"Depth error median {_fmt(ro['depth_error_m']['median'], 3)} m, mean "
                  f"{_fmt(ro['depth_error_m']['mean'], 3)} m (n={ro['depth_error_m']['n']}); "
                  f"classification accuracy {_fmt(ro['accuracy'])}.", "",
                  "| true \\ predicted | car | person/sign | missed |", "|---|---|---|---|",
                  f"| car | {m[0][0]} | {m[0][1]} | {m[0][2]} |",
                  f"| person/sign | {m[1][0]} | {m[1][1]} | {m[1][2]} |"]
    lines += ["", "## Timing per scene (s)", "", "| stage | median | mean | total | n |",
              "|---|---|---|---|---|"]
    for stage, t in doc["timing_s"].items():
        lines.append(f"| {stage} | {_fmt(t['median'])} | {_fmt(t['mean'])} | "
                     f"{_fmt(t['total'], 1)} | {t['n']} |")
    proj = doc.get("projection")
    if proj and proj["serial_s"]:
        verdict = {True: "met", False: "NOT met",
                   None: "not all scenarios measured"}[proj["meets_target"]]
        lines += ["", f"Projected full `paper` suite on {proj['workers']} workers: "
                  f"{proj['parallel_s'] / 60:.1f} min (target 10 min: {verdict}"
                  f"); dominant stage `{proj['dominant_stage']}` "
                  f"({proj['stage_s'][proj['dominant_stage']] / proj['serial_s']:.0%} of "
                  "the serial time)."]
        if proj.get("cpu_serial_s"):
            cpu = proj["cpu_stage_s"]
            lines.append(f"In CPU seconds: {proj['cpu_serial_s'] / proj['workers'] / 60:.1f} "
                         f"min on {proj['workers']} workers (simulate "
                         f"{cpu.get('simulate', 0.0):.0f} s, score "
                         f"{cpu.get('score', 0.0):.0f} s serial).")
    if doc["failed"]:
        lines += ["", "## Failed scenes", ""]
        for f in doc["failed"]:
            lines.append(f"- `{f['spec']}`: {f['error']}")
    if figures:
        lines += ["", "## Figures", ""]
        for fig in figures:
            name = Path(fig).name
            lines += [f"![{Path(fig).stem}](figures/{name})", ""]
    return "\n".join(lines) + "\n"


_BYSTANDER_TITLES = {
    "targets": "targets of these scenes (3-58 m)",
    "bystanders": "other cars, persons, signs",
    "bystanders_in_view": "- in range, mostly in view",
    "bystanders_beyond_passband": "- beyond the configuration's range",
    "bystanders_mostly_hidden": f"- mostly hidden (< {MOSTLY_HIDDEN_FRACTION:.0%} seen)",
}


def _bystander_table(summary: dict | None) -> list[str]:
    if not summary or not summary["n_scenes"]:
        return []
    lines = ["", "## Every object in view, as `metamoran run` ranges by default", "",
             f"{summary['n_scenes']} simulated depth scenes ranged with every car, person "
             "and stop sign an object, scored on the others too (the paper scores one "
             f"target per capture). Metamoran's depth; gross = more than {GROSS_ERROR_M:g} "
             "m off.", "",
             "| group | n | ranged | median / mean (m) | gross | monocular median (m) |",
             "|---|---|---|---|---|---|"]
    for name, title in _BYSTANDER_TITLES.items():
        g = summary["groups"][name]
        err, mono = g["depth_error_m"]["metamoran"], g["depth_error_m"]["monocular"]
        gross = "-" if g["gross_error_fraction"] is None else f"{g['gross_error_fraction']:.0%}"
        lines.append(f"| {title} | {g['n']} | {err['n']} | {_fmt(err['median'])} / "
                     f"{_fmt(err['mean'])} | {gross} | {_fmt(mono['median'])} |")
    return lines


def _confidence_lines(summary: dict | None) -> list[str]:
    if not summary or not summary.get("n"):
        return []
    auc = summary["auc_gross"]
    lines = ["", f"Metamoran's `confidence` over these {summary['n']} ranged objects "
             f"({summary['n_gross']} gross): ROC AUC for the gross ones "
             f"{_fmt(auc, 3) if auc is not None else 'n/a'}, Brier score "
             f"{_fmt(summary['brier'], 3)}.", "",
             "| confidence | n | mean confidence | within 2 m |", "|---|---|---|---|"]
    for b in summary["bins"]:
        lo, hi = b["confidence"]
        lines.append(f"| {lo:g}-{hi:g} | {b['n']} | {_fmt(b['mean_confidence'])} | "
                     f"{_fmt(b['within_2m_fraction'])} |")
    return lines


def _breakdown_table(breakdowns: dict) -> list[str]:
    lines = ["| group | " + " | ".join(METHOD_TITLES[m] for m in METHODS) + " |",
             "|---|" + "---|" * len(METHODS)]
    for groups in breakdowns.values():
        for group, summaries in groups.items():
            cells = [f"{_fmt(summaries[m]['median'])} / {_fmt(summaries[m]['mean'])} "
                     f"({summaries[m]['n']})" for m in METHODS]
            lines.append(f"| {group} | " + " | ".join(cells) + " |")
    return lines
