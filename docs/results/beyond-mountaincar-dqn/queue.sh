#!/bin/bash
# The rest of beyond-mountaincar-dqn, in the background: stops the first three sessions (standard
# 0%, uniform 0%, symseed 50%, started on all of s0-s9) once their s4 record exists (s5-s9 are
# run by the three "b" sessions), then runs the strategy half-cells, at most 6 sessions at once,
# in priority order. Resumable: a half-cell whose records exist is skipped by symseed itself.
cd /work/h-beyond-dqn
REC=docs/results/beyond-mountaincar-dqn/records
SWEEP=docs/results/beyond-mountaincar-dqn/sweep.yaml
declare -A FIRST=([13707]=MountainCar-v0__dqn__standard__p0.0__s4
                  [13711]=MountainCar-v0__dqn__uniform__p0.0__s4
                  [13715]=MountainCar-v0__dqn__standard__p0.5__s4)
RUNNING=(13707 13711 13715 22889 22894 22899)
QUEUE=('*__fresh__p0.5__s[0-4]' '*__fresh__p0.5__s[5-9]'
       '*__learning-progress__p0.5__s[0-4]' '*__learning-progress__p0.5__s[5-9]'
       '*__k-step__p0.5__s[0-4]' '*__k-step__p0.5__s[5-9]'
       '*__reverse-curriculum__p0.5__s[0-4]' '*__reverse-curriculum__p0.5__s[5-9]')
while :; do
  for pid in "${!FIRST[@]}"; do
    if kill -0 "$pid" 2>/dev/null && [ -f "$REC/${FIRST[$pid]}.json.gz" ]; then
      echo "$(date -u +%FT%TZ) stop $pid after ${FIRST[$pid]}"; kill -TERM "$pid"; unset "FIRST[$pid]"
    fi
  done
  alive=()
  for pid in "${RUNNING[@]}"; do kill -0 "$pid" 2>/dev/null && alive+=("$pid"); done
  RUNNING=("${alive[@]}")
  while [ "${#RUNNING[@]}" -lt 6 ] && [ "${#QUEUE[@]}" -gt 0 ]; do
    pat=${QUEUE[0]}; QUEUE=("${QUEUE[@]:1}")
    tag=q-$(echo "$pat" | tr -dc 'a-z0-9.-')
    PYTHONPATH=$PWD/src nohup /work/main/.venv/bin/symseed experiment "$SWEEP" --out "sweep-out/$tag" \
      --records "$REC" --workers 1 --only "$pat" --no-progress > "sweep-out/$tag.log" 2>&1 &
    RUNNING+=("$!"); echo "$(date -u +%FT%TZ) start $! $pat"
  done
  [ "${#RUNNING[@]}" -eq 0 ] && [ "${#QUEUE[@]}" -eq 0 ] && break
  sleep 30
done
echo "$(date -u +%FT%TZ) queue done"
