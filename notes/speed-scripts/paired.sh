#!/bin/bash
S="depth-plos:56 depth-los:48 long-range-static:0 depth-plos:60 depth-los:20 depth-plos:0 depth-los:44 depth-los:5 depth-plos:7 depth-los:13 depth-plos:22 long-range-static:28 long-range-static:3 long-range-moving:2 long-range-moving:40 radar-only:4 radar-only:17"
cd /tmp/wts
for rep in 1 2 3; do
  for v in old new; do
    if [ $v = old ]; then P=/tmp/wts/old/src; else P=/tmp/wts/newsnap/src; fi
    PYTHONPATH=$P OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 /work/main/.venv/bin/python runsc.py /tmp/wts/p_${v}_${rep}.json $S
    echo "$rep $v done $(date +%T) $(cat /proc/loadavg)"
  done
done
