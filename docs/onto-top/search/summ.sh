#!/bin/bash
# summ.sh PLAN FIRST LAST: min clearance, max jump, max mu*, total unreachable/past-stop over stages FIRST..LAST
cd /work/scratch/top-end-wt
nice -n 10 python3 tools/design/onto-top-plan.py "$1" | awk -v a=$2 -v b=$3 '{split($1,s,"."); n=s[2]+0; if ($1=="hold") n=9999; if (n<a||n>b) next; u+=$3; p+=$5; if($7>j)j=$7; if(!k||$10<c)c=$10; k=1; if($13=="inf"||$13>m)m=$13} END {printf "stages %s-%s: unreachable %d past_stop %d max jump %.1f deg min clearance %.1f mm max mu* %s\n", a, b, u, p, j, c, m}'
