"""Summarise movers_in_view.py and mover_behind_static.py rows (session 8).

doppler_depth_summary.py movers MOVERS.json
doppler_depth_summary.py counter COUNTER.json

"Static" is the static path's own depth (``diagnostics["static_choice"]`` where the
Doppler rule replaced it); "final" is what the result reports. Within 2 m counts as
right (GROSS_ERROR_M).
"""
import json
import sys

GROSS_M = 2.0


def _static(row):
    return (row.get("static") or {}).get("depth_m", row["depth_m"]) if row.get("static") \
        else (row["depth_m"] if row["status"] == "ok" else None)


def _right(depth, truth):
    return depth is not None and abs(depth - truth) <= GROSS_M


def movers(rows):
    rows = [r for r in rows if r["truth_m"] is not None
            and r["label"] in ("car", "person", "stop sign")]
    static_right = sum(_right(_static(r), r["truth_m"]) for r in rows)
    final_right = sum(_right(r["depth_m"] if r["status"] == "ok" else None, r["truth_m"])
                      for r in rows)
    replaced = sum(bool(r.get("static")) for r in rows)
    with_doppler = sum(bool(r["doppler"]) for r in rows)
    print(f"segmented moving targets {len(rows)}, with a detection in span {with_doppler}; "
          f"static depth within {GROSS_M} m: {static_right}; replaced by Doppler: "
          f"{replaced}; final within {GROSS_M} m: {final_right}")


def counter(rows):
    rows = [r for r in rows if r["status"] is not None]
    static_right = sum(_right(_static(r), r["truth_m"]) for r in rows)
    final_right = sum(_right(r["depth_m"] if r["status"] == "ok" else None, r["truth_m"])
                      for r in rows)
    replaced = sum(bool(r["doppler"]) for r in rows)
    lost = sum(_right(_static(r), r["truth_m"]) and not _right(r["depth_m"], r["truth_m"])
               for r in rows if r["doppler"])
    print(f"static targets with a walker added {len(rows)}; static depth within {GROSS_M} m: "
          f"{static_right}; replaced by a Doppler range: {replaced}, of them right before: "
          f"{lost}; final within {GROSS_M} m: {final_right}")


if __name__ == "__main__":
    {"movers": movers, "counter": counter}[sys.argv[1]](json.load(open(sys.argv[2])))
