#!/bin/bash
# rounds of old/head/new, rotating order
cd /tmp/bench12
R=${1:-6}
for r in $(seq 1 $R); do
  case $((r % 3)) in
    1) order="b148 ddbb031 new";;
    2) order="ddbb031 new b148";;
    0) order="new b148 ddbb031";;
  esac
  for b in $order; do
    extra=--no-roofline; [ $b = b148 ] && extra=
    bin=/tmp/perimeter-$b
    echo "$(date +%T) round $r $b $(cat /proc/loadavg)" >> log.txt
    $bin bench --sizes 100000 1000000 --seconds 2 -j 2 $extra --csv $b-$r.csv > $b-$r.out 2>&1
  done
done
echo "$(date +%T) finished" >> log.txt
