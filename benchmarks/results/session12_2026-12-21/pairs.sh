#!/bin/bash
cd /tmp/bench12b
for r in $(seq 7 14); do
  if [ $((r % 2)) = 1 ]; then order="b148 ddbb031"; else order="ddbb031 b148"; fi
  for b in $order; do
    extra=--no-roofline; [ $b = b148 ] && extra=
    echo "$(date +%T) round $r $b $(cat /proc/loadavg)" >> log.txt
    /tmp/perimeter-$b bench --sizes 100000 1000000 --seconds 2 -j 2 $extra --csv $b-$r.csv > $b-$r.out 2>&1
  done
done
echo "$(date +%T) finished" >> log.txt
