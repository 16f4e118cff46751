# The study's run settings, sourced by jobs/sweep_local.sh, jobs/sweep_slurm.sbatch
# and jobs/grid_convergence.sh so that they cannot drift apart: 10 periods from
# rest, means over the last 6, snapshots in the last two periods.
#   mapfile -t opts < <(study_options <alpha_deg>)
study_options() {
  local T
  # T = 2 pi (A / L) with A / L = alpha R / (2 L) (MODEL.md section 2; R = 12 mm, L = 2 mm)
  T=$(awk -v a="$1" 'BEGIN { printf "%.12g", 2 * 3.141592653589793 * a * 3.141592653589793 / 180 * 0.012 / 2 / 0.002 }')
  printf '%s\n' -periods 10 -run_until_periodic false -run_average_periods 6 \
    -io_field_start "$(awk -v T="$T" 'BEGIN { printf "%.12g", 8 * T }')"
}
