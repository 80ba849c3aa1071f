#!/bin/bash
# Side by side: the binary before this session (old, 9fa678e) and this session's (new), alternating order.
cd /tmp/bench13
for r in $(seq 1 ${ROUNDS:-10}); do
  if [ $((r % 2)) = 1 ]; then order="old new"; else order="new old"; fi
  for b in $order; do
    echo "$(date +%T) round $r $b $(cat /proc/loadavg)" >> log.txt
    ./perimeter-$b bench --sizes 1000 1000000 --seconds 2 -j 2 --csv $b-$r.csv > $b-$r.out 2>&1
  done
done
echo "$(date +%T) finished" >> log.txt
