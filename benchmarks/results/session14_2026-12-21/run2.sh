#!/bin/bash
# Side by side: old = 9fa678e (before session 13), base = cf06d28 (session 13's end), final = this session's HEAD.
cd /tmp/bench14/series2
for r in $(seq 1 ${ROUNDS:-6}); do
  case $((r % 3)) in 1) order="old base final2";; 2) order="final2 old base";; 0) order="base final2 old";; esac
  for b in $order; do
    echo "$(date +%T) round $r $b $(cat /proc/loadavg)" >> log.txt
    ../perimeter-$b bench --sizes 1000 1000000 --seconds 2 -j 2 --csv $b-$r.csv > $b-$r.out 2>&1
  done
done
echo "$(date +%T) finished" >> log.txt
