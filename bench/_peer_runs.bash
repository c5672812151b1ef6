# Sourced by the benches that run a peer engine beside tribospread (bench/spread_cross_engine.sh,
# bench/spread_vs_liggghts.sh) once OUT is set: Open MPI's consent to run as root, and `wall`.

# Open MPI refuses to start as root without these (a container's usual user)
if [ "$(id -u)" = 0 ]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi

wall() { # label command...: runs it, its output to $OUT/label.stdout and .stderr, and appends
  # "label wall_s" to $OUT/walls
  local label=$1 t0 t1
  shift
  t0=$(date +%s.%N)
  "$@" >"$OUT/$label.stdout" 2>"$OUT/$label.stderr"
  t1=$(date +%s.%N)
  echo "$label $(awk -v a="$t0" -v b="$t1" 'BEGIN {printf "%.3f", b - a}')" >>"$OUT/walls"
}
