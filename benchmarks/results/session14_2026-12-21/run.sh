#!/bin/bash
# Side by side: old = 9fa678e (before session 13), base = cf06d28 (session 13's end), NEW (default final) =
# this session's binary; ../perimeter-{old,base,NEW} beside the folder FOLDER (default series) it runs in.
# Series 1: ./run.sh (08b203a as final); series 2: NEW=final2 FOLDER=series2 ./run.sh (3b1e471).
NEW=${NEW:-final}
cd /tmp/bench14/${FOLDER:-series}
for r in $(seq 1 ${ROUNDS:-6}); do
  case $((r % 3)) in 1) order="old base $NEW";; 2) order="$NEW old base";; 0) order="base $NEW old";; esac
  for b in $order; do
    echo "$(date +%T) round $r $b $(cat /proc/loadavg)" >> log.txt
    ../perimeter-$b bench --sizes 1000 1000000 --seconds 2 -j 2 --csv $b-$r.csv > $b-$r.out 2>&1
  done
done
echo "$(date +%T) finished" >> log.txt
