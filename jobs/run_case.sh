#!/usr/bin/env bash
# Runs one case into one output directory, continuing it if it was interrupted:
#   jobs/run_case.sh <case.opts> <output_dir> [ranks] [extra options...]
# - the case file and the options are recorded in <output_dir>/run_case.args
#   (one per line); a directory that holds a run of other settings is refused
#   (exit 1, the differences shown): it belongs to another study or a test;
# - a directory whose run completed with these settings is left alone (exit 0),
#   with what ended it (summary.json's ended_by: its periodic criterion, its
#   period count, -t_final or -max_steps as asked);
# - a directory holding a checkpoint is continued with -restart latest;
# - otherwise the case starts afresh (-output_overwrite clears a failed attempt).
# Exit status: the application's (0 done, 1 bad input, 2 failed run, 3 stopped by
# a signal after writing a checkpoint: run this script again to continue).
# MPI launcher: $RF_LAUNCHER if set (e.g. "srun"), else jobs/mpirun_stop_safe.sh
# -n <ranks> (mpirun shielded from signals to this script's group; the first
# signal makes every rank checkpoint, the status is the application's).
set -uo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { echo "usage: $0 <case.opts> <output_dir> [ranks] [options...]" >&2; exit 1; }
opts=$1; out=$2; ranks=${3:-2}; shift $(( $# >= 3 ? 3 : 2 ))
[[ "$ranks" =~ ^[1-9][0-9]*$ ]] || {
  echo "run_case: error: the third argument is the number of ranks, a positive integer (got '$ranks'); usage: $0 <case.opts> <output_dir> [ranks] [options...]" >&2; exit 1; }
[ -f "$opts" ] || { echo "run_case: error: no case file '$opts' (paths are relative to the project's top directory)" >&2; exit 1; }
[ ! -e "$out" ] || [ -d "$out" ] || { echo "run_case: error: the output directory '$out' exists and is not a directory" >&2; exit 1; }
source scripts/env.sh
app=${RF_APP:-build/app/retinaflaps}
args=$(printf '%s\n' "$opts" "$@")
# A directory that holds no run (an attempt refused at its start: no summary.json,
# no checkpoint) takes the new settings.
if [ -f "$out/run_case.args" ] && { [ -f "$out/summary.json" ] || ls "$out"/checkpoint_*.h5 >/dev/null 2>&1; }; then
  if [ "$(cat "$out/run_case.args")" != "$args" ]; then
    echo "run_case: error: $out holds a run of other settings (another study, or a test run into this directory):" >&2
    diff <(cat "$out/run_case.args") <(printf '%s\n' "$args") | sed 's/^</  there:/; s/^>/  asked:/' | grep -v '^[0-9]' >&2
    echo "run_case: remove $out or choose another output directory" >&2
    exit 1
  fi
elif [ -f "$out/summary.json" ]; then
  echo "run_case: error: $out holds a run that was not started by run_case.sh (no run_case.args): remove it or choose another output directory" >&2
  exit 1
fi
if [ -f "$out/summary.json" ] && grep -q '"status": "completed"' "$out/summary.json"; then
  ended=$(sed -n 's/.*"ended_by": "\([^"]*\)".*/\1/p' "$out/summary.json")
  echo "run_case: $out is complete with these settings (ended by ${ended:-?}): skipped"; exit 0
fi
mode=(-output_overwrite)
if ls "$out"/checkpoint_*.h5 >/dev/null 2>&1; then mode=(-restart latest); fi
launcher=${RF_LAUNCHER:-jobs/mpirun_stop_safe.sh -n $ranks}
mkdir -p "$out"
printf '%s\n' "$args" > "$out/run_case.args"
echo "run_case: $opts -> $out (${mode[*]}) with '$launcher'"
# Forward the batch system's warning signals to the application's processes.
$launcher "$app" -options_file "$opts" -output_dir "$out" "${mode[@]}" "$@" >> "$out.log" 2>&1 &
pid=$!
trap 'kill -USR1 $pid 2>/dev/null; pkill -USR1 -f "$app.*-output_dir $out" 2>/dev/null' USR1 TERM
wait $pid; status=$?
while kill -0 $pid 2>/dev/null; do wait $pid; status=$?; done  # wait again after a trapped signal
if [ "$status" -eq 0 ]; then
  echo "run_case: $out finished with status 0"
else
  echo "run_case: $out finished with status $status: $(grep -E 'error:|failed' "$out.log" | tail -n 1 || true) (log: $out.log)"
fi
exit $status
