#!/usr/bin/env bash
# The sweep through a real SLURM on this machine: starts a one-node SLURM
# (Debian's slurm-wlm and munge, installed if missing), submits a shortened
# sweep with jobs/submit_sweep.sh (RF_SWEEP_TASKS of the array, default 0-2;
# every case at -grid_refine 0.5 for 0.5 periods), sends SIGUSR1 to task 0's
# batch script while it runs (as SLURM does before a time limit), and checks:
#   * every task's case completed, ended by its period count, once;
#   * task 0 was stopped with a checkpoint (status 3), requeued, and resumed:
#     its log holds both attempts, its timeseries.csv has every step once;
#   * the options given with a comma (-probes 3.0,0.5) reached the application
#     (probes.csv has the two columns of one probe);
#   * a second submission of the same sweep skips the finished cases, saying so;
#   * the dependent collect job ran (its log exists).
# Then it stops the daemons it started and removes their state.
#   jobs/slurm_local_test.sh [output_dir]     (as root; about 5 minutes here)
set -uo pipefail
cd "$(dirname "$0")/.."
out=${1:-/tmp/rf_slurm_test/sweep}
tasks=${RF_SWEEP_TASKS:-0-2}
state=$(mktemp -d /tmp/rf_slurm_state.XXXXXX)
fail=0
check() { if eval "$1"; then echo "ok    $2"; else echo "FAIL  $2"; fail=1; fi; }

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  echo "slurm_local_test: installing slurm-wlm and munge"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null || exit 1
fi
host=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/ { printf "%d", $2 / 1024 * 0.8 }' /proc/meminfo)
mkdir -p "$state/spool/ctld" "$state/spool/d" "$state/munge"
cat > "$state/slurm.conf" <<CONF
ClusterName=rflocal
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
StateSaveLocation=$state/spool/ctld
SlurmdSpoolDir=$state/spool/d
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
SchedulerType=sched/backfill
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
MinJobAge=10
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
CONF
export SLURM_CONF=$state/slurm.conf
# munge with a key of its own, its socket in the state directory.
dd if=/dev/urandom of="$state/munge/munge.key" bs=1024 count=1 status=none
chmod 600 "$state/munge/munge.key"
sock=$state/munge/munge.socket
munged --force --key-file="$state/munge/munge.key" --socket="$sock" --pid-file="$state/munge/munged.pid" \
  --log-file="$state/munge/munged.log" --seed-file="$state/munge/seed" || { echo "munged did not start" >&2; exit 1; }
# The daemons and the clients find munge's socket through the plugin's option.
echo "AuthInfo=socket=$sock" >> "$state/slurm.conf"
stop() {
  [ -f "$state/slurmd.pid" ] && kill "$(cat "$state/slurmd.pid")" 2>/dev/null
  [ -f "$state/slurmctld.pid" ] && kill "$(cat "$state/slurmctld.pid")" 2>/dev/null
  [ -f "$state/munge/munged.pid" ] && kill "$(cat "$state/munge/munged.pid")" 2>/dev/null
  sleep 2
  rm -rf "$state"
}
trap stop EXIT
slurmctld -f "$SLURM_CONF" || { cat "$state/slurmctld.log"; exit 1; }
slurmd -f "$SLURM_CONF" || { cat "$state/slurmd.log"; exit 1; }
for _ in $(seq 60); do sinfo -h -o %T 2>/dev/null | grep -q idle && break; sleep 1; done
check 'sinfo -h -o %T | grep -q idle' "a one-node SLURM ($host, $cpus CPUs) is up"

rm -rf "$out"
export RF_SWEEP_TASKS=$tasks
short=(-grid_refine 0.5 -periods 0.5 -probes 3.0,0.5)
sub=$(jobs/submit_sweep.sh "$out" "${short[@]}" 2>&1)
echo "$sub" | sed 's/^/  submit: /'
jobid=$(echo "$sub" | sed -n 's/^array job \([0-9]*\).*/\1/p')
check '[ -n "$jobid" ]' "the array job was submitted ($jobid, tasks $tasks)"
# SIGUSR1 to task 0's batch script once its case has run for a while.
for _ in $(seq 300); do
  [ -f "$out/retina_a8_H0/timeseries.csv" ] && [ "$(wc -l < "$out/retina_a8_H0/timeseries.csv")" -gt 60 ] && break
  sleep 1
done
# (SLURM 22.05 delivers it but may still answer "Job can not be altered now,
# try again later"; the checks below see whether it arrived)
scancel --signal=USR1 --batch "${jobid}_0" 2>&1 | sed 's/^/  scancel: /'
echo "  sent SIGUSR1 to task ${jobid}_0's batch script"
for _ in $(seq 1200); do
  [ -z "$(squeue -h 2>/dev/null)" ] && break
  sleep 2
done
check '[ -z "$(squeue -h)" ]' "every job ended"
mapfile -t cases < <(grep -v '^#' petsc-options/sweep/cases.txt | grep -v '^$')
for k in $(seq "${tasks%-*}" "${tasks#*-}"); do
  c=${cases[$k]%.opts}
  check "grep -q '\"status\": \"completed\"' '$out/$c/summary.json' && grep -q '\"ended_by\": \"periods\"' '$out/$c/summary.json'" \
    "task $k ($c): completed, ended by its period count"
done
c0=${cases[0]%.opts}
log0=$(ls "$out"/logs/sweep-"${jobid}"_0.out 2>/dev/null)
check "[ -n '$log0' ] && grep -q 'requeueing' '$log0' && grep -q 'attempt 1' '$log0' && grep -q 'attempt 0' '$log0'" \
  "task 0: stopped with a checkpoint, requeued, and its log holds both attempts"
check "grep -q 'continuing from' '$out/$c0.log'" "task 0's second attempt continued from its checkpoint"
check "awk -F, 'NR > 2 && \$2 <= prev { bad = 1 } NR > 1 { prev = \$2 } END { exit bad }' '$out/$c0/timeseries.csv'" \
  "task 0's timeseries.csv: no row twice, in order"
check "head -1 '$out/$c0/probes.csv' | grep -q '^t,u_1,v_1\$'" "the option with a comma arrived: probes.csv has one probe (3.0, 0.5)"
check "ls '$out'/logs/collect-*.out >/dev/null 2>&1" "the collect job ran (its log in $out/logs)"
sub=$(jobs/submit_sweep.sh "$out" "${short[@]}" 2>&1)
jobid2=$(echo "$sub" | sed -n 's/^array job \([0-9]*\).*/\1/p')
for _ in $(seq 300); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 1; done
check "grep -q 'skipped' '$out/logs/sweep-${jobid2}_0.out'" "a second submission skips the finished cases"
echo "slurm_local_test: logs in $out/logs; $( [ $fail = 0 ] && echo passed || echo FAILED)"
exit $fail
