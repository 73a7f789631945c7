#!/bin/bash
# usage: probe.sh "tail stages"   (appended to the record's stages 1-24)
cd /work/scratch/top-end-wt
HX=${HX:-build/hexclimb}
{ grep -v '^#' docs/onto-top/logroll-to-90deg.plan; echo "$1"; } > /tmp/topend_probe.plan
nice -n 10 python3 tools/design/onto-top-plan.py /tmp/topend_probe.plan --hexclimb $HX | awk 'NR>23'
