"""Summary of size_floor_study.py rows: objects beyond the reach, where the floor rule
fires, and the largest floor / truth ratio within the reach.

size_floor_summary.py ROWS.json [...]
"""
import json, sys
rows = sum((json.load(open(p)) for p in sys.argv[1:]), [])
print("rows", len(rows))
beyond = [r for r in rows if r["truth"] > r["reach"]]
print("truth beyond reach:", len(beyond))
for r in beyond: print("  ", r["scene"], r["label"], round(r["truth"],1), "reach", round(r["reach"],1), r["status"], r["depth"] and round(r["depth"],1), "floor", r["floor"] and round(r["floor"],1), "conf", r["conf"] and round(r["conf"],2))
fire = [r for r in rows if r["floor"] is not None and r["floor"] > r["reach"]]
print("floor beyond reach (rule fires):", len(fire))
for r in fire: print("  ", r["scene"], r["label"], round(r["truth"],1), "reach", round(r["reach"],1), r["status"], r["depth"] and round(r["depth"],1), "floor", round(r["floor"],1))
near = [r for r in rows if r["floor"] is not None and r["truth"] <= r["reach"]]
print("within reach: floor/truth max", max((r["floor"]/r["truth"] for r in near), default=None))
