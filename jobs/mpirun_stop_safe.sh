#!/usr/bin/env bash
# mpirun for runs that must checkpoint when they are stopped:
#   jobs/mpirun_stop_safe.sh -n 2 build/app/retinaflaps -options_file ... [options]
# (the arguments are mpirun's). Open MPI's mpirun turns SIGTERM, SIGINT and
# SIGHUP into an abort (the ranks killed a second later, or at once on a
# second signal) and reports status 1 even when the ranks wrote their
# checkpoint. Here mpirun runs in a process group of its own, so that a
# signal to this script or to its group (Ctrl-C, GNU timeout, a batch
# system's signal to the job's processes) reaches only this script; the first
# SIGTERM, SIGINT, SIGHUP, SIGUSR1 or SIGUSR2 is passed on as SIGUSR1, which
# mpirun forwards to every rank: each finishes its step, the run writes a
# checkpoint and ends with status 3. Further signals are ignored (the
# checkpoint is not abandoned). A single signal sent to mpirun itself still
# aborts the job, but the ranks get 10 s (not 1 s) to finish the checkpoint,
# and the application's own exit status (RF_EXIT_STATUS_FILE) is returned; a
# second one to mpirun itself is Open MPI's immediate kill (not covered).
# Under GNU timeout use --preserve-status (timeout otherwise exits with 124).
set -u
# A rank's status 3 must not make mpirun kill the others (after its SIGKILL
# delay): they end by themselves at the same step. A signal to mpirun itself
# still aborts the job: mpirun signals the ranks after this delay, and kills
# them as much later; 10 s (not 1 s) leaves the time for the checkpoint.
export OMPI_MCA_orte_abort_on_non_zero_status=${OMPI_MCA_orte_abort_on_non_zero_status:-0}
export OMPI_MCA_odls_base_sigkill_timeout=${OMPI_MCA_odls_base_sigkill_timeout:-10}
status_file=$(mktemp "${TMPDIR:-/tmp}/retinaflaps-status.XXXXXX")
export RF_EXIT_STATUS_FILE=$status_file
stopping=0
pid=
stop() {
  if [ $stopping -eq 0 ]; then
    stopping=1
    echo "mpirun_stop_safe: $1 received: asking every rank to checkpoint at the end of its step" >&2
    [ -n "$pid" ] && kill -USR1 "$pid" 2>/dev/null
  else
    echo "mpirun_stop_safe: $1 received again: still waiting for the checkpoint" >&2
  fi
}
for s in TERM INT HUP USR1 USR2; do trap "stop SIG$s" "$s"; done
# mpirun in a session (and process group) of its own: setsid does not fork
# here (a background job is no group leader), so $! is mpirun's PID.
setsid mpirun "$@" < /dev/null &
pid=$!
[ $stopping -eq 1 ] && kill -USR1 "$pid" 2>/dev/null  # a signal before mpirun started
wait "$pid"; status=$?
while kill -0 "$pid" 2>/dev/null; do wait "$pid"; status=$?; done  # wait again after a trapped signal
# The run has ended: a further signal (to this script's process group, as
# timeout and SLURM send them) must not kill what follows, and the status is
# read by the shell itself (a command substitution's subshell in this group
# was killed by a second SIGTERM, and the script then returned mpirun's 0).
for s in TERM INT HUP USR1 USR2; do trap '' "$s"; done
app=
[ -s "$status_file" ] && read -r app < "$status_file"
rm -f "$status_file"
# The application's own status when it wrote one (mpirun reports 0 or 1 for a
# job stopped by a signal); mpirun's otherwise (a rank killed, a launch error).
if [ -n "$app" ]; then status=$app; fi
exit "$status"
