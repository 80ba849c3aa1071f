#!/bin/bash
# Session 16's series 3 (series3/): OLD = 9fa678e (the issue's "today"),
# BASE = c589c66 (session 15's end), NEW = this session's; `perimeter run`
# for BASE and NEW, `bench` for all three. Tables: series3.md, from
# ../../side_by_side.py series3 old base new.
#   series3.sh OLD BASE NEW OUTDIR
HERE=$(cd "$(dirname "$0")" && pwd)
RUN_TAGS="base new" exec bash "$HERE/../../side_by_side.sh" "$4" "old=$1" "base=$2" "new=$3"
