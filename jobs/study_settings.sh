# The study's run settings, sourced by jobs/sweep_local.sh, jobs/sweep_slurm.sbatch
# and jobs/grid_convergence.sh so that they cannot drift apart: dt = 5.2e-4
# (docs/PERFORMANCE.md, "Time step": within 0.5 % of dt / 4 within one state in
# the four cases measured), 15 periods from rest, means over the last 10 (a standard error of
# about 1 % of hhat from the flaps' period-to-period scatter), snapshots in the
# last two periods. Also
# run_study_case below, which jobs/gain_study.sh sources
# this file for.
#   mapfile -t opts < <(study_options <alpha_deg>)
study_options() {
  local T
  # T = 2 pi (A / L) with A / L = alpha R / (2 L) (MODEL.md section 2; R = 12 mm, L = 2 mm)
  T=$(awk -v a="$1" 'BEGIN { printf "%.12g", 2 * 3.141592653589793 * a * 3.141592653589793 / 180 * 0.012 / 2 / 0.002 }')
  printf '%s\n' -dt 5.2e-4 -periods 15 -run_until_periodic false -run_average_periods 10 \
    -io_field_start "$(awk -v T="$T" 'BEGIN { printf "%.12g", 13 * T }')"
}

# One case of a study through jobs/run_case.sh (a completed run is left alone,
# an interrupted one continued). A run stopped by a signal (status 3) stops the
# study with status 3, so that calling it again continues where it stopped; any
# other failure is reported with the first error line of its log, and the study
# goes on to its next case.
#   run_study_case <study name> <case.opts> <output_dir> <ranks> [options...]
run_study_case() {
  local study=$1 dir=$3 status
  shift
  jobs/run_case.sh "$@"
  status=$?
  if [ "$status" -eq 3 ]; then echo "$study: stopped by a signal; run again to continue"; exit 3; fi
  if [ "$status" -ne 0 ]; then
    echo "$study: $dir failed (status $status): $(grep -m1 -i 'error' "$dir.log")"
  fi
  return 0
}

# check_output_dir <who> <dir>: an output directory argument that is an option
# (a forgotten directory) or an existing non-directory is an error.
check_output_dir() {
  case "$2" in
    -*) echo "$1: error: the first argument is the output directory (got the option '$2'); options for every case come after it" >&2; return 1 ;;
  esac
  [ ! -e "$2" ] || [ -d "$2" ] || { echo "$1: error: the output directory '$2' exists and is not a directory" >&2; return 1; }
}

# The sweep's case files (petsc-options/sweep/cases.txt), one per line.
study_cases() { grep -v '^#' petsc-options/sweep/cases.txt | grep -v '^$'; }

# case_alpha <case.opts>: the saccade amplitude the case file sets.
case_alpha() { sed -n 's/^-alpha_deg //p' "$1"; }

# check_case_options <who> <case.opts> [extra options...]: the case file with
# the study's settings and the extra options, set up without a step (a
# misspelt or malformed option fails here, before any case is started).
check_case_options() {
  local who=$1 opts=$2 tmp msg so
  shift 2
  tmp=$(mktemp -d "${TMPDIR:-/tmp}/rf-check.XXXXXX")
  mapfile -t so < <(study_options "$(case_alpha "$opts")")
  if ! msg=$(source scripts/env.sh; build/app/retinaflaps -options_file "$opts" "${so[@]}" "$@" -max_steps 0 \
        -io_initial_fields 0 -io_final_fields 0 -io_checkpoint_final 0 -output_dir "$tmp/run" 2>&1); then
    echo "$who: error: the options for the cases are refused: $(grep -m1 'error:' <<< "$msg")" >&2
    rm -rf "$tmp"; return 1
  fi
  rm -rf "$tmp"
}
