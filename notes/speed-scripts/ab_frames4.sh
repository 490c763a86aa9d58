#!/bin/bash
# paired: old (37f62eb) vs new (HEAD) on the same 6 long-range-moving scenes, 4 frames, one worker
for round in 1 2; do
for side in old new; do
  tree=/tmp/wt-old; [ $side = new ] && tree=/tmp/wt18
  rm -rf /tmp/ab4_$side
  s=$(date +%s.%N)
  PYTHONPATH=$tree/src OPENBLAS_NUM_THREADS=1 /usr/bin/time -f "%U user %e wall" /work/main/.venv/bin/python -m metamoran.cli.main eval --suite paper --only long-range-moving --limit 6 --moving-frames 4 --workers 1 --no-figures --quiet --out /tmp/ab4_$side 2>&1 | tail -1 | sed "s/^/$round $side /"
done; done
