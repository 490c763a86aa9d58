#!/bin/bash
# usage: scenes_paired.sh STRATUM INDICES   (old then new, back to back; then cube diff)
HERE=$(cd "$(dirname "$0")" && pwd); S="$1"; I="$2"; T=$(echo "$S" | tr ' /' '__')
cd /tmp
for v in old new; do
  if [ $v = old ]; then P=/tmp/old_tones/src; else P=/work/wt-tones/src; fi
  PYTHONPATH=$P OPENBLAS_NUM_THREADS=1 /work/main/.venv/bin/python -W ignore "$HERE/scene_one.py" "$S" "$I" "${T}_$v" | tail -1 > /tmp/tones/res_${T}_$v.json
done
OPENBLAS_NUM_THREADS=1 /work/main/.venv/bin/python - "$T" "$I" "$S" <<'PY'
import sys, json, numpy as np, os
T, I, S = sys.argv[1], [int(x) for x in sys.argv[2].split(",")], sys.argv[3]
o = json.load(open(f"/tmp/tones/res_{T}_old.json")); n = json.load(open(f"/tmp/tones/res_{T}_new.json"))
assert "old_tones" in o["file"] and "wt-tones" in n["file"]
to = [o["cpu_s"][str(k)] for k in I]; tn = [n["cpu_s"][str(k)] for k in I]
diffs = []
for k in I:
    a = np.load(f"/tmp/tones/cube_{T}_old_{k}.npy").astype(np.int32); b = np.load(f"/tmp/tones/cube_{T}_new_{k}.npy").astype(np.int32)
    d = np.abs(a - b); diffs.append((float((d > 0).mean()), int(d.max())))
    os.remove(f"/tmp/tones/cube_{T}_old_{k}.npy"); os.remove(f"/tmp/tones/cube_{T}_new_{k}.npy")
print(f"{S}: idx {I} old {['%.2f'%x for x in to]} new {['%.2f'%x for x in tn]} median old {np.median(to):.2f} new {np.median(tn):.2f} ratio {np.median(to)/np.median(tn):.2f}x; int16 differ frac/maxLSB {diffs}")
PY
